//! What a candidate is evaluated on.

use crate::{ConfigError, Hyperparams, SearchSpace, StopRule, TrainOutcome};

/// What one evaluation of one seed produced.
#[derive(Debug, Clone, PartialEq)]
pub enum Outcome {
    /// A function objective's value: the fitness itself (higher is better).
    Value(f64),
    /// A (possibly modelled) training run; the [`crate::Fitness`] scores it.
    Train(TrainOutcome),
}

/// Why an evaluation failed, and whose doing it was.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("{reason}")]
pub struct ObjectiveError {
    /// What went wrong.
    pub reason: String,
    /// Whether the candidate caused it (a result) or the machine did (no result).
    pub cause: FailureCause,
}

impl ObjectiveError {
    /// A failure the candidate caused: the tune records it (fitness −∞) and goes on.
    pub fn candidate(reason: impl Into<String>) -> Self {
        Self {
            reason: reason.into(),
            cause: FailureCause::Candidate,
        }
    }

    /// A failure of the machine the candidate ran on: no result; the evaluation is lost.
    pub fn machine(reason: impl Into<String>) -> Self {
        Self {
            reason: reason.into(),
            cause: FailureCause::Machine,
        }
    }
}

/// Whose doing a failed evaluation or run was.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum FailureCause {
    /// The candidate's: its hyperparameters diverged, drove the agent to non-finite actions,
    /// or do not fit the task. That is a result: recorded as failed (fitness −∞) and cached.
    Candidate,
    /// The machine's: I/O, a physics backend or its bridge, resources, a panic (a bug). That
    /// is no result: nothing is recorded or cached, the tune stops once the running jobs
    /// end, and a resume runs it again.
    Machine,
}

/// The tune settings an objective is built with.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ObjectiveContext {
    /// Epoch cap per evaluation.
    pub max_epochs: u32,
    /// When a run reached its target.
    pub stop: StopRule,
    /// Train to the cap after the target (fitnesses that need the whole curve).
    pub run_to_cap: bool,
}

/// Scores hyperparameters for one seed.
pub trait Objective: Send + Sync {
    /// Evaluates `hyperparams` with `seed`; `epoch_bound` prunes training runs.
    fn evaluate(
        &self,
        hyperparams: &Hyperparams,
        seed: u64,
        epoch_bound: Option<u32>,
    ) -> Result<Outcome, ObjectiveError>;
}

/// An objective configuration (typetag plugin).
#[typetag::serde(tag = "type")]
pub trait ObjectiveConfig: Send + Sync + std::fmt::Debug {
    /// Builds the objective.
    fn build(&self, context: &ObjectiveContext) -> Result<Box<dyn Objective>, ConfigError>;

    /// Checks every field once, and that every searched key means something to this
    /// objective; the error names the field.
    fn validate(&self, space: &SearchSpace) -> Result<(), ConfigError>;

    /// The training run an evaluation makes, for an objective that trains an agent on a
    /// task (what `gadrl run --estimate` times); `None` for one that does not (a test
    /// function, a model of training).
    fn training(&self) -> Option<Training<'_>> {
        None
    }
}

/// What an objective trains: [`ObjectiveConfig::training`].
#[derive(Debug, Clone, Copy)]
pub struct Training<'a> {
    /// The task.
    pub task: &'a dyn crate::EnvConfig,
    /// The agent before the candidate's hyperparameters are set.
    pub agent: &'a dyn crate::AgentConfig,
    /// Test episodes after each epoch.
    pub n_test_episodes: usize,
}
