//! Scripted experts for the Fetch tasks, from observations alone (no memory, no simulator
//! state): each reads the phase off the observation — where gripper and object are, how far
//! the fingers are open — and moves one step. Sanity baselines, and demonstrations.

use gadrl_core::Obs;

use crate::fetch::FetchKind;
use crate::goal::straight_to_goal;

/// Gripper displacement per unit of action.
const STEP: f32 = 0.05;
/// Height above the object at which the gripper travels.
const CLEARANCE: f32 = 0.06;

fn grip(obs: &Obs) -> [f32; 3] {
    [obs.observation[0], obs.observation[1], obs.observation[2]]
}

fn object(obs: &Obs) -> [f32; 3] {
    [obs.observation[3], obs.observation[4], obs.observation[5]]
}

fn finger_opening(obs: &Obs) -> f32 {
    obs.observation[9] + obs.observation[10]
}

fn dist_xy(a: [f32; 3], b: [f32; 3]) -> f32 {
    ((a[0] - b[0]).powi(2) + (a[1] - b[1]).powi(2)).sqrt()
}

/// The move towards `target` with finger command `fingers`.
fn towards(from: [f32; 3], target: [f32; 3], fingers: f32) -> [f32; 4] {
    let a = straight_to_goal(&from, &target, STEP);
    [a[0], a[1], a[2], fingers]
}

/// Reach: straight to the goal.
pub fn reach(obs: &Obs) -> [f32; 4] {
    let g = &obs.desired_goal;
    towards(grip(obs), [g[0], g[1], g[2]], 0.0)
}

/// Push: travel above a point behind the object (seen from the goal), descend, push along
/// the object-to-goal line; go back up when the gripper has left that line; keep still once
/// the object is within 2 cm of the goal.
pub fn push(obs: &Obs) -> [f32; 4] {
    let (p, o, g) = (grip(obs), object(obs), &obs.desired_goal);
    let (dx, dy) = (g[0] - o[0], g[1] - o[1]);
    let d = (dx * dx + dy * dy).sqrt();
    if d < 0.02 {
        // There: keep still rather than disturb it (it may still be sliding in).
        return [0.0; 4];
    }
    let dir = [dx / d, dy / d];
    let behind = [o[0] - dir[0] * 0.06, o[1] - dir[1] * 0.06, o[2]];
    // Position of the gripper relative to the object, along and across the push line.
    let (rx, ry) = (o[0] - p[0], o[1] - p[1]);
    let along = rx * dir[0] + ry * dir[1];
    let across = (rx * dir[1] - ry * dir[0]).abs();
    let low = p[2] < o[2] + 0.02;
    if low && (0.02..0.09).contains(&along) && across < 0.02 {
        // Pushing: along the line, slower near the goal, correcting sideways drift.
        let speed = (d / STEP).clamp(0.2, 1.0);
        let side = [rx - along * dir[0], ry - along * dir[1]];
        let a = [
            dir[0] * speed + side[0] / STEP,
            dir[1] * speed + side[1] / STEP,
            (o[2] - 0.01 - p[2]) / STEP,
        ];
        let a = straight_to_goal(&[0.0; 3], &a, 1.0);
        return [a[0], a[1], a[2], 0.0];
    }
    if dist_xy(p, behind) > 0.015 {
        if p[2] < o[2] + CLEARANCE - 0.015 {
            // Travel only at clearance height: up first, so the way there cannot hit the object.
            return towards(p, [p[0], p[1], o[2] + CLEARANCE], 0.0);
        }
        return towards(p, [behind[0], behind[1], o[2] + CLEARANCE], 0.0);
    }
    towards(p, [behind[0], behind[1], o[2] - 0.01], 0.0)
}

/// Pick and place: above the object with fingers open, descend, close, carry to the goal.
pub fn pick_and_place(obs: &Obs) -> [f32; 4] {
    let (p, o, g) = (grip(obs), object(obs), &obs.desired_goal);
    let opening = finger_opening(obs);
    let near_xy = dist_xy(p, o) < 0.012;
    let level = (p[2] - o[2]).abs() < 0.012;
    let held = near_xy && level && opening < 0.07;
    if held {
        return towards(p, [g[0], g[1], g[2]], -1.0);
    }
    if near_xy && level {
        // Around the object with open fingers: close them, do not move.
        return [0.0, 0.0, 0.0, -1.0];
    }
    if !near_xy {
        if p[2] < o[2] + CLEARANCE * 0.5 && dist_xy(p, o) < 0.06 {
            return towards(p, [p[0], p[1], o[2] + CLEARANCE], 1.0);
        }
        return towards(p, [o[0], o[1], o[2] + CLEARANCE], 1.0);
    }
    // Above the object: descend with the fingers open.
    towards(p, [o[0], o[1], o[2]], 1.0)
}

