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

/// Why an evaluation failed. The tune records it and goes on.
#[derive(Debug, thiserror::Error)]
#[error("{0}")]
pub struct ObjectiveError(pub String);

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
}
