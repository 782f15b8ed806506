//! The Fetch observations of Gymnasium-Robotics v4 built from a backend's state: Reach's 10
//! values and the object tasks' 25, in gymnasium's order, velocities times the control step.

use gadrl_core::Obs;

use crate::fetch::DT;
use crate::FetchKind;

/// The object's state, for the object tasks.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct ObjectState {
    /// Position of its centre (m).
    pub pos: [f32; 3],
    /// Orientation as gymnasium's Euler angles of its rotation matrix (rad).
    pub euler: [f32; 3],
    /// Linear velocity (m/s).
    pub velp: [f32; 3],
    /// Angular velocity (rad/s).
    pub velr: [f32; 3],
}

/// What a Fetch observation is made of.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct FetchState {
    /// The gripper's position (the grip site between the fingers).
    pub grip_pos: [f32; 3],
    /// The gripper's linear velocity (m/s).
    pub grip_velp: [f32; 3],
    /// The two finger joints' positions (m).
    pub fingers: [f32; 2],
    /// The two finger joints' velocities (m/s).
    pub finger_vel: [f32; 2],
    /// The object, for the object tasks.
    pub object: Option<ObjectState>,
}

impl FetchKind {
    /// The observation of `state` with `goal` into a reused `out`: Reach = grip_pos,
    /// fingers, grip_velp·dt, finger_vel·dt (10); object tasks = grip_pos, object_pos,
    /// object_pos − grip_pos, fingers, object euler, (object_velp − grip_velp)·dt,
    /// object_velr·dt, grip_velp·dt, finger_vel·dt (25). The achieved goal is the grip
    /// (Reach) or the object's position. An object task without an object in `state` gets a
    /// zero object.
    pub fn observation_into(self, state: &FetchState, goal: &[f32; 3], out: &mut Obs) {
        let o = &mut out.observation;
        o.clear();
        let grip_velp_dt = state.grip_velp.map(|v| v * DT);
        o.extend_from_slice(&state.grip_pos);
        let achieved = if self == FetchKind::Reach {
            o.extend_from_slice(&state.fingers);
            state.grip_pos
        } else {
            let obj = state.object.unwrap_or_default();
            o.extend_from_slice(&obj.pos);
            o.extend(obj.pos.iter().zip(&state.grip_pos).map(|(a, b)| a - b));
            o.extend_from_slice(&state.fingers);
            o.extend_from_slice(&obj.euler);
            o.extend(obj.velp.iter().zip(&grip_velp_dt).map(|(v, g)| v * DT - g));
            o.extend(obj.velr.iter().map(|v| v * DT));
            obj.pos
        };
        o.extend_from_slice(&grip_velp_dt);
        o.extend(state.finger_vel.iter().map(|v| v * DT));
        debug_assert_eq!(o.len(), self.obs_dim());
        out.achieved_goal.clear();
        out.achieved_goal.extend_from_slice(&achieved);
        out.desired_goal.clear();
        out.desired_goal.extend_from_slice(goal);
    }
}

impl FetchKind {
    /// The state an observation of this task shows — the inverse of
    /// [`FetchKind::observation_into`] — or `None` if `observation` has another width. How a
    /// backend starts from another backend's recorded reset.
    pub fn state_of(self, observation: &[f32]) -> Option<FetchState> {
        if observation.len() != self.obs_dim() {
            return None;
        }
        let at = |i: usize| [observation[i], observation[i + 1], observation[i + 2]];
        let per_s = |v: [f32; 3]| v.map(|x| x / DT);
        let pair = |i: usize| [observation[i], observation[i + 1]];
        Some(if self == FetchKind::Reach {
            FetchState {
                grip_pos: at(0),
                fingers: pair(3),
                grip_velp: per_s(at(5)),
                finger_vel: pair(8).map(|x| x / DT),
                object: None,
            }
        } else {
            let grip_velp = per_s(at(20));
            let relative = per_s(at(14));
            FetchState {
                grip_pos: at(0),
                fingers: pair(9),
                grip_velp,
                finger_vel: pair(23).map(|x| x / DT),
                object: Some(ObjectState {
                    pos: at(3),
                    euler: at(11),
                    velp: std::array::from_fn(|k| relative[k] + grip_velp[k]),
                    velr: per_s(at(17)),
                }),
            }
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn state() -> FetchState {
        FetchState {
            grip_pos: [1.0, 2.0, 3.0],
            grip_velp: [0.5, -0.5, 1.0],
            fingers: [0.02, 0.021],
            finger_vel: [0.1, -0.1],
            object: Some(ObjectState {
                pos: [1.5, 2.5, 0.4],
                euler: [0.1, 0.2, 0.3],
                velp: [1.0, 0.0, 0.0],
                velr: [0.0, 2.0, 0.0],
            }),
        }
    }

    #[test]
    fn state_of_inverts_the_observation() {
        for kind in [FetchKind::Reach, FetchKind::Push] {
            let mut want = state();
            if kind == FetchKind::Reach {
                want.object = None;
            }
            let mut out = Obs::default();
            kind.observation_into(&want, &[0.0; 3], &mut out);
            let got = kind.state_of(&out.observation).unwrap();
            let flat = |s: &FetchState| {
                let o = s.object.unwrap_or_default();
                [s.grip_pos, s.grip_velp, o.pos, o.euler, o.velp, o.velr]
                    .concat()
                    .into_iter()
                    .chain(s.fingers.into_iter().chain(s.finger_vel))
                    .collect::<Vec<f32>>()
            };
            for (g, w) in flat(&got).iter().zip(flat(&want)) {
                assert!((g - w).abs() < 1e-5, "{kind:?}: {got:?} vs {want:?}");
            }
            assert_eq!(got.object.is_some(), kind != FetchKind::Reach);
        }
        assert!(FetchKind::Push.state_of(&[0.0; 10]).is_none());
    }

    #[test]
    fn reach_and_object_layouts_by_hand() {
        let mut out = Obs::default();
        FetchKind::Reach.observation_into(&state(), &[9.0, 9.0, 9.0], &mut out);
        let want = [1.0, 2.0, 3.0, 0.02, 0.021, 0.02, -0.02, 0.04, 0.004, -0.004];
        assert_eq!(out.observation.len(), 10);
        for (g, w) in out.observation.iter().zip(want) {
            assert!((g - w).abs() < 1e-6, "{:?}", out.observation);
        }
        assert_eq!(out.achieved_goal, vec![1.0, 2.0, 3.0]);
        assert_eq!(out.desired_goal, vec![9.0, 9.0, 9.0]);

        FetchKind::Push.observation_into(&state(), &[0.0; 3], &mut out);
        let want = [
            1.0, 2.0, 3.0, // grip
            1.5, 2.5, 0.4, // object
            0.5, 0.5, -2.6, // object − grip
            0.02, 0.021, // fingers
            0.1, 0.2, 0.3, // euler
            0.02, 0.02, -0.04, // (object_velp − grip_velp)·dt
            0.0, 0.08, 0.0, // object_velr·dt
            0.02, -0.02, 0.04, // grip_velp·dt
            0.004, -0.004, // finger_vel·dt
        ];
        assert_eq!(out.observation.len(), 25);
        for (g, w) in out.observation.iter().zip(want) {
            assert!((g - w).abs() < 1e-6, "{:?}", out.observation);
        }
        assert_eq!(out.achieved_goal, vec![1.5, 2.5, 0.4]);
    }
}
