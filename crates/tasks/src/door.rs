//! The paper's DoorOpening task and its harder `door_open` variant as the backends share them
//! (docs/tasks.md): dimensions, goals, goal rules and scripted experts.
//!
//! A backend starts an episode from [`sample_reset`] (drawn from the episode's RNG), and
//! reports the gripper position, the target point near the handle fixed at reset, the hinge
//! angle and the 21-wide observation; [`DoorTask::obs`] turns them into the task's achieved
//! and desired goals.

use gadrl_core::{Obs, RewardKind};
use rand::Rng;

use crate::goal::straight_to_goal;
use crate::GoalRule;

/// Observation width: grip 3, target 3, target − grip 3, target euler 3, relative velocity·dt
/// 3, target angular velocity·dt 3, grip velocity·dt 3.
pub const OBS_DIM: usize = 21;
/// Action width: the end effector's displacement, 0.05 m per unit.
pub const ACTION_DIM: usize = 3;
/// `door_reach` succeeds within this distance of the target point.
pub const REACH_THRESHOLD: f32 = 0.09;
/// `door_open` succeeds once the hinge is open at least this far (radians).
pub const OPEN_ANGLE: f32 = 0.35;
/// `door_open`'s success tolerance below [`OPEN_ANGLE`] (radians): the rule's threshold.
pub const OPEN_TOLERANCE: f32 = 1e-6;
/// End-effector displacement per unit of action.
pub const STEP: f32 = 0.05;
/// Episode length T.
pub const MAX_EPISODE_STEPS: usize = 50;
/// Control step (s): 20 MuJoCo substeps of 0.002 s.
pub const DT: f32 = 0.04;
/// Training episodes per epoch.
pub const EPOCH_EPISODES: usize = 20;
/// The hinge's range (radians); positive angles swing the door away from the gripper.
pub const HINGE_RANGE: (f32, f32) = (0.0, 1.75);

/// The gripper's home position (m) in the door model's frame.
pub const HOME: [f32; 3] = [0.6, 0.1, 0.55];
/// The hinge is perturbed by U(±this) at reset (radians; clipped to the range).
pub const HINGE_PERTURBATION: f32 = 0.25;
/// The gripper starts U(±this) per axis from [`HOME`] (m): the arm joints' U(±0.25 rad)
/// perturbation as seen at the end effector (about 0.2 m from the last joint).
pub const START_OFFSET: f32 = 0.05;

/// The state an episode starts from.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct DoorReset {
    /// The hinge angle (radians).
    pub hinge: f32,
    /// The gripper position (m).
    pub grip: [f32; 3],
}

/// Where a door episode's gripper starts.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum DoorStart {
    /// U(±0.05)³ from [`HOME`], about 0.3 m in front of the door: the paper's start. A random
    /// policy never touches the door from here, so `door_open` gives HER nothing to relabel.
    #[default]
    Far,
    /// [`NEAR_GAP`] in front of the handle's face (U(±[`NEAR_OFFSET`])³ about it), wherever
    /// the perturbed hinge put the door: exploration pushes it.
    Near,
}

/// The hinge's position in the model (m): the door swings about the vertical through it.
pub const HINGE_POS: [f32; 3] = [1.0, -0.2, 0.55];
/// The middle of the handle's front face in the door's frame (x towards the door's back, y
/// along the door from the hinge; m).
pub const HANDLE_FACE: [f32; 2] = [-0.08, 0.34];
/// How far in front of the handle's face a `near` start puts the gripper (m).
pub const NEAR_GAP: f32 = 0.07;
/// A `near` start's perturbation per axis (m).
pub const NEAR_OFFSET: f32 = 0.02;

/// A point `local` (x, y in the door's frame, z the hinge's height) in the world with the
/// hinge at `hinge` radians (positive angles swing the door away from the gripper).
pub fn door_point(local: [f32; 2], hinge: f32) -> [f32; 3] {
    let (s, c) = hinge.sin_cos();
    [
        HINGE_POS[0] + local[0] * c + local[1] * s,
        HINGE_POS[1] - local[0] * s + local[1] * c,
        HINGE_POS[2],
    ]
}

/// An episode's start from the far (paper's) position: the hinge perturbed by U(±0.25)
/// clipped to its range, the gripper U(±0.05)³ from home.
pub fn sample_reset(rng: &mut impl Rng) -> DoorReset {
    sample_start(rng, DoorStart::Far)
}

