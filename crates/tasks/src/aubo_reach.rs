//! `aubo_reach`: the paper's fixed AuboReach setup — the action is the new joint state.

use gadrl_core::{Env, EnvConfig, EnvError, EnvSpec, Obs, RewardKind, Step};
use serde::{Deserialize, Serialize};

use crate::aubo::{self, FIXED_GOAL, FIXED_START, JOINTS, JOINT_LIMIT};
use crate::GoalTask;

/// The task's type name (`type = "aubo_reach"`).
pub const NAME: &str = "aubo_reach";
/// Episode length T.
pub const MAX_EPISODE_STEPS: usize = 50;

/// Configuration of `aubo_reach`.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct AuboReachConfig {
    /// Sparse (default) or dense reward.
    pub reward: RewardKind,
}

#[typetag::serde(name = "aubo_reach")]
impl EnvConfig for AuboReachConfig {
    fn build(&self, seed: u64) -> Result<Box<dyn Env>, EnvError> {
        Ok(Box::new(AuboReach::new(self, seed)))
    }
}

/// The `aubo_reach` environment: start [`FIXED_START`], goal [`FIXED_GOAL`]; each action
/// (clipped to ±1.7 rad) becomes the joint state.
#[derive(Debug, Clone)]
pub struct AuboReach {
    task: GoalTask,
    q: [f32; JOINTS],
}

impl AuboReach {
    /// Builds the environment from `config`, its RNG seeded with `seed` (the task draws
    /// nothing, so the seed changes nothing).
    pub fn new(config: &AuboReachConfig, seed: u64) -> Self {
        Self {
            task: aubo::kinematic_task(NAME, JOINT_LIMIT, MAX_EPISODE_STEPS, config.reward, seed),
            q: FIXED_START,
        }
    }

    fn obs(&self) -> Obs {
        aubo::observation(&self.q, &FIXED_GOAL)
    }
}

impl Env for AuboReach {
    fn spec(&self) -> &EnvSpec {
        &self.task.spec
    }

    fn reset(&mut self, seed: Option<u64>) -> Result<Obs, EnvError> {
        self.task.begin(seed);
        self.q = FIXED_START;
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
            *q = self.task.clip(i, a);
        }
        aubo::observation_into(&self.q, &FIXED_GOAL, &mut out.obs);
        self.task.finish_into(out);
        Ok(())
    }

    fn compute_reward(&self, achieved: &[f32], desired: &[f32]) -> f32 {
        self.task.reward(achieved, desired)
    }
}

/// The scripted expert: asks for the goal itself as the next joint state.
pub fn expert_action(obs: &Obs) -> Vec<f32> {
    obs.desired_goal
        .iter()
        .map(|&g| aubo::clamp_joint(g))
        .collect()
}
