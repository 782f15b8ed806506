//! The paper's DoorOpening task as the backends share it (DESIGN §7.2): dimensions, the goal
//! rule, and its scripted expert.

use gadrl_core::{Obs, RewardKind};

use crate::expert::straight_to_goal;
use crate::GoalRule;

/// Observation width: grip 3, target 3, target − grip 3, target euler 3, relative velocity·dt
/// 3, target angular velocity·dt 3, grip velocity·dt 3.
pub const OBS_DIM: usize = 21;
/// Action width: the end effector's displacement, 0.05 m per unit.
pub const ACTION_DIM: usize = 3;
/// `door_reach` succeeds within this distance of the target point.
pub const REACH_THRESHOLD: f32 = 0.09;
/// End-effector displacement per unit of action.
pub const STEP: f32 = 0.05;

/// The `door_reach` goal rule.
pub fn reach_rule(reward: RewardKind) -> GoalRule {
    GoalRule::new(REACH_THRESHOLD, reward)
}

/// The `door_reach` expert: straight to the goal point.
pub fn reach_expert(obs: &Obs) -> Vec<f32> {
    straight_to_goal(&obs.achieved_goal, &obs.desired_goal, STEP)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn expert_moves_towards_the_goal_and_rule_uses_the_threshold() {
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
}
