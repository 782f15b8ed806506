//! What a tune writes besides its evaluation log: the checkpoint (`state.json`), the best so
//! far (`best.json`), and the counters both are made from.

use serde::{Deserialize, Serialize};

use crate::{fitness_serde, EvalStatus, Evaluation, Genome, Hyperparams, Scored};

/// Version of the `state.json` and `best.json` layouts (documented in `docs/results.md`).
pub const STATE_SCHEMA: u32 = 1;

/// The checkpoint: the optimizer's state after its last `tell`, and what made the tune. The
/// evaluations themselves live in `evaluations.jsonl`; counters are recomputed from it.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct TuneState {
    /// Layout version.
    pub schema: u32,
    /// gadrl version that wrote it.
    pub gadrl_version: String,
    /// The resolved tune config; a resume must match it.
    pub config: serde_json::Value,
    /// Batches asked, evaluated and told so far.
    pub batches_done: u64,
    /// Records in `evaluations.jsonl` when this state was written: a resume finding fewer
    /// replays the log from the first batch instead of loading the optimizer's state, and
    /// one finding none refuses (the log was lost or replaced).
    #[serde(default)]
    pub evaluations: u64,
    /// The optimizer's own state.
    pub optimizer: serde_json::Value,
    /// Jobs a cluster executor was running when this was written (found again on resume).
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub running: Vec<crate::JobHandle>,
}

/// What a tune cost so far, as counted from its evaluation records.
#[derive(Debug, Clone, Default, PartialEq, Eq, Serialize, Deserialize)]
pub struct CostCounters {
    /// Evaluation records (cached ones included).
    pub evaluations: u64,
    /// Evaluations actually run (cache hits excluded).
    pub evaluated: u64,
    /// Candidates answered from the genome cache.
    pub cache_hits: u64,
    /// Failed evaluations.
    pub failed: u64,
    /// Evaluations stopped by their epoch bound.
    pub pruned: u64,
    /// Epochs trained over all evaluations.
    pub epochs_trained: u64,
}

impl CostCounters {
    /// Counts one more record.
    pub fn count(&mut self, e: &Evaluation) {
        self.evaluations += 1;
        if e.cached_of.is_some() {
            self.cache_hits += 1;
            return;
        }
        self.evaluated += 1;
        match e.status {
            EvalStatus::Failed { .. } => self.failed += 1,
            EvalStatus::Pruned { .. } => self.pruned += 1,
            EvalStatus::Ok => {}
        }
        self.epochs_trained += u64::from(e.epochs_trained);
    }
}

/// What a tune has done so far.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
pub struct TuneSummary {
    /// The counters.
    pub cost: CostCounters,
    /// The best candidate so far.
    pub best: Option<Scored>,
    /// The best candidate's mean epochs to target.
    pub best_epochs_to_target: Option<f64>,
}

/// `best.json`: the best hyperparameters found and what finding them cost.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct BestRecord {
    /// Layout version.
    pub schema: u32,
    /// gadrl version.
    pub gadrl_version: String,
    /// The tune's seed.
    pub seed: u64,
    /// True once the optimizer finished.
    pub finished: bool,
    /// Ask index of the best candidate (the best measured fitness: a pruned run's bound
    /// never counts).
    pub index: Option<u64>,
    /// The seeds its evaluation trained on (`gadrl train --seed` reproduces each).
    #[serde(default)]
    pub seeds: Vec<u64>,
    /// Its genome.
    pub genome: Option<Genome>,
    /// Its hyperparameters.
    pub hyperparams: Option<Hyperparams>,
    /// Its fitness.
    #[serde(with = "fitness_serde")]
    pub fitness: f64,
    /// Its mean epochs to target.
    pub epochs_to_target: Option<f64>,
    /// Counters.
    #[serde(flatten)]
    pub cost: CostCounters,
}

/// Fixed settings of a tune.
#[derive(Debug, Clone, PartialEq)]
pub struct TuneSettings {
    /// Drives the optimizer and the evaluation seeds.
    pub seed: u64,
    /// Seeds averaged per evaluation.
    pub seeds_per_evaluation: usize,
    /// Epoch cap per evaluation (for the fitness's pruning bound).
    pub max_epochs: u32,
    /// Run evaluations in parallel on rayon's global pool.
    pub parallel: bool,
    /// The resolved config, stored in the checkpoint.
    pub config: serde_json::Value,
}

impl TuneSettings {
    /// A tune driven from code rather than a file: one seed per evaluation, evaluations one at
    /// a time ([`crate::Tuner::set_parallel`] changes that), no recorded config.
    pub fn in_code(seed: u64, max_epochs: u32) -> Self {
        Self {
            seed,
            seeds_per_evaluation: 1,
            max_epochs,
            parallel: false,
            config: serde_json::Value::Null,
        }
    }
}