/// An episode's start from `start`: the hinge as [`sample_reset`], then the gripper.
pub fn sample_start(rng: &mut impl Rng, start: DoorStart) -> DoorReset {
    let hinge = rng
        .gen_range(-HINGE_PERTURBATION..=HINGE_PERTURBATION)
        .clamp(HINGE_RANGE.0, HINGE_RANGE.1);
    let (centre, offset) = match start {
        DoorStart::Far => (HOME, START_OFFSET),
        DoorStart::Near => (
            door_point([HANDLE_FACE[0] - NEAR_GAP, HANDLE_FACE[1]], hinge),
            NEAR_OFFSET,
        ),
    };
    let grip = std::array::from_fn(|k| centre[k] + rng.gen_range(-offset..=offset));
    DoorReset { hinge, grip }
}

/// Where the blocks of the observation start.
const GRIP: usize = 0;
const TARGET: usize = 3;
const EULER: usize = 9;

/// How far past the door's face the `door_open` expert aims (m): it keeps pushing through
/// the handle point as the door swings away.
const PUSH_DEPTH: f32 = 0.15;

/// The two door tasks.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum DoorTask {
    /// Reach the target point near the handle (the paper's DoorOpening): goal 3-D, success
    /// within [`REACH_THRESHOLD`].
    Reach,
    /// Push the door open: achieved goal the hinge angle, desired [`OPEN_ANGLE`], success
    /// once at least that far open.
    Open,
}

impl DoorTask {
    /// The task's name without a backend prefix.
    pub fn name(self) -> &'static str {
        match self {
            Self::Reach => "door_reach",
            Self::Open => "door_open",
        }
    }

    /// The goal width.
    pub fn goal_dim(self) -> usize {
        match self {
            Self::Reach => 3,
            Self::Open => 1,
        }
    }

    /// The task's spec under a backend's name for it.
    pub fn spec(self, name: String) -> gadrl_core::EnvSpec {
        gadrl_core::EnvSpec {
            name,
            obs_dim: OBS_DIM,
            goal_dim: self.goal_dim(),
            action_dim: ACTION_DIM,
            action_low: vec![-1.0; ACTION_DIM],
            action_high: vec![1.0; ACTION_DIM],
            max_episode_steps: MAX_EPISODE_STEPS,
            dt: DT,
            epoch_episodes: EPOCH_EPISODES,
        }
    }

    /// The task's goal rule.
    pub fn rule(self, reward: RewardKind) -> GoalRule {
        match self {
            Self::Reach => GoalRule::new(REACH_THRESHOLD, reward),
            Self::Open => GoalRule::at_least(OPEN_TOLERANCE, reward),
        }
    }

    /// The observation with this task's goals: from the gripper position (the observation's
    /// first block), the target point fixed at reset and the hinge angle.
    pub fn obs(self, observation: Vec<f32>, reset_target: [f32; 3], hinge: f32) -> Obs {
        let (achieved_goal, desired_goal) = match self {
            Self::Reach => (observation[GRIP..GRIP + 3].to_vec(), reset_target.to_vec()),
            Self::Open => (vec![hinge], vec![OPEN_ANGLE]),
        };
        Obs {
            observation,
            achieved_goal,
            desired_goal,
        }
    }

    /// The task's scripted expert.
    pub fn expert(self) -> fn(&Obs) -> Vec<f32> {
        match self {
            Self::Reach => reach_expert,
            Self::Open => open_expert,
        }
    }
}

/// The `door_reach` goal rule.
pub fn reach_rule(reward: RewardKind) -> GoalRule {
    DoorTask::Reach.rule(reward)
}

/// The `door_reach` expert: straight to the goal point.
pub fn reach_expert(obs: &Obs) -> Vec<f32> {
    straight_to_goal(&obs.achieved_goal, &obs.desired_goal, STEP)
}

