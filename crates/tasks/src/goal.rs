//! Goal math shared by every task and backend: distance, sparse and dense rewards, success.

use gadrl_core::{Obs, RewardKind, Step};
use serde::{Deserialize, Serialize};

/// Euclidean distance between an achieved and a desired goal.
///
/// Both slices must have the same length (checked in debug builds).
pub fn distance(achieved: &[f32], desired: &[f32]) -> f32 {
    debug_assert_eq!(achieved.len(), desired.len(), "goal lengths differ");
    achieved
        .iter()
        .zip(desired)
        .map(|(a, d)| (a - d) * (a - d))
        .sum::<f32>()
        .sqrt()
}

/// How far `achieved` falls short of `desired` when only reaching *at least* `desired`
/// counts: the Euclidean norm of the components by which `achieved` is below `desired`.
pub fn shortfall(achieved: &[f32], desired: &[f32]) -> f32 {
    debug_assert_eq!(achieved.len(), desired.len(), "goal lengths differ");
    achieved
        .iter()
        .zip(desired)
        .map(|(a, d)| (d - a).max(0.0).powi(2))
        .sum::<f32>()
        .sqrt()
}

/// How a goal rule measures the gap `d` between an achieved and a desired goal.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum GoalMetric {
    /// [`distance`]: reach the desired goal (every reaching task).
    #[default]
    Distance,
    /// [`shortfall`]: reach at least the desired goal (`door_open`: open the hinge at least
    /// this far).
    Shortfall,
}

impl GoalMetric {
    /// The gap from `achieved` to `desired`.
    pub fn gap(self, achieved: &[f32], desired: &[f32]) -> f32 {
        match self {
            Self::Distance => distance(achieved, desired),
            Self::Shortfall => shortfall(achieved, desired),
        }
    }
}

/// Sparse reward `-(d > threshold)`: 0 within the threshold, −1 outside.
pub fn sparse_reward(d: f32, threshold: f32) -> f32 {
    -f32::from(u8::from(d > threshold))
}

/// Dense reward `-d`.
pub fn dense_reward(d: f32) -> f32 {
    -d
}

/// The reward of kind `kind` at goal distance `d`.
pub fn reward(kind: RewardKind, d: f32, threshold: f32) -> f32 {
    match kind {
        RewardKind::Sparse => sparse_reward(d, threshold),
        RewardKind::Dense => dense_reward(d),
    }
}

/// Success: `d < threshold`.
pub fn is_success(d: f32, threshold: f32) -> bool {
    d < threshold
}

/// A task's goal rule: its gap metric, success threshold and reward kind, applied to goal
/// pairs.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct GoalRule {
    /// Success gap: success is `d < threshold`, the sparse reward is `-(d > threshold)`.
    pub threshold: f32,
    /// Sparse or dense reward.
    pub reward: RewardKind,
    /// How the gap `d` is measured.
    #[serde(default)]
    pub metric: GoalMetric,
}

impl GoalRule {
    /// A distance rule with success threshold `threshold` and reward kind `reward`.
    pub fn new(threshold: f32, reward: RewardKind) -> Self {
        Self {
            threshold,
            reward,
            metric: GoalMetric::Distance,
        }
    }

    /// A shortfall rule: succeed by reaching at least the desired goal, to within `threshold`.
    pub fn at_least(threshold: f32, reward: RewardKind) -> Self {
        Self {
            metric: GoalMetric::Shortfall,
            ..Self::new(threshold, reward)
        }
    }

    /// The reward for reaching `achieved` when `desired` was asked for.
    pub fn reward(&self, achieved: &[f32], desired: &[f32]) -> f32 {
        reward(
            self.reward,
            self.metric.gap(achieved, desired),
            self.threshold,
        )
    }

    /// Whether `achieved` counts as reaching `desired`.
    pub fn is_success(&self, achieved: &[f32], desired: &[f32]) -> bool {
        is_success(self.metric.gap(achieved, desired), self.threshold)
    }

    /// Fills `out`'s reward, success and flags from the observation already in `out.obs`.
    pub fn finish_step(&self, out: &mut Step, terminated: bool, truncated: bool) {
        out.reward = self.reward(&out.obs.achieved_goal, &out.obs.desired_goal);
        out.is_success = self.is_success(&out.obs.achieved_goal, &out.obs.desired_goal);
        out.terminated = terminated;
        out.truncated = truncated;
    }