/// Slide: line up behind the puck as for a push, then strike it at the speed that lets
/// friction stop it near the goal (`v = √(2·μ·g·d)`, `SLIDE_DECEL` = μ·g), and keep clear
/// while it slides; strike again if it stops short. A weak expert: about 30 % success on
/// real MuJoCo (the strike speed to slide distance map is only roughly μ·g).
pub fn slide(obs: &Obs) -> [f32; 4] {
    let (p, o, g) = (grip(obs), object(obs), &obs.desired_goal);
    let v = &obs.observation;
    // Object velocity = relative velocity + gripper velocity (both ·dt in the observation).
    let puck_speed = ((v[14] + v[20]).powi(2) + (v[15] + v[21]).powi(2)).sqrt() / crate::fetch::DT;
    if puck_speed > 0.05 {
        // Sliding: rise out of the way and wait.
        return towards(p, [p[0], p[1], o[2] + CLEARANCE], 0.0);
    }
    let (dx, dy) = (g[0] - o[0], g[1] - o[1]);
    let d = (dx * dx + dy * dy).sqrt();
    if d < 0.02 {
        return [0.0; 4];
    }
    let dir = [dx / d, dy / d];
    let behind = [o[0] - dir[0] * 0.05, o[1] - dir[1] * 0.05, o[2]];
    let (rx, ry) = (o[0] - p[0], o[1] - p[1]);
    let along = rx * dir[0] + ry * dir[1];
    let across = (rx * dir[1] - ry * dir[0]).abs();
    if p[2] < o[2] + 0.02 && (0.03..0.08).contains(&along) && across < 0.01 {
        let speed = (2.0 * SLIDE_DECEL * d).sqrt() * crate::fetch::DT / STEP;
        let speed = speed.clamp(0.1, 1.0);
        return [dir[0] * speed, dir[1] * speed, (o[2] - p[2]) / STEP, 0.0];
    }
    if dist_xy(p, behind) > 0.01 {
        if p[2] < o[2] + CLEARANCE - 0.015 {
            return towards(p, [p[0], p[1], o[2] + CLEARANCE], 0.0);
        }
        return towards(p, [behind[0], behind[1], o[2] + CLEARANCE], 0.0);
    }
    towards(p, [behind[0], behind[1], o[2]], 0.0)
}

/// Deceleration of the sliding puck the slide expert assumes (μ·g, m/s²).
const SLIDE_DECEL: f32 = 1.0;

/// The expert for `kind`.
pub fn expert(kind: FetchKind) -> fn(&Obs) -> [f32; 4] {
    match kind {
        FetchKind::Reach => reach,
        FetchKind::Push => push,
        FetchKind::PickAndPlace => pick_and_place,
        FetchKind::Slide => slide,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// An object-task observation with gripper `p`, object `o`, finger opening `f`, goal `g`.
    fn obs(p: [f32; 3], o: [f32; 3], f: f32, g: [f32; 3]) -> Obs {
        let mut observation = vec![0.0; 25];
        observation[..3].copy_from_slice(&p);
        observation[3..6].copy_from_slice(&o);
        observation[9] = f / 2.0;
        observation[10] = f / 2.0;
        Obs {
            observation,
            achieved_goal: o.to_vec(),
            desired_goal: g.to_vec(),
        }
    }

    #[test]
    fn pick_and_place_phases() {
        let o = [1.3, 0.7, 0.425];
        let g = [1.4, 0.8, 0.6];
        // Far and low: straight up first, fingers open.
        let a = pick_and_place(&obs([1.3, 0.72, 0.43], o, 0.1, g));
        assert!(a[2] > 0.5 && a[0].abs() < 1e-6 && a[3] > 0.0, "{a:?}");
        // Above the object: descend with open fingers.
        let a = pick_and_place(&obs([1.3, 0.7, 0.48], o, 0.1, g));
        assert!(a[2] < -0.5 && a[3] > 0.0, "{a:?}");
        // Around it with open fingers: close, stand still.
        assert_eq!(
            pick_and_place(&obs([1.3, 0.7, 0.425], o, 0.1, g)),
            [0.0, 0.0, 0.0, -1.0]
        );
        // Holding it: carry towards the goal with closed fingers.
        let a = pick_and_place(&obs([1.3, 0.7, 0.425], o, 0.05, g));
        assert!(
            a[0] > 0.0 && a[1] > 0.0 && a[2] > 0.0 && a[3] < 0.0,
            "{a:?}"
        );
    }

    #[test]
    fn push_rises_before_travelling_and_pushes_along_the_line() {
        let o = [1.3, 0.7, 0.425];
        let g = [1.4, 0.7, 0.425];
        let a = push(&obs([1.35, 0.75, 0.416], o, 0.0, g));
        assert!(
            a[2] > 0.0 && a[0].abs() < 1e-6 && a[1].abs() < 1e-6,
            "up first: {a:?}"
        );
        let a = push(&obs([1.25, 0.7, 0.416], o, 0.0, g));
        assert!(a[0] > 0.5 && a[1].abs() < 0.05, "push along +x: {a:?}");
        assert_eq!(
            push(&obs([1.25, 0.7, 0.416], [1.39, 0.7, 0.425], 0.0, g)),
            [0.0; 4]
        );
        let a = reach(&obs([1.0, 1.0, 1.0], o, 0.0, [1.01, 1.0, 1.0]));
        assert!((a[0] - 0.2).abs() < 1e-5, "1 cm is 0.2 of a step: {a:?}");
    }
}