/// The `door_open` expert, from the observation alone: aim 0.15 m behind the
/// target point along the door's normal (its yaw is the target's euler z). The gripper
/// travels to the handle, meets it and keeps pushing as the door swings away.
pub fn open_expert(obs: &Obs) -> Vec<f32> {
    let o = &obs.observation;
    let yaw = o[EULER + 2];
    let normal = [yaw.cos(), yaw.sin(), 0.0];
    let aim: Vec<f32> = (0..3)
        .map(|k| o[TARGET + k] + PUSH_DEPTH * normal[k])
        .collect();
    straight_to_goal(&o[GRIP..GRIP + 3], &aim, STEP)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn reach_expert_moves_towards_the_goal_and_rule_uses_the_threshold() {
        let obs = Obs {
            observation: vec![0.0; OBS_DIM],
            achieved_goal: vec![0.0, 0.0, 0.0],
            desired_goal: vec![0.5, 0.0, 0.0],
        };
        assert_eq!(reach_expert(&obs), vec![1.0, 0.0, 0.0]);
        let rule = reach_rule(RewardKind::Sparse);
        assert!(rule.is_success(&[0.0; 3], &[0.089, 0.0, 0.0]));
        assert!(!rule.is_success(&[0.0; 3], &[0.091, 0.0, 0.0]));
    }

    #[test]
    fn goals_follow_the_task() {
        let mut observation = vec![0.0; OBS_DIM];
        observation[..3].copy_from_slice(&[0.6, 0.1, 0.55]);
        let reach = DoorTask::Reach.obs(observation.clone(), [0.9, 0.14, 0.55], 0.2);
        assert_eq!(reach.achieved_goal, vec![0.6, 0.1, 0.55]);
        assert_eq!(reach.desired_goal, vec![0.9, 0.14, 0.55]);
        let open = DoorTask::Open.obs(observation, [0.9, 0.14, 0.55], 0.2);
        assert_eq!(
            (open.achieved_goal, open.desired_goal),
            (vec![0.2], vec![0.35])
        );
        let rule = DoorTask::Open.rule(RewardKind::Sparse);
        assert!(!rule.is_success(&[0.2], &[OPEN_ANGLE]));
        assert!(rule.is_success(&[0.35], &[OPEN_ANGLE]));
        assert!(rule.is_success(&[1.0], &[OPEN_ANGLE]));
    }

    #[test]
    fn resets_are_seeded_and_in_range() {
        use rand::SeedableRng;
        let mut closed = 0;
        for seed in 0..200 {
            let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(seed);
            let r = sample_reset(&mut rng);
            let again = sample_reset(&mut rand_chacha::ChaCha8Rng::seed_from_u64(seed));
            assert_eq!(r, again);
            assert!((0.0..=HINGE_PERTURBATION).contains(&r.hinge));
            closed += usize::from(r.hinge == 0.0);
            for (grip, home) in r.grip.iter().zip(HOME) {
                assert!((grip - home).abs() <= START_OFFSET);
            }
        }
        // Half the perturbations are negative and clip to a closed door.
        assert!((70..130).contains(&closed), "{closed}");
    }

    #[test]
    fn near_starts_sit_in_front_of_the_handle_and_far_ones_are_unchanged() {
        use rand::SeedableRng;
        let rng = |seed| rand_chacha::ChaCha8Rng::seed_from_u64(seed);
        // The model's target site (door frame (−0.09, 0.34)) at a closed door.
        let target = door_point([-0.09, 0.34], 0.0);
        assert!((target[0] - 0.91).abs() < 1e-6 && (target[1] - 0.14).abs() < 1e-6);
        // Opening swings the handle away from the gripper (+x).
        assert!(door_point(HANDLE_FACE, 0.25)[0] > door_point(HANDLE_FACE, 0.0)[0]);
        for seed in 0..100 {
            let far = sample_start(&mut rng(seed), DoorStart::Far);
            assert_eq!(far, sample_reset(&mut rng(seed)));
            let near = sample_start(&mut rng(seed), DoorStart::Near);
            assert_eq!(
                near.hinge, far.hinge,
                "the hinge draw comes first either way"
            );
            let face = door_point(HANDLE_FACE, near.hinge);
            let gap = ((face[0] - near.grip[0]).powi(2) + (face[1] - near.grip[1]).powi(2)).sqrt();
            assert!(
                (0.04..=0.10).contains(&gap),
                "seed {seed}: {gap} m from the handle"
            );
            let home = ((far.grip[0] - face[0]).powi(2) + (far.grip[1] - face[1]).powi(2)).sqrt();
            assert!(
                home > 0.2,
                "seed {seed}: far start {home} m from the handle"
            );
        }
    }

    #[test]
    fn open_expert_pushes_through_the_handle_along_the_door_normal() {
        let mut observation = vec![0.0; OBS_DIM];
        // Gripper at the target point, door closed (normal +x): push straight along +x.
        observation[TARGET..TARGET + 3].copy_from_slice(&[0.9, 0.1, 0.5]);
        observation[GRIP..GRIP + 3].copy_from_slice(&[0.9, 0.1, 0.5]);
        let obs = DoorTask::Open.obs(observation.clone(), [0.0; 3], 0.0);
        let a = open_expert(&obs);
        assert!((a[0] - 1.0).abs() < 1e-6 && a[1].abs() < 1e-6 && a[2].abs() < 1e-6);
        // Door swung by yaw −0.5: the push turns with it.
        observation[EULER + 2] = -0.5;
        let obs = DoorTask::Open.obs(observation, [0.0; 3], 0.5);
        let a = open_expert(&obs);
        assert!(a[0] > 0.0 && a[1] < 0.0, "{a:?}");
        assert!((a[1] / a[0] - (-0.5f32).tan()).abs() < 1e-5);
    }
}
