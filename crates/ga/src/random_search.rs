//! Random search over the same genomes as the GA: the baseline every optimizer must beat.
//!
//! Exact pruning: the tune's result is its best `keep` candidates
//! ([`OptimizerContext::keep`]: 1, or a study's `reevaluate_top`), ranked by fitness with ties
//! to the earlier index. A candidate can enter them only by strictly beating the `keep`-th
//! best fitness told before it was asked (every one of those `keep` candidates has an earlier
//! index and the `keep`-th best only rises), so that fitness is its
//! [`Candidate::must_beat`]: `None` while fewer than `keep` fitnesses are known. The genomes
//! never depend on fitness, so pruning changes neither the candidates nor the top `keep`.

use std::sync::Arc;

use gadrl_core::{
    Candidate, ConfigError, Encoding, Optimizer, OptimizerConfig, OptimizerContext, OptimizerError,
    Scored, SearchSpace,
};
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use serde::{Deserialize, Serialize};

use crate::ga::update_best;
use crate::operators::random_genome;

/// `optimizer = { type = "random_search", evaluations = 330 }`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct RandomSearchConfig {
    /// Candidates in all (330 matches the default GA's budget).
    pub evaluations: usize,
    /// Candidates per batch (run in parallel).
    pub batch: usize,
}

impl Default for RandomSearchConfig {
    fn default() -> Self {
        Self {
            evaluations: 330,
            batch: 10,
        }
    }
}

#[typetag::serde(name = "random_search")]
impl OptimizerConfig for RandomSearchConfig {
    fn build(&self, context: &OptimizerContext) -> Result<Box<dyn Optimizer>, OptimizerError> {
        self.validate()?;
        Ok(Box::new(RandomSearch {
            config: self.clone(),
            encoding: context.encoding.clone(),
            keep: context.keep.max(1),
            state: State {
                rng: ChaCha8Rng::seed_from_u64(gadrl_core::seeds::derive_seed(
                    context.seed,
                    "random_search",
                    0,
                )),
                next_index: 0,
                pending: Vec::new(),
                best: None,
                top: Vec::new(),
            },
        }))
    }

    fn validate(&self) -> Result<(), ConfigError> {
        ConfigError::count(
            "evaluations",
            self.evaluations as u64,
            crate::MAX_EVALUATIONS,
        )?;
        ConfigError::count("batch", self.batch as u64, crate::MAX_BATCH)
    }

    fn max_candidates(&self, _space: &SearchSpace) -> Option<u64> {
        Some(self.evaluations as u64)
    }
}

#[derive(Debug, Clone, Serialize, Deserialize)]
struct State {
    rng: ChaCha8Rng,
    next_index: u64,
    pending: Vec<Candidate>,
    best: Option<Scored>,
    /// The best `keep` told so far, best first (see [`enter_top`]). Absent from states
    /// written before pruning: then rebuilt from `best` (a subset, so a lower bound: still
    /// exact, only later to prune).
    #[serde(default)]
    top: Vec<Scored>,
}

/// Whether `s` is the point `c` (the tune's cache key: the genome, else the hyperparameters).
fn same_point(s: &Scored, c: &Candidate) -> bool {
    match (&s.genome, &c.genome) {
        (Some(a), Some(b)) => a == b,
        (None, None) => s.hyperparams == c.hyperparams,
        _ => false,
    }
}

/// Enters `candidate`'s told `fitness` into `top`, the best `keep` so far in the order a
/// study's top-k takes them: fitness descending, ties to the earlier index. Skipped: a failed
/// (non-finite) fitness, and a point already in `top` (a repeated genome is a cache copy of
/// the same record, which the top-k does not count twice).
pub(crate) fn enter_top(top: &mut Vec<Scored>, keep: usize, candidate: &Candidate, fitness: f64) {
    if !fitness.is_finite() || top.iter().any(|s| same_point(s, candidate)) {
        return;
    }
    let at = top
        .iter()
        .position(|s| fitness > s.fitness || (fitness == s.fitness && candidate.index < s.index))
        .unwrap_or(top.len());
    if at < keep {
        top.insert(at, Scored::new(candidate, fitness));
        top.truncate(keep);
    }
}

/// The pruning bound: the `keep`-th best fitness in `top`, `None` while fewer are known.
pub(crate) fn kth_best(top: &[Scored], keep: usize) -> Option<f64> {
    top.get(keep.max(1) - 1).map(|s| s.fitness)
}

/// Uniformly random genomes, decoded by the tune's encoding.
#[derive(Debug)]
pub struct RandomSearch {
    config: RandomSearchConfig,
    encoding: Arc<dyn Encoding>,
    /// How many best candidates the result must keep exact (the pruning bound's rank).
    keep: usize,
    state: State,
}

