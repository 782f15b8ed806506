//! One evaluation of one candidate: the objective on every evaluation seed, scored by the
//! fitness, as a record.

use std::sync::Arc;
use std::time::Instant;

use crate::{
    Candidate, EvalStatus, Evaluation, FailureCause, Fitness, Objective, Outcome, SeedRun,
};

/// An evaluation that produced no result because the machine failed it (I/O, the physics
/// backend or its bridge, a panic): nothing is recorded or cached, and a resume runs it
/// again.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("{0}")]
pub struct EvaluationLost(pub String);

/// The parts of a tune an evaluation needs, cheap to clone and shareable across threads (an
/// executor holds one; `gadrl evaluate` builds one from a tune directory's config).
#[derive(Clone)]
pub struct Evaluator {
    /// What a candidate is trained or computed on.
    pub objective: Arc<dyn Objective>,
    /// How its outcome is scored.
    pub fitness: Arc<dyn Fitness>,
    /// Epoch cap per evaluation (for the pruning bound).
    pub max_epochs: u32,
    /// Seeds averaged per evaluation.
    pub seeds_per_evaluation: usize,
}

impl std::fmt::Debug for Evaluator {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Evaluator")
            .field("fitness", &self.fitness)
            .field("max_epochs", &self.max_epochs)
            .field("seeds_per_evaluation", &self.seeds_per_evaluation)
            .finish_non_exhaustive()
    }
}

impl Evaluator {
    /// Evaluates one candidate on every evaluation seed: a record, failed where the
    /// candidate caused the failure, or [`EvaluationLost`] where the machine did.
    pub fn evaluate(
        &self,
        candidate: &Candidate,
        seeds: &[u64],
    ) -> Result<Evaluation, EvaluationLost> {
        let start = Instant::now();
        let bound = self.bound(candidate);
        let mut values = Vec::new();
        let mut outcomes = Vec::new();
        let mut failure = None;
        for &seed in seeds {
            match self.objective.evaluate(&candidate.hyperparams, seed, bound) {
                Ok(Outcome::Value(v)) => values.push(v),
                Ok(Outcome::Train(o)) => outcomes.push((seed, o)),
                Err(e) if e.cause == FailureCause::Machine => {
                    return Err(EvaluationLost(format!("seed {seed}: {}", e.reason)));
                }
                Err(e) => {
                    failure = Some(e.reason);
                    break;
                }
            }
        }
        if failure.is_none() && !values.is_empty() && !outcomes.is_empty() {
            failure = Some("the objective mixed values and training runs".into());
        }
        let epochs_trained = outcomes.iter().map(|(_, o)| o.epochs_run()).sum();
        let runs: Vec<SeedRun> = outcomes
            .iter()
            .map(|(seed, o)| SeedRun {
                seed: *seed,
                epochs_to_target: o.epochs_to_target,
                success: o.success_curve(),
                returns: o.return_curve(),
            })
            .collect();
        let mut record = match failure {
            Some(reason) => Evaluation::failed(candidate, seeds, reason),
            None => Evaluation::untrained(candidate, seeds, EvalStatus::Ok),
        };
        record.epochs_trained = epochs_trained;
        record.runs = runs;
        if matches!(record.status, EvalStatus::Ok) {
            if outcomes.is_empty() {
                let mean = values.iter().sum::<f64>() / values.len() as f64;
                record.fitness = mean;
                record.value = Some(mean);
            } else {
                let runs: Vec<_> = outcomes.into_iter().map(|(_, o)| o).collect();
                record.fitness = self.fitness.score(&runs);
                if let Some(at) = runs.iter().find_map(|o| o.pruned_at) {
                    record.status = EvalStatus::Pruned { at };
                }
                let reached: Option<Vec<u32>> = runs.iter().map(|o| o.epochs_to_target).collect();
                record.epochs_to_target =
                    reached.map(|r| r.iter().map(|e| f64::from(*e)).sum::<f64>() / r.len() as f64);
            }
        }
        record.wall_s = start.elapsed().as_secs_f64();
        Ok(record)
    }

    /// The epoch bound a candidate trains under (exact pruning), if any.
    pub fn bound(&self, candidate: &Candidate) -> Option<u32> {
        candidate.must_beat.and_then(|m| {
            self.fitness
                .epoch_bound(m, self.max_epochs, self.seeds_per_evaluation)
        })
    }
}
