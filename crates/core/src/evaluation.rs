//! The evaluation record: one line of `evaluations.jsonl`.

use serde::{Deserialize, Serialize};

use crate::{Genome, Hyperparams};

/// Version of the evaluation record layout (documented in `docs/results.md`).
pub const EVALUATION_SCHEMA: u32 = 2;

/// How an evaluation ended.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(tag = "kind", rename_all = "snake_case")]
pub enum EvalStatus {
    /// Ran to its stop rule or cap.
    Ok,
    /// Failed (panic, divergence, env error); it gets the worst fitness.
    Failed {
        /// What went wrong.
        reason: String,
    },
    /// Stopped by its epoch bound: it could no longer matter. Its `fitness` is the bound it
    /// was told to the optimizer as (an upper bound, not a measurement).
    Pruned {
        /// Epochs run.
        at: u32,
    },
}

/// One seed's run inside an evaluation.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct SeedRun {
    /// The seed.
    pub seed: u64,
    /// Epoch at which the stop rule first held.
    pub epochs_to_target: Option<u32>,
    /// Test success rate per epoch.
    pub success: Vec<f64>,
    /// Mean test return per epoch.
    #[serde(rename = "return")]
    pub returns: Vec<f64>,
}

/// One evaluated candidate.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Evaluation {
    /// Record layout version.
    pub schema: u32,
    /// Ask-order index.
    pub index: u64,
    /// The optimizer batch (for the GA, the generation; 0 is the initial population) in
    /// which it was asked. Absent in records written before gadrl 0.1 kept it.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub batch: Option<u64>,
    /// The genome, for genome-based optimizers.
    pub genome: Option<Genome>,
    /// The hyperparameters evaluated.
    pub hyperparams: Hyperparams,
    /// The evaluation seeds.
    pub seeds: Vec<u64>,
    /// How it ended (a cache hit keeps the status of the record it copies, `pruned` included).
    pub status: EvalStatus,
    /// Set when nothing ran: the same genome was evaluated before, by this record.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub cached_of: Option<u64>,
    /// The fitness (null = failed; for a pruned record, the bound it could not beat).
    #[serde(with = "fitness_serde")]
    pub fitness: f64,
    /// Mean over seeds of the epochs to target; null if any seed never reached it.
    pub epochs_to_target: Option<f64>,
    /// Epochs trained by this evaluation (0 when cached).
    pub epochs_trained: u32,
    /// Per-seed curves (empty for function objectives).
    pub runs: Vec<SeedRun>,
    /// Function objectives' raw value.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub value: Option<f64>,
    /// Wall seconds spent.
    pub wall_s: f64,
}

impl Evaluation {
    /// A failed evaluation of `candidate` on `seeds` that trained nothing, with its reason.
    pub fn failed(candidate: &crate::Candidate, seeds: &[u64], reason: String) -> Self {
        Self::untrained(candidate, seeds, EvalStatus::Failed { reason })
    }

    /// The record of `candidate` on `seeds` with `status`, before any result: nothing
    /// trained, the worst fitness.
    pub fn untrained(candidate: &crate::Candidate, seeds: &[u64], status: EvalStatus) -> Self {
        Evaluation {
            schema: EVALUATION_SCHEMA,
            index: candidate.index,
            batch: None,
            genome: candidate.genome.clone(),
            hyperparams: candidate.hyperparams.clone(),
            seeds: seeds.to_vec(),
            status,
            cached_of: None,
            fitness: f64::NEG_INFINITY,
            epochs_to_target: None,
            epochs_trained: 0,
            runs: Vec::new(),
            value: None,
            wall_s: 0.0,
        }
    }

    /// Whether `fitness` was measured: not failed, not a pruned run's bound.
    pub fn has_measured_fitness(&self) -> bool {
        matches!(self.status, EvalStatus::Ok) && self.fitness.is_finite()
    }
}

/// Serde for fitnesses: −∞ (failed) is written as `null`, since JSON has no infinities.
pub mod fitness_serde {
    use serde::{Deserialize, Deserializer, Serializer};

    /// Writes a finite fitness as a number, anything else as null.
    pub fn serialize<S: Serializer>(value: &f64, s: S) -> Result<S::Ok, S::Error> {
        if value.is_finite() {
            s.serialize_f64(*value)
        } else {
            s.serialize_none()
        }
    }

    /// Reads null as −∞.
    pub fn deserialize<'de, D: Deserializer<'de>>(d: D) -> Result<f64, D::Error> {
        Ok(Option::<f64>::deserialize(d)?.unwrap_or(f64::NEG_INFINITY))
    }
}

/// Serde for an optional bound on a fitness (`Candidate::must_beat`), where −∞ (beat a failed
/// member: anything does) is a value distinct from absent: a finite value is a number, an
/// infinite one the string `"-inf"` or `"inf"`, so a job file read back equals the job
/// written (null would read as absent).
pub mod optional_fitness_serde {
    use serde::de::Error;
    use serde::{Deserialize, Deserializer, Serializer};

    #[derive(serde::Deserialize)]
    #[serde(untagged)]
    enum Repr {
        Number(f64),
        Text(String),
    }

    /// Writes a finite bound as a number, ±∞ as `"inf"`/`"-inf"`; NaN is refused.
    pub fn serialize<S: Serializer>(value: &Option<f64>, s: S) -> Result<S::Ok, S::Error> {
        match value {
            None => s.serialize_none(),
            Some(v) if v.is_finite() => s.serialize_f64(*v),
            Some(v) if *v == f64::NEG_INFINITY => s.serialize_str("-inf"),
            Some(v) if *v == f64::INFINITY => s.serialize_str("inf"),
            Some(_) => Err(serde::ser::Error::custom("a fitness bound is NaN")),
        }
    }

    /// Reads a number, `"inf"`/`"-inf"`, or null (absent).
    pub fn deserialize<'de, D: Deserializer<'de>>(d: D) -> Result<Option<f64>, D::Error> {
        match Option::<Repr>::deserialize(d)? {
            None => Ok(None),
            Some(Repr::Number(v)) => Ok(Some(v)),
            Some(Repr::Text(t)) => match t.as_str() {
                "-inf" => Ok(Some(f64::NEG_INFINITY)),
                "inf" => Ok(Some(f64::INFINITY)),
                other => Err(D::Error::custom(format!(
                    "a fitness bound must be a number, \"inf\" or \"-inf\", not {other:?}"
                ))),
            },
        }
    }
}
