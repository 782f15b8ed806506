//! The four Fetch tasks of Gymnasium-Robotics v4 (docs/tasks.md) as both backends see them:
//! dimensions, horizon, epoch size, the goal rule, and per-task sampling parameters.

use gadrl_core::RewardKind;
use serde::{Deserialize, Serialize};

use crate::GoalRule;

/// Which Fetch task.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum FetchKind {
    /// Move the gripper to a point.
    Reach,
    /// Push a block to a point on the table.
    Push,
    /// Hit a puck so it slides to a point beyond reach.
    Slide,
    /// Carry a block to a point, possibly in the air.
    PickAndPlace,
}

/// Success distance of every Fetch task, in metres.
pub const DISTANCE_THRESHOLD: f32 = 0.05;
/// Steps per episode.
pub const MAX_EPISODE_STEPS: usize = 50;
/// Control step: 20 MuJoCo substeps of 0.002 s.
pub const DT: f32 = 0.04;
/// Action width: gripper displacement (3) and finger command (1).
pub const ACTION_DIM: usize = 4;
/// Goal width: a point.
pub const GOAL_DIM: usize = 3;

impl FetchKind {
    /// All four, in the paper's order.
    pub const ALL: [FetchKind; 4] = [
        FetchKind::Reach,
        FetchKind::Push,
        FetchKind::Slide,
        FetchKind::PickAndPlace,
    ];

    /// The task name without backend prefix (`fetch_reach`, …).
    pub fn name(self) -> &'static str {
        match self {
            FetchKind::Reach => "fetch_reach",
            FetchKind::Push => "fetch_push",
            FetchKind::Slide => "fetch_slide",
            FetchKind::PickAndPlace => "fetch_pick_and_place",
        }
    }

    /// The Gymnasium id of the real task.
    pub fn gymnasium_id(self) -> &'static str {
        match self {
            FetchKind::Reach => "FetchReach-v4",
            FetchKind::Push => "FetchPush-v4",
            FetchKind::Slide => "FetchSlide-v4",
            FetchKind::PickAndPlace => "FetchPickAndPlace-v4",
        }
    }

    /// Observation width: 10 for Reach, 25 with an object.
    pub fn obs_dim(self) -> usize {
        match self {
            FetchKind::Reach => 10,
            _ => 25,
        }
    }

    /// Training episodes per epoch: 20 for Reach, 100 with an object.
    pub fn epoch_episodes(self) -> usize {
        match self {
            FetchKind::Reach => 20,
            _ => 100,
        }
    }

    /// The goal rule with reward kind `reward`.
    pub fn goal_rule(self, reward: RewardKind) -> GoalRule {
        GoalRule::new(DISTANCE_THRESHOLD, reward)
    }

    /// The task's spec under a backend's name for it.
    pub fn spec(self, name: String) -> gadrl_core::EnvSpec {
        gadrl_core::EnvSpec {
            name,
            obs_dim: self.obs_dim(),
            goal_dim: GOAL_DIM,
            action_dim: ACTION_DIM,
            action_low: vec![-1.0; ACTION_DIM],
            action_high: vec![1.0; ACTION_DIM],
            max_episode_steps: MAX_EPISODE_STEPS,
            dt: DT,
            epoch_episodes: self.epoch_episodes(),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn specs_follow_the_design_table() {
        let s = FetchKind::Reach.spec("mujoco.fetch_reach".into());
        assert_eq!(
            (s.obs_dim, s.goal_dim, s.action_dim, s.epoch_episodes),
            (10, 3, 4, 20)
        );
        let s = FetchKind::PickAndPlace.spec("x".into());
        assert_eq!(
            (s.obs_dim, s.epoch_episodes, s.max_episode_steps),
            (25, 100, 50)
        );
        let rule = FetchKind::Push.goal_rule(RewardKind::Sparse);
        assert_eq!(rule.reward(&[0.0, 0.0, 0.0], &[0.049, 0.0, 0.0]), 0.0);
        assert_eq!(rule.reward(&[0.0, 0.0, 0.0], &[0.051, 0.0, 0.0]), -1.0);
    }
}
