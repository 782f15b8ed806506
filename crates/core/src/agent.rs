//! Learning agents and their configs.

use std::path::Path;

use serde::{Deserialize, Serialize};

use crate::{ConfigError, EnvError, EnvSpec, FailureCause, Obs, VecEnv};

/// How an agent should act.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub enum ActMode {
    /// With the agent's exploration (noise, random actions).
    Explore,
    /// The deterministic / mean action, as in test episodes.
    Greedy,
}

/// What the trainer asks of one epoch.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct EpochPlan {
    /// 1-based epoch number.
    pub epoch: u32,
    /// Training episodes that make one epoch on this task ([`EnvSpec::epoch_episodes`]).
    pub episodes: usize,
}

/// What one epoch of training did (counts for this epoch only).
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
pub struct EpochStats {
    /// Training episodes run.
    pub episodes: u64,
    /// Environment steps taken.
    pub env_steps: u64,
    /// Gradient steps (network updates) made.
    pub gradient_steps: u64,
    /// The epoch's losses and diagnostics (means over its updates), under the names the
    /// agent's config lists in [`AgentConfig::diagnostic_names`].
    #[serde(default)]
    pub diagnostics: Vec<(String, f64)>,
}

/// Errors an agent can report.
#[derive(Debug, thiserror::Error)]
pub enum AgentError {
    /// A loss or weight became NaN or infinite.
    #[error("training diverged: {0}")]
    Diverged(String),
    /// The environment failed.
    #[error(transparent)]
    Env(#[from] EnvError),
    /// The configuration is invalid for this task.
    #[error(transparent)]
    Config(#[from] ConfigError),
    /// Saving or loading failed.
    #[error("{context}: {source}")]
    Io {
        /// What was being done.
        context: String,
        /// The underlying error.
        source: std::io::Error,
    },
    /// The task ended an episode earlier than the agent can learn from.
    #[error("{agent} needs episodes of exactly {steps} steps; the task ended one early")]
    EpisodeLength {
        /// The agent type.
        agent: &'static str,
        /// The episode length it needs.
        steps: usize,
    },
    /// An action buffer of the wrong length.
    #[error("action buffer of {got} for {expected} action components")]
    ActionBuffer {
        /// The task's action width.
        expected: usize,
        /// The buffer's length.
        got: usize,
    },
    /// A saved agent that does not fit: another format or type, another task's shapes.
    #[error("{}: {reason}", path.display())]
    SavedAgent {
        /// The file.
        path: std::path::PathBuf,
        /// What does not fit.
        reason: String,
    },
    /// The agent's own machinery failed (e.g. a network given inputs of the wrong shape).
    #[error(transparent)]
    Internal(Box<dyn std::error::Error + Send + Sync>),
}

impl AgentError {
    /// Whose doing the failure was (see [`FailureCause`]): divergence and a config that does
    /// not fit are the candidate's; I/O, buffers of the wrong length, a saved agent that does
    /// not fit, an episode of the wrong length and internal errors are not.
    pub fn cause(&self) -> FailureCause {
        match self {
            Self::Diverged(_) | Self::Config(_) => FailureCause::Candidate,
            Self::Env(e) => e.cause(),
            Self::Io { .. }
            | Self::EpisodeLength { .. }
            | Self::ActionBuffer { .. }
            | Self::SavedAgent { .. }
            | Self::Internal(_) => FailureCause::Machine,
        }
    }
}

/// A learner. The trainer calls [`Agent::train_epoch`] then runs greedy test episodes with
/// [`Agent::act`].
pub trait Agent: Send {
    /// Writes the action for `obs` into `action` (length = the spec's action dim).
    fn act(&mut self, obs: &Obs, mode: ActMode, action: &mut [f32]) -> Result<(), AgentError>;

    /// Runs one epoch of this agent's own kind of learning on `envs`.
    fn train_epoch(
        &mut self,
        envs: &mut VecEnv,
        plan: &EpochPlan,
    ) -> Result<EpochStats, AgentError>;

    /// Saves everything needed to act as now (weights, normaliser, config) under `path`.
    fn save(&self, path: &Path) -> Result<(), AgentError>;

    /// Replaces this agent's learned state by the one saved under `path`.
    fn load(&mut self, path: &Path) -> Result<(), AgentError>;
}

/// An agent configuration (typetag plugin): its fields are its hyperparameters.
#[typetag::serde(tag = "type")]
pub trait AgentConfig: Send + Sync + std::fmt::Debug {
    /// Builds an agent for `spec`, seeded with `seed`: checks the config (its fields and
    /// what depends on the task) once, here, so a run validates it exactly once.
    fn build(&self, spec: &EnvSpec, seed: u64) -> Result<Box<dyn Agent>, AgentError>;

    /// How many environments the agent's rollouts run in parallel.
    fn n_envs(&self) -> usize {
        1
    }

    /// Emulated parallel workers: the trainer asks for `workers ×` the task's epoch episodes
    /// and runs `workers ×` its test episodes, so an epoch means what one of n workers' did.
    fn workers(&self) -> usize {
        1
    }

    /// The names of the losses and diagnostics this agent reports per epoch
    /// ([`EpochStats::diagnostics`]), fixed before training so `progress.csv` has a column
    /// for each.
    fn diagnostic_names(&self) -> Vec<&'static str> {
        Vec::new()
    }

    /// Checks every field once; the error names the field.
    fn validate(&self) -> Result<(), ConfigError> {
        Ok(())
    }

    /// Checks what depends on the task (e.g. an action scale that follows its bounds).
    fn validate_for(&self, _spec: &EnvSpec) -> Result<(), ConfigError> {
        Ok(())
    }
}
