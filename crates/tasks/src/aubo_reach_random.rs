//! `aubo_reach_random`: AuboReach with random start and goal, joints moved by 0.05·action.

use gadrl_core::{Env, EnvConfig, EnvError, EnvSpec, Obs, RewardKind, Step};
use serde::{Deserialize, Serialize};

use crate::aubo::{self, JOINTS};
use crate::goal::straight_to_goal;
use crate::GoalTask;

/// The task's type name (`type = "aubo_reach_random"`).
pub const NAME: &str = "aubo_reach_random";
/// Joint displacement (radians) per unit of action.
pub const STEP_SCALE: f32 = 0.05;
/// Episode length T.
pub const MAX_EPISODE_STEPS: usize = 200;

/// Configuration of `aubo_reach_random`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct AuboReachRandomConfig {
    /// Dense (default for this task) or sparse reward.
    pub reward: RewardKind,
}

impl Default for AuboReachRandomConfig {
    fn default() -> Self {
        Self {
            reward: RewardKind::Dense,
        }
    }
}

#[typetag::serde(name = "aubo_reach_random")]
impl EnvConfig for AuboReachRandomConfig {
    fn build(&self, seed: u64) -> Result<Box<dyn Env>, EnvError> {
        Ok(Box::new(AuboReachRandom::new(self, seed)))
    }
}

/// The `aubo_reach_random` environment: start and goal uniform in `[−1.7, 1.7]^4` at reset;
/// `q += 0.05·a` per step (`a ∈ [−1, 1]^4`), clipped to the joint range.
#[derive(Debug, Clone)]
pub struct AuboReachRandom {
    task: GoalTask,
    q: [f32; JOINTS],
    goal: [f32; JOINTS],
}

impl AuboReachRandom {
    /// Builds the environment from `config`, its RNG seeded with `seed`.
    pub fn new(config: &AuboReachRandomConfig, seed: u64) -> Self {
        Self {
            task: aubo::kinematic_task(NAME, 1.0, MAX_EPISODE_STEPS, config.reward, seed),
            q: [0.0; JOINTS],
            goal: [0.0; JOINTS],
        }
    }

    fn obs(&self) -> Obs {
        aubo::observation(&self.q, &self.goal)
    }
}

impl Env for AuboReachRandom {
    fn spec(&self) -> &EnvSpec {
        &self.task.spec
    }

    fn reset(&mut self, seed: Option<u64>) -> Result<Obs, EnvError> {
        let rng = self.task.begin(seed);
        self.q = aubo::sample_joints(rng);
        self.goal = aubo::sample_joints(rng);
        Ok(self.obs())
    }

    fn step(&mut self, action: &[f32]) -> Result<Step, EnvError> {
        let mut out = Step::default();
        self.step_into(action, &mut out)?;
        Ok(out)
    }

    fn step_into(&mut self, action: &[f32], out: &mut Step) -> Result<(), EnvError> {
        self.task.check(action)?;
        for (i, (q, &a)) in self.q.iter_mut().zip(action).enumerate() {
            *q = aubo::clamp_joint(*q + STEP_SCALE * self.task.clip(i, a));
        }
        aubo::observation_into(&self.q, &self.goal, &mut out.obs);
        self.task.finish_into(out);
        Ok(())
    }

    fn compute_reward(&self, achieved: &[f32], desired: &[f32]) -> f32 {
        self.task.reward(achieved, desired)
    }
}

/// The scripted expert: moves the joints straight to the goal, as fast as the clipped action
/// allows.
pub fn expert_action(obs: &Obs) -> Vec<f32> {
    straight_to_goal(&obs.achieved_goal, &obs.desired_goal, STEP_SCALE)
}
