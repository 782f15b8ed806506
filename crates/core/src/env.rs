//! Goal-conditioned episodic environments (Gymnasium-Robotics' GoalEnv shape).

use serde::{Deserialize, Serialize};

use crate::{ConfigError, FailureCause};

/// The fixed facts about a task that agents and the trainer need.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct EnvSpec {
    /// Registered task name, e.g. `point_reach`.
    pub name: String,
    /// Length of [`Obs::observation`].
    pub obs_dim: usize,
    /// Length of the achieved and desired goals.
    pub goal_dim: usize,
    /// Length of an action.
    pub action_dim: usize,
    /// Lower action bound per dimension.
    pub action_low: Vec<f32>,
    /// Upper action bound per dimension.
    pub action_high: Vec<f32>,
    /// Episode length T: episodes are truncated after this many steps.
    pub max_episode_steps: usize,
    /// Control time step in seconds.
    pub dt: f32,
    /// Training episodes that make one epoch on this task: the unit every agent counts in, so
    /// epochs compare across agents.
    pub epoch_episodes: usize,
}

/// One observation of a goal-conditioned task.
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
pub struct Obs {
    /// The agent's observation proper.
    pub observation: Vec<f32>,
    /// The goal the task has reached so far (e.g. the gripper or object position).
    pub achieved_goal: Vec<f32>,
    /// The goal the episode asks for.
    pub desired_goal: Vec<f32>,
}

/// What one environment step returns.
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
pub struct Step {
    /// The observation after the step.
    pub obs: Obs,
    /// The reward for the transition.
    pub reward: f32,
    /// The episode ended by the task's own rule (never for the Fetch-style tasks).
    pub terminated: bool,
    /// The episode hit its step limit T.
    pub truncated: bool,
    /// The task counts the current state as a success.
    pub is_success: bool,
}

/// Sparse or dense reward; every task config has this option (default sparse).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum RewardKind {
    /// `-(d > threshold)`: 0 on success, −1 otherwise.
    #[default]
    Sparse,
    /// `-d`: minus the goal distance.
    Dense,
}

/// Errors an environment can report.
#[derive(Debug, thiserror::Error)]
pub enum EnvError {
    /// The action has the wrong length.
    #[error("action has {got} components, the task expects {expected}")]
    ActionDim {
        /// Expected length.
        expected: usize,
        /// Given length.
        got: usize,
    },
    /// The action holds NaN or infinity.
    #[error("action holds a non-finite value")]
    NonFiniteAction,
    /// `step` was called before `reset` or after the episode ended.
    #[error("step called on an episode that is not running (call reset first)")]
    NotRunning,
    /// The configuration cannot build this environment.
    #[error(transparent)]
    Config(#[from] ConfigError),
    /// A physics backend or bridge failed.
    #[error("backend error: {0}")]
    Backend(String),
    /// The task cannot do what was asked (e.g. start from a recorded observation).
    #[error("{0}")]
    Unsupported(String),
}

impl EnvError {
    /// Whose doing the failure was (see [`FailureCause`]): a non-finite action (an agent
    /// driven there by its hyperparameters) and a config the task cannot build are the
    /// candidate's; the backend or its bridge failing (a Python exception, a model file that
    /// cannot be written) and misuse (a wrong action length, a step outside an episode) are
    /// the machine's.
    pub fn cause(&self) -> FailureCause {
        match self {
            Self::NonFiniteAction | Self::Config(_) => FailureCause::Candidate,
            Self::ActionDim { .. } | Self::NotRunning | Self::Backend(_) | Self::Unsupported(_) => {
                FailureCause::Machine
            }
        }
    }
}

/// A goal-conditioned episodic environment.
pub trait Env: Send {
    /// The task's fixed dimensions and limits.
    fn spec(&self) -> &EnvSpec;

    /// Starts an episode. `Some(seed)` reseeds the task's RNG (Gymnasium semantics); `None`
    /// continues its stream.
    fn reset(&mut self, seed: Option<u64>) -> Result<Obs, EnvError>;

    /// Applies one action (clipped to the action bounds by the task).
    fn step(&mut self, action: &[f32]) -> Result<Step, EnvError>;

    /// [`Env::step`] into a reused `out` (rollouts call this every step): a task that
    /// overrides it writes into `out`'s buffers and allocates nothing.
    fn step_into(&mut self, action: &[f32], out: &mut Step) -> Result<(), EnvError> {
        *out = self.step(action)?;
        Ok(())
    }

    /// Starts an episode from the state a recorded observation shows (its reset in a golden
    /// file): how a backend replays another backend's episodes, whose starts came from that
    /// backend's RNG. A task whose state the observation does not determine returns
    /// [`EnvError::Unsupported`] (the default).
    fn reset_to(&mut self, recorded: &Obs) -> Result<Obs, EnvError> {
        let _ = recorded;
        Err(EnvError::Unsupported(format!(
            "{} cannot start from a recorded observation",
            self.spec().name
        )))
    }

    /// What the world looks like now, for drawing; `None` (the default) for a task without
    /// a physical world.
    fn scene(&self) -> Option<crate::Scene> {
        None
    }

    /// The reward the task would give for reaching `achieved` when `desired` was asked for.
    fn compute_reward(&self, achieved: &[f32], desired: &[f32]) -> f32;

    /// [`Env::compute_reward`] over goals packed `goal_dim` apart; HER relabels with it.
    fn compute_rewards(&self, achieved: &[f32], desired: &[f32], out: &mut [f32]) {
        let g = self.spec().goal_dim.max(1);
        for ((a, d), r) in achieved
            .chunks_exact(g)
            .zip(desired.chunks_exact(g))
            .zip(out.iter_mut())
        {
            *r = self.compute_reward(a, d);
        }
    }
}

/// A task configuration (typetag plugin, `type = "..."` in TOML): builds an [`Env`].
#[typetag::serde(tag = "type")]
pub trait EnvConfig: Send + Sync + std::fmt::Debug {
    /// Builds the environment; `seed` seeds its RNG until the first `reset(Some(_))`.
    fn build(&self, seed: u64) -> Result<Box<dyn Env>, EnvError>;

    /// Checks every field once; the error names the field.
    fn validate(&self) -> Result<(), ConfigError> {
        Ok(())
    }
}

/// Checks an action's length and finiteness for `spec`.
pub fn check_action(spec: &EnvSpec, action: &[f32]) -> Result<(), EnvError> {
    if action.len() != spec.action_dim {
        return Err(EnvError::ActionDim {
            expected: spec.action_dim,
            got: action.len(),
        });
    }
    if action.iter().any(|a| !a.is_finite()) {
        return Err(EnvError::NonFiniteAction);
    }
    Ok(())
}
