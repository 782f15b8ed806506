//! The AuboReach task family's shared facts: four arm joints (shoulder, upper arm, forearm,
//! wrist 1), observation `[q, q − goal]`, achieved goal `q`, success within 0.1 rad.

use gadrl_core::{EnvSpec, Obs, RewardKind};
use rand::Rng;

use crate::{GoalRule, GoalTask};

/// Number of joints.
pub const JOINTS: usize = 4;
/// Each joint lies in `[−JOINT_LIMIT, JOINT_LIMIT]` radians.
pub const JOINT_LIMIT: f32 = 1.7;
/// Success distance (L2 norm over the joints, radians).
pub const SUCCESS_THRESHOLD: f32 = 0.1;
/// Observation length: `[q, q − goal]`.
pub const OBS_DIM: usize = 2 * JOINTS;
/// Training episodes per epoch.
pub const EPOCH_EPISODES: usize = 20;
/// Control time step in seconds (nominal; the physics-free tasks have no time).
pub const DT: f32 = 0.04;
/// The paper's fixed start.
pub const FIXED_START: [f32; JOINTS] = [0.0, 0.0, 0.0, 0.0];
/// The paper's fixed goal.
pub const FIXED_GOAL: [f32; JOINTS] = [-0.503, 0.605, -1.676, 1.391];

/// The goal task of a kinematic variant (`aubo_reach`, `aubo_reach_random`): the family's
/// observation, goal and success rule with `reward`, actions in
/// `[−action_limit, action_limit]^4`, episodes of `max_episode_steps`, its RNG seeded with
/// `seed`. The variants differ only in what an action means.
pub(crate) fn kinematic_task(
    name: &str,
    action_limit: f32,
    max_episode_steps: usize,
    reward: RewardKind,
    seed: u64,
) -> GoalTask {
    GoalTask::new(
        EnvSpec {
            name: name.into(),
            obs_dim: OBS_DIM,
            goal_dim: JOINTS,
            action_dim: JOINTS,
            action_low: vec![-action_limit; JOINTS],
            action_high: vec![action_limit; JOINTS],
            max_episode_steps,
            dt: DT,
            epoch_episodes: EPOCH_EPISODES,
        },
        GoalRule::new(SUCCESS_THRESHOLD, reward),
        seed,
    )
}

/// The observation at joint state `q` with goal `goal`.
pub fn observation(q: &[f32], goal: &[f32]) -> Obs {
    let mut obs = Obs::default();
    observation_into(q, goal, &mut obs);
    obs
}

/// [`observation`] into a reused `out` (no allocation once its buffers have grown).
pub fn observation_into(q: &[f32], goal: &[f32], out: &mut Obs) {
    out.observation.clear();
    out.observation.extend_from_slice(q);
    out.observation
        .extend(q.iter().zip(goal).map(|(q, g)| q - g));
    out.achieved_goal.clear();
    out.achieved_goal.extend_from_slice(q);
    out.desired_goal.clear();
    out.desired_goal.extend_from_slice(goal);
}

/// A joint vector uniform in the joint range `[−1.7, 1.7]^4`.
pub fn sample_joints(rng: &mut impl Rng) -> [f32; JOINTS] {
    std::array::from_fn(|_| rng.gen_range(-JOINT_LIMIT..=JOINT_LIMIT))
}

/// `q` clipped to the joint range.
pub fn clamp_joint(q: f32) -> f32 {
    q.clamp(-JOINT_LIMIT, JOINT_LIMIT)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn observation_is_q_then_q_minus_goal() {
        let obs = observation(&[1.0, 0.0, -1.0, 0.5], &[0.5, 0.5, 0.5, 0.5]);
        assert_eq!(
            obs.observation,
            vec![1.0, 0.0, -1.0, 0.5, 0.5, -0.5, -1.5, 0.0]
        );
        assert_eq!(obs.achieved_goal, vec![1.0, 0.0, -1.0, 0.5]);
        assert_eq!(obs.desired_goal, vec![0.5; 4]);
    }

    #[test]
    fn clamps_to_the_joint_range() {
        assert_eq!(clamp_joint(2.0), 1.7);
        assert_eq!(clamp_joint(-2.0), -1.7);
        assert_eq!(clamp_joint(0.3), 0.3);
    }
}