impl Optimizer for RandomSearch {
    fn ask(&mut self) -> Result<Vec<Candidate>, OptimizerError> {
        if !self.state.pending.is_empty() {
            return Ok(self.state.pending.clone());
        }
        let left = self.config.evaluations as u64 - self.state.next_index;
        let n = left.min(self.config.batch as u64);
        // The whole batch gets the bound known now.
        let must_beat = kth_best(&self.state.top, self.keep);
        let mut batch = Vec::with_capacity(n as usize);
        for _ in 0..n {
            let genome = random_genome(&mut self.state.rng, self.encoding.genome_len());
            batch.push(Candidate {
                index: self.state.next_index,
                hyperparams: self.encoding.decode(&genome)?,
                genome: Some(genome),
                must_beat,
            });
            self.state.next_index += 1;
        }
        self.state.pending = batch.clone();
        Ok(batch)
    }

    fn tell(&mut self, fitness: &[f64]) -> Result<(), OptimizerError> {
        if fitness.len() != self.state.pending.len() {
            return Err(OptimizerError::TellMismatch {
                asked: self.state.pending.len(),
                got: fitness.len(),
            });
        }
        for (c, f) in std::mem::take(&mut self.state.pending).iter().zip(fitness) {
            update_best(&mut self.state.best, c, *f);
            enter_top(&mut self.state.top, self.keep, c, *f);
        }
        Ok(())
    }

    fn best(&self) -> Option<Scored> {
        self.state.best.clone()
    }

    fn is_finished(&self) -> bool {
        self.state.pending.is_empty() && self.state.next_index >= self.config.evaluations as u64
    }

    fn save_state(&self) -> Result<serde_json::Value, OptimizerError> {
        serde_json::to_value(&self.state).map_err(|e| OptimizerError::State(e.to_string()))
    }

    fn load_state(&mut self, state: serde_json::Value) -> Result<(), OptimizerError> {
        let mut state: State =
            serde_json::from_value(state).map_err(|e| OptimizerError::State(e.to_string()))?;
        if state.top.is_empty() {
            state.top.extend(state.best.clone());
        }
        self.state = state;
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use gadrl_core::{Genome, Hyperparams};

    use super::*;

    fn candidate(index: u64, bits: &[bool]) -> Candidate {
        Candidate {
            index,
            genome: Some(Genome(bits.to_vec())),
            hyperparams: Hyperparams::default(),
            must_beat: None,
        }
    }

    /// Tells `fitness[i]` for a candidate of index i and genome i (distinct), returning the
    /// bound after each.
    fn bounds(keep: usize, fitness: &[f64]) -> Vec<Option<f64>> {
        let mut top = Vec::new();
        let mut out = vec![kth_best(&top, keep)];
        for (i, f) in fitness.iter().enumerate() {
            let bits: Vec<bool> = (0..8).map(|b| (i >> b) & 1 == 1).collect();
            enter_top(&mut top, keep, &candidate(i as u64, &bits), *f);
            out.push(kth_best(&top, keep));
        }
        out
    }

    #[test]
    fn the_bound_is_the_kth_best_fitness_and_none_before_k_are_known() {
        let f = [0.1, f64::NEG_INFINITY, 0.5, 0.3, 0.2, 0.5, 0.05, 0.4];
        assert_eq!(
            bounds(1, &f),
            [
                None,
                Some(0.1),
                Some(0.1),
                Some(0.5),
                Some(0.5),
                Some(0.5),
                Some(0.5),
                Some(0.5),
                Some(0.5)
            ]
        );
        // A failed run (−∞) is no result: three finite ones are needed.
        assert_eq!(
            bounds(3, &f),
            [
                None,
                None,
                None,
                None,
                Some(0.1),
                Some(0.2),
                Some(0.3),
                Some(0.3),
                Some(0.4)
            ]
        );
        assert_eq!(bounds(9, &f), vec![None; 9]);
    }

    #[test]
    fn ties_go_to_the_earlier_index_and_a_repeated_genome_counts_once() {
        let mut top = Vec::new();
        let (a, b, c) = (
            candidate(0, &[false]),
            candidate(1, &[true]),
            candidate(2, &[true]),
        );
        enter_top(&mut top, 2, &a, 0.5);
        enter_top(&mut top, 2, &b, 0.5);
        // #2 repeats #1's genome (a cache copy): not a third result.
        enter_top(&mut top, 2, &c, 0.5);
        let order: Vec<u64> = top.iter().map(|s| s.index).collect();
        assert_eq!(order, [0, 1]);
        // A later tie does not enter; a strictly better one does, ahead of the ties.
        let mut top = vec![Scored::new(&a, 0.5), Scored::new(&b, 0.25)];
        enter_top(&mut top, 2, &candidate(3, &[false, true]), 0.25);
        assert_eq!(top.iter().map(|s| s.index).collect::<Vec<_>>(), [0, 1]);
        enter_top(&mut top, 2, &candidate(4, &[true, true]), 0.75);
        assert_eq!(top.iter().map(|s| s.index).collect::<Vec<_>>(), [4, 0]);
        // Told out of order, an earlier index still wins its tie.
        let mut top = vec![Scored::new(&candidate(7, &[true, false]), 0.5)];
        enter_top(&mut top, 1, &candidate(5, &[false, false]), 0.5);
        assert_eq!(top[0].index, 5);
    }
}