    /// The step result for arriving at `obs`: reward and success from its goals.
    pub fn step(&self, obs: Obs, terminated: bool, truncated: bool) -> Step {
        Step {
            reward: self.reward(&obs.achieved_goal, &obs.desired_goal),
            is_success: self.is_success(&obs.achieved_goal, &obs.desired_goal),
            obs,
            terminated,
            truncated,
        }
    }
}

/// The action that moves `achieved` straight towards `desired` when one unit of action moves
/// `step_per_unit`: `(desired − achieved) / step_per_unit`, scaled down as a whole (keeping its
/// direction) so no component leaves `[−1, 1]`.
pub fn straight_to_goal(achieved: &[f32], desired: &[f32], step_per_unit: f32) -> Vec<f32> {
    let mut action: Vec<f32> = desired
        .iter()
        .zip(achieved)
        .map(|(d, a)| (d - a) / step_per_unit)
        .collect();
    let largest = action.iter().fold(0.0f32, |m, a| m.max(a.abs()));
    if largest > 1.0 {
        action.iter_mut().for_each(|a| *a /= largest);
    }
    action
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn distance_is_euclidean() {
        assert_eq!(distance(&[0.0, 0.0], &[3.0, 4.0]), 5.0);
        assert_eq!(distance(&[1.0, -2.0, 0.5], &[1.0, -2.0, 0.5]), 0.0);
        assert_eq!(distance(&[], &[]), 0.0);
    }

    #[test]
    fn sparse_and_dense_rewards() {
        assert_eq!(sparse_reward(0.04, 0.05), 0.0);
        assert_eq!(sparse_reward(0.06, 0.05), -1.0);
        assert_eq!(dense_reward(0.25), -0.25);
        assert_eq!(reward(RewardKind::Sparse, 0.2, 0.1), -1.0);
        assert_eq!(reward(RewardKind::Sparse, 0.09, 0.1), 0.0);
        assert_eq!(reward(RewardKind::Dense, 0.2, 0.1), -0.2);
    }

    #[test]
    fn success_is_strictly_inside_the_threshold() {
        assert!(is_success(0.049, 0.05));
        assert!(!is_success(0.051, 0.05));
        assert!(!is_success(0.05, 0.05));
        assert!(is_success(0.099, 0.1));
        assert!(!is_success(0.101, 0.1));
    }

    #[test]
    fn goal_rule_applies_distance_then_reward() {
        let sparse = GoalRule::new(0.05, RewardKind::Sparse);
        let dense = GoalRule::new(0.05, RewardKind::Dense);
        let (a, near, far) = ([0.0, 0.0], [0.03, 0.04], [0.3, 0.4]);
        assert_eq!(sparse.reward(&a, &near), 0.0);
        assert_eq!(sparse.reward(&a, &far), -1.0);
        assert!((dense.reward(&a, &far) + 0.5).abs() < 1e-6);
        assert!(sparse.is_success(&a, &[0.03, 0.039]));
        assert!(!sparse.is_success(&a, &far));
    }

    #[test]
    fn shortfall_rule_counts_only_falling_short() {
        assert_eq!(shortfall(&[0.5], &[0.35]), 0.0);
        assert!((shortfall(&[0.1, 2.0], &[0.4, 1.0]) - 0.3).abs() < 1e-6);
        let rule = GoalRule::at_least(1e-6, RewardKind::Sparse);
        assert!(rule.is_success(&[0.35], &[0.35]));
        assert!(rule.is_success(&[1.2], &[0.35]));
        assert!(!rule.is_success(&[0.349], &[0.35]));
        assert_eq!(rule.reward(&[0.2], &[0.35]), -1.0);
        assert_eq!(rule.reward(&[0.4], &[0.35]), 0.0);
        let dense = GoalRule::at_least(1e-6, RewardKind::Dense);
        assert!((dense.reward(&[0.25], &[0.35]) + 0.1).abs() < 1e-6);
        assert_eq!(dense.reward(&[0.5], &[0.35]), 0.0);
    }

    #[test]
    fn lands_on_a_near_goal_and_keeps_direction_for_a_far_one() {
        let near = straight_to_goal(&[0.0, 0.0], &[0.02, -0.01], 0.05);
        assert!((near[0] - 0.4).abs() < 1e-6 && (near[1] + 0.2).abs() < 1e-6);
        let far = straight_to_goal(&[0.0, 0.0], &[0.4, -0.2], 0.05);
        assert!((far[0] - 1.0).abs() < 1e-6 && (far[1] + 0.5).abs() < 1e-6);
    }
}
