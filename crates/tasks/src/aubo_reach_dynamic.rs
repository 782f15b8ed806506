//! `aubo_reach_dynamic` as the physics backends share it (docs/tasks.md): a real 4-joint Aubo
//! i5 chain whose joint servos track `q + 0.05·a`, so motion takes time. Start and goal are
//! uniform in the joint range (as `aubo_reach_random`), sampled here from the episode's RNG;
//! a backend sets the start, applies [`servo_targets`] and reports the joint angles and
//! velocities. Unlike the kinematic variants the observation carries the velocities
//! ([`observation`]): without them the coasting arm is not Markov, and default DDPG+HER
//! reached 0.05 success in 40 epochs instead of 0.95 in 32.

use gadrl_core::{EnvSpec, Obs, RewardKind};
use rand::Rng;

use crate::aubo::{self, JOINTS};
use crate::aubo_reach_random::STEP_SCALE;
use crate::GoalRule;

/// The task's name without a backend prefix.
pub const NAME: &str = "aubo_reach_dynamic";
/// Episode length T.
pub const MAX_EPISODE_STEPS: usize = 200;
/// Control step (s): 20 physics steps of 0.002 s.
pub const DT: f32 = 0.04;
/// The base's height (m).
pub const BASE_HEIGHT: f32 = 0.21;
/// The shoulder's height above the base (m).
pub const SHOULDER_HEIGHT: f32 = 0.0985;
/// Upper arm length (m).
pub const UPPER_ARM: f32 = 0.408;
/// Forearm length (m).
pub const FOREARM: f32 = 0.376;
/// Observation width: `[q, q − goal, q̇·dt]`.
pub const OBS_DIM: usize = 3 * JOINTS;

/// The observation at angles `q` and velocities `qvel` (rad/s) with goal `goal`: the
/// family's `[q, q − goal]` and the velocities scaled by the control step, which a driven
/// arm that coasts needs for the task to be Markov.
pub fn observation(q: &[f32], qvel: &[f32], goal: &[f32]) -> Obs {
    let mut obs = aubo::observation(q, goal);
    obs.observation.extend(qvel.iter().map(|v| v * DT));
    obs
}

/// The reward kind by default: dense, as `aubo_reach_random`.
pub const DEFAULT_REWARD: RewardKind = RewardKind::Dense;

/// The task's spec under the backend-prefixed `name`.
pub fn spec(name: String) -> EnvSpec {
    EnvSpec {
        name,
        obs_dim: OBS_DIM,
        goal_dim: JOINTS,
        action_dim: JOINTS,
        action_low: vec![-1.0; JOINTS],
        action_high: vec![1.0; JOINTS],
        max_episode_steps: MAX_EPISODE_STEPS,
        dt: DT,
        epoch_episodes: aubo::EPOCH_EPISODES,
    }
}

/// The goal rule: within 0.1 rad (L2 over the joints).
pub fn rule(reward: RewardKind) -> GoalRule {
    GoalRule::new(aubo::SUCCESS_THRESHOLD, reward)
}

/// An episode's start and goal, both uniform in the joint range.
pub fn sample_episode(rng: &mut impl Rng) -> ([f32; JOINTS], [f32; JOINTS]) {
    let start = aubo::sample_joints(rng);
    (start, aubo::sample_joints(rng))
}

/// The servo targets for action `a` (already clipped to ±1) at measured angles `q`:
/// `q + 0.05·a`, clipped to the joint range.
pub fn servo_targets(q: &[f32], a: &[f32]) -> [f32; JOINTS] {
    std::array::from_fn(|k| aubo::clamp_joint(q[k] + STEP_SCALE * a[k]))
}

/// The scripted expert: the `aubo_reach_random` one (servo targets straight at the goal).
pub use crate::aubo_reach_random::expert_action as expert;

#[cfg(test)]
mod tests {
    use super::*;
    use rand::SeedableRng;

    #[test]
    fn servo_targets_move_by_a_twentieth_and_stay_in_range() {
        let t = servo_targets(&[0.0, 1.68, -1.68, 0.5], &[1.0, 1.0, -1.0, -0.5]);
        assert_eq!(t, [0.05, 1.7, -1.7, 0.475]);
    }

    #[test]
    fn episodes_are_seeded_and_in_range() {
        let mut a = rand_chacha::ChaCha8Rng::seed_from_u64(3);
        let mut b = rand_chacha::ChaCha8Rng::seed_from_u64(3);
        let (start, goal) = sample_episode(&mut a);
        assert_eq!((start, goal), sample_episode(&mut b));
        assert_ne!(start, goal);
        assert!(start.iter().chain(&goal).all(|q| q.abs() <= 1.7));
        let s = spec("x".into());
        assert_eq!((s.obs_dim, s.goal_dim, s.max_episode_steps), (12, 4, 200));
        let obs = observation(&[0.5; 4], &[1.0, -1.0, 0.0, 2.0], &[0.0; 4]);
        assert_eq!(obs.observation[..8], [0.5; 8]);
        assert_eq!(obs.observation[8..], [0.04, -0.04, 0.0, 0.08]);
    }
}
