//! `point_reach`: a point moved straight by its action towards a random goal (tests, examples).

use gadrl_core::{ConfigError, Env, EnvConfig, EnvError, EnvSpec, Obs, RewardKind, Step};
use rand::Rng;
use serde::{Deserialize, Serialize};

use crate::goal::straight_to_goal;
use crate::goal::GoalRule;
use crate::GoalTask;

/// The task's type name (`type = "point_reach"`).
pub const NAME: &str = "point_reach";
/// Displacement per unit of action.
pub const STEP_SCALE: f32 = 0.05;
/// Goals are uniform in `[−GOAL_RANGE, GOAL_RANGE]^dim`.
pub const GOAL_RANGE: f32 = 0.5;
/// Success distance.
pub const SUCCESS_THRESHOLD: f32 = 0.05;
/// Episode length T.
pub const MAX_EPISODE_STEPS: usize = 50;
/// Control time step in seconds.
pub const DT: f32 = 0.04;
/// Training episodes per epoch.
pub const EPOCH_EPISODES: usize = 20;
/// Largest allowed `dim`.
pub const MAX_DIM: usize = 64;

/// Configuration of `point_reach`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct PointReachConfig {
    /// Sparse (default) or dense reward.
    pub reward: RewardKind,
    /// Dimension of the space the point moves in (1 to 64, default 3).
    pub dim: usize,
}

impl Default for PointReachConfig {
    fn default() -> Self {
        Self {
            reward: RewardKind::Sparse,
            dim: 3,
        }
    }
}

#[typetag::serde(name = "point_reach")]
impl EnvConfig for PointReachConfig {
    fn build(&self, seed: u64) -> Result<Box<dyn Env>, EnvError> {
        Ok(Box::new(PointReach::new(self, seed)?))
    }

    fn validate(&self) -> Result<(), ConfigError> {
        if self.dim == 0 || self.dim > MAX_DIM {
            return Err(ConfigError::new(
                "dim",
                format!("must be between 1 and {MAX_DIM}, got {}", self.dim),
            ));
        }
        Ok(())
    }
}

/// The `point_reach` environment: a point starting at the origin, moved by
/// `STEP_SCALE · action` per step (action in `[−1, 1]^dim`), towards a goal uniform in
/// `[−0.5, 0.5]^dim`. Observation and achieved goal are the position.
#[derive(Debug, Clone)]
pub struct PointReach {
    task: GoalTask,
    pos: Vec<f32>,
    goal: Vec<f32>,
}

impl PointReach {
    /// Builds the environment from a validated `config`, its RNG seeded with `seed`.
    pub fn new(config: &PointReachConfig, seed: u64) -> Result<Self, EnvError> {
        config.validate()?;
        let dim = config.dim;
        let spec = EnvSpec {
            name: NAME.into(),
            obs_dim: dim,
            goal_dim: dim,
            action_dim: dim,
            action_low: vec![-1.0; dim],
            action_high: vec![1.0; dim],
            max_episode_steps: MAX_EPISODE_STEPS,
            dt: DT,
            epoch_episodes: EPOCH_EPISODES,
        };
        Ok(Self {
            task: GoalTask::new(spec, GoalRule::new(SUCCESS_THRESHOLD, config.reward), seed),
            pos: vec![0.0; dim],
            goal: vec![0.0; dim],
        })
    }

    fn obs(&self) -> Obs {
        Obs {
            observation: self.pos.clone(),
            achieved_goal: self.pos.clone(),
            desired_goal: self.goal.clone(),
        }
    }
}

impl Env for PointReach {
    fn spec(&self) -> &EnvSpec {
        &self.task.spec
    }

    fn reset(&mut self, seed: Option<u64>) -> Result<Obs, EnvError> {
        let rng = self.task.begin(seed);
        for g in &mut self.goal {
            *g = rng.gen_range(-GOAL_RANGE..=GOAL_RANGE);
        }
        self.pos.fill(0.0);
        Ok(self.obs())
    }

    fn step(&mut self, action: &[f32]) -> Result<Step, EnvError> {
        let mut out = Step::default();
        self.step_into(action, &mut out)?;
        Ok(out)
    }

    fn step_into(&mut self, action: &[f32], out: &mut Step) -> Result<(), EnvError> {
        self.task.check(action)?;
        for (i, (p, &a)) in self.pos.iter_mut().zip(action).enumerate() {
            *p += STEP_SCALE * self.task.clip(i, a);
        }
        for (buf, src) in [
            (&mut out.obs.observation, &self.pos),
            (&mut out.obs.achieved_goal, &self.pos),
            (&mut out.obs.desired_goal, &self.goal),
        ] {
            buf.clear();
            buf.extend_from_slice(src);
        }
        self.task.finish_into(out);
        Ok(())
    }

    fn compute_reward(&self, achieved: &[f32], desired: &[f32]) -> f32 {
        self.task.reward(achieved, desired)
    }
}

/// The scripted expert: moves straight to the goal, as fast as the clipped action allows.
pub fn expert_action(obs: &Obs) -> Vec<f32> {
    straight_to_goal(&obs.achieved_goal, &obs.desired_goal, STEP_SCALE)
}
