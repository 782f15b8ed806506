//! Ask/tell optimizers: the optimizer steps, the [`crate::Tuner`] drives.

use std::sync::Arc;

use serde::{Deserialize, Serialize};

use crate::{
    fitness_serde, optional_fitness_serde, ConfigError, Encoding, Genome, Hyperparams, SearchSpace,
};

/// One point the optimizer wants evaluated.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Candidate {
    /// Position in the tune's ask order (0, 1, 2, …), stable across resumes.
    pub index: u64,
    /// The genome, for genome-based optimizers; it keys the cache.
    pub genome: Option<Genome>,
    /// The decoded hyperparameters.
    pub hyperparams: Hyperparams,
    /// The candidate matters only if its fitness strictly beats this (exact pruning): the
    /// driver turns it into an epoch bound through the [`crate::Fitness`].
    #[serde(
        default,
        skip_serializing_if = "Option::is_none",
        with = "optional_fitness_serde"
    )]
    pub must_beat: Option<f64>,
}

/// A candidate with its fitness.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Scored {
    /// Ask-order index.
    pub index: u64,
    /// The genome, if any.
    pub genome: Option<Genome>,
    /// The hyperparameters.
    pub hyperparams: Hyperparams,
    /// Its fitness (higher is better; failed = −∞, written as null).
    #[serde(with = "fitness_serde")]
    pub fitness: f64,
}

impl Scored {
    /// `candidate` scored `fitness`.
    pub fn new(candidate: &Candidate, fitness: f64) -> Self {
        Self {
            index: candidate.index,
            genome: candidate.genome.clone(),
            hyperparams: candidate.hyperparams.clone(),
            fitness,
        }
    }
}

/// Why an optimizer could not go on.
#[derive(Debug, thiserror::Error)]
pub enum OptimizerError {
    /// `tell` got a different number of results than the last `ask` asked for.
    #[error("tell got {got} results for {asked} asked candidates")]
    TellMismatch {
        /// Candidates asked.
        asked: usize,
        /// Results told.
        got: usize,
    },
    /// The configuration does not fit the space.
    #[error(transparent)]
    Config(#[from] ConfigError),
    /// A saved state could not be read.
    #[error("optimizer state: {0}")]
    State(String),
    /// Decoding a genome failed.
    #[error(transparent)]
    Encoding(#[from] crate::EncodingError),
}

/// An ask/tell optimizer. It owns only its own state (population, RNG, counters); the driver
/// owns the loop, the objective and the files.
pub trait Optimizer: Send {
    /// The next batch to evaluate; empty once finished.
    fn ask(&mut self) -> Result<Vec<Candidate>, OptimizerError>;

    /// The fitnesses of the last `ask`'s candidates, in ask order.
    fn tell(&mut self, fitness: &[f64]) -> Result<(), OptimizerError>;

    /// The best scored candidate so far.
    fn best(&self) -> Option<Scored>;

    /// True when nothing more will be asked.
    fn is_finished(&self) -> bool;

    /// Everything needed to continue from here, as JSON (a checkpoint between batches).
    fn save_state(&self) -> Result<serde_json::Value, OptimizerError>;

    /// Continues from a [`Optimizer::save_state`] of an optimizer built from the same config.
    fn load_state(&mut self, state: serde_json::Value) -> Result<(), OptimizerError>;

    /// The current population with fitnesses, for optimizers that have one.
    fn population(&self) -> Vec<Scored> {
        Vec::new()
    }

    /// The asynchronous protocol, for an optimizer that has one: the driver then asks and
    /// tells through it, one candidate at a time, instead of batch by batch. `None` (the
    /// default): batches only.
    fn as_async(&mut self) -> Option<&mut dyn AsyncOptimizer> {
        None
    }
}

/// The asynchronous protocol: candidates asked whenever an evaluation slot frees and told
/// one by one as their results arrive, in any order. An optimizer offers it through
/// [`Optimizer::as_async`]; its state ([`Optimizer::save_state`]) keeps what is in flight.
pub trait AsyncOptimizer: Send {
    /// At most `n` new candidates that can be evaluated now (fewer, or none, while the
    /// optimizer waits for results it needs). Candidates come one at a time from the
    /// optimizer's state, so the first k of `ask_more(n)` are those of `ask_more(k)`.
    fn ask_more(&mut self, n: usize) -> Result<Vec<Candidate>, OptimizerError>;

    /// The fitness of the asked candidate `index`, in any order.
    fn tell_one(&mut self, index: u64, fitness: f64) -> Result<(), OptimizerError>;

    /// The candidates asked and not yet told, in ask order.
    fn in_flight(&self) -> Vec<Candidate>;
}

/// What an optimizer is built over.
#[derive(Debug, Clone)]
pub struct OptimizerContext {
    /// The searched space.
    pub space: SearchSpace,
    /// The genome layout over it.
    pub encoding: Arc<dyn Encoding>,
    /// The tune's seed; the optimizer's RNG derives from it.
    pub seed: u64,
    /// How many of the best candidates the tune's result must return exactly: 1 (the best
    /// only) for a plain tune, k for a study's `reevaluate_top = k`, which re-runs the tune's
    /// top k on fresh seeds. The ranking is the study's: records with a measured fitness (not
    /// failed, not pruned, not cache copies) by fitness, ties to the earlier index. An
    /// optimizer that prunes through [`Candidate::must_beat`] may do so for every candidate
    /// that can no longer enter these `keep`, and must not for any other; one that does not
    /// prune ignores it. At least 1 (0 reads as 1).
    pub keep: usize,
    /// Sets the search asks first, in order, before any of its own (the agent's defaults,
    /// sets the user names: Optuna's `enqueue_trial`), evaluated and told like any other and
    /// counted in its budget, so it never chooses worse than its best start. Each is put on
    /// the space's grid: clamped to each range and rounded to the nearest value the space
    /// can hold ([`crate::Encoding::encode`]); keys outside the space are ignored. A GA puts
    /// them in its initial population, random search and TPE ask them first, CMA-ES asks
    /// them as a batch of their own and starts its mean at the best of them.
    pub initial: Vec<crate::Hyperparams>,
}

/// An optimizer configuration (typetag plugin).
#[typetag::serde(tag = "type")]
pub trait OptimizerConfig: Send + Sync + std::fmt::Debug {
    /// Builds a fresh optimizer.
    fn build(&self, context: &OptimizerContext) -> Result<Box<dyn Optimizer>, OptimizerError>;

    /// Checks every field once; the error names the field.
    fn validate(&self) -> Result<(), ConfigError> {
        Ok(())
    }

    /// At most this many candidates will be asked (for progress bars), if known.
    fn max_candidates(&self, _space: &SearchSpace) -> Option<u64> {
        None
    }
}
