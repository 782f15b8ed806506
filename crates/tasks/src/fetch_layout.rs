//! Where a Fetch episode starts and what it asks for, as Gymnasium-Robotics v4 samples it: the
//! per-task ranges, the gripper's initial position, the object's rest height, and the goal
//! and object samplers every backend uses (the gripper's start itself is the backend's: the
//! position its arm settles at).

use rand::Rng;

use crate::FetchKind;

/// The per-task constants of the samplers (values of the real v4 envs, read from
/// `env.unwrapped` with the pinned packages).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FetchLayout {
    /// The gripper's position after the env's setup: the centre the goal and object ranges
    /// are measured from.
    pub initial_grip: [f32; 3],
    /// The object's rest height (its centre on the table); `None` for Reach.
    pub object_height: Option<f32>,
    /// Half-width of the goal's uniform box around `initial_grip`.
    pub target_range: f32,
    /// Half-width of the object's uniform square around `initial_grip`'s xy.
    pub obj_range: f32,
    /// Added to an object task's goal (Slide: the goal lies 0.4 m beyond the gripper).
    pub target_offset: [f32; 3],
    /// Whether half the goals of an object task rise into the air by U(0, 0.45).
    pub target_in_the_air: bool,
    /// Whether the fingers are actuated (PickAndPlace) or held closed.
    pub fingers_actuated: bool,
}

/// The object starts at least this far (in xy) from the gripper.
pub const MIN_OBJECT_GRIP_DISTANCE: f32 = 0.1;
/// The most an in-the-air goal rises above the object's rest height.
pub const MAX_GOAL_LIFT: f32 = 0.45;

impl FetchKind {
    /// The task's sampling constants.
    pub fn layout(self) -> FetchLayout {
        match self {
            FetchKind::Reach => FetchLayout {
                initial_grip: [1.341_834, 0.749_101, 0.534_732],
                object_height: None,
                target_range: 0.15,
                obj_range: 0.15,
                target_offset: [0.0; 3],
                target_in_the_air: true,
                fingers_actuated: false,
            },
            FetchKind::Push => FetchLayout {
                initial_grip: [1.363_127, 0.749_099, 0.416_011],
                object_height: Some(0.424_892),
                target_range: 0.15,
                obj_range: 0.15,
                target_offset: [0.0; 3],
                target_in_the_air: false,
                fingers_actuated: false,
            },
            FetchKind::Slide => FetchLayout {
                initial_grip: [1.013_271, 0.749_153, 0.415_5],
                object_height: Some(0.420_000),
                target_range: 0.3,
                obj_range: 0.1,
                target_offset: [0.4, 0.0, 0.0],
                target_in_the_air: false,
                fingers_actuated: false,
            },
            FetchKind::PickAndPlace => FetchLayout {
                initial_grip: [1.341_934, 0.749_101, 0.534_732],
                object_height: Some(0.424_892),
                target_range: 0.15,
                obj_range: 0.15,
                target_offset: [0.0; 3],
                target_in_the_air: true,
                fingers_actuated: true,
            },
        }
    }
}

impl FetchLayout {
    /// A goal: Reach, the initial grip + U(±target_range)³; an object task, that + the
    /// target offset at the object's rest height, half of them (with `target_in_the_air`)
    /// lifted by U(0, 0.45) — Gymnasium-Robotics' `_sample_goal`.
    pub fn sample_goal(&self, rng: &mut impl Rng) -> [f32; 3] {
        let r = self.target_range;
        let mut goal = self.initial_grip;
        for (g, off) in goal.iter_mut().zip(self.target_offset) {
            *g += rng.gen_range(-r..=r) + off;
        }
        if let Some(height) = self.object_height {
            goal[2] = height;
            if self.target_in_the_air && rng.gen::<f32>() < 0.5 {
                goal[2] += rng.gen_range(0.0..=MAX_GOAL_LIFT);
            }
        }
        goal
    }

    /// The object's start in xy: the initial grip's xy + U(±obj_range)², drawn again until it
    /// is at least 0.1 m from the gripper — Gymnasium-Robotics' `_reset_sim`. `None` for
    /// Reach.
    pub fn sample_object_xy(&self, rng: &mut impl Rng) -> Option<[f32; 2]> {
        self.object_height?;
        let r = self.obj_range;
        let [gx, gy, _] = self.initial_grip;
        loop {
            let xy = [gx + rng.gen_range(-r..=r), gy + rng.gen_range(-r..=r)];
            if (xy[0] - gx).hypot(xy[1] - gy) >= MIN_OBJECT_GRIP_DISTANCE {
                return Some(xy);
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::SeedableRng;

    #[test]
    fn goals_and_objects_stay_in_their_ranges() {
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(0);
        for kind in FetchKind::ALL {
            let l = kind.layout();
            let mut lifted = 0;
            for _ in 0..2000 {
                let g = l.sample_goal(&mut rng);
                for i in 0..2 {
                    let d = g[i] - l.initial_grip[i] - l.target_offset[i];
                    assert!(d.abs() <= l.target_range + 1e-6, "{kind:?} {g:?}");
                }
                match l.object_height {
                    None => assert!((g[2] - l.initial_grip[2]).abs() <= l.target_range + 1e-6),
                    Some(h) => {
                        assert!(g[2] >= h && g[2] <= h + MAX_GOAL_LIFT + 1e-6);
                        lifted += usize::from(g[2] > h);
                    }
                }
                if let Some([x, y]) = l.sample_object_xy(&mut rng) {
                    let (dx, dy) = (x - l.initial_grip[0], y - l.initial_grip[1]);
                    assert!(dx.abs() <= l.obj_range && dy.abs() <= l.obj_range);
                    assert!(dx.hypot(dy) >= MIN_OBJECT_GRIP_DISTANCE);
                }
            }
            match kind {
                FetchKind::PickAndPlace => assert!((900..1100).contains(&lifted), "{lifted}"),
                FetchKind::Push | FetchKind::Slide => assert_eq!(lifted, 0),
                FetchKind::Reach => assert!(l.sample_object_xy(&mut rng).is_none()),
            }
        }
    }
}
