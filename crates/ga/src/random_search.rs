//! Random search over the same genomes as the GA: the baseline every optimizer must beat.
//! Its pruning bound is the `keep`-th best fitness told ([`crate::must_beat`]); the genomes
//! never depend on fitness, so pruning changes neither the candidates nor the top `keep`.

use std::sync::Arc;

use gadrl_core::{
    Candidate, ConfigError, Encoding, Genome, Optimizer, OptimizerConfig, OptimizerContext,
    OptimizerError, Scored, SearchSpace,
};
use rand_chacha::ChaCha8Rng;
use serde::{Deserialize, Serialize};

use crate::common::{check_evaluations, initial_genomes, load_state, save_state, seeded_rng};
use crate::must_beat::{enter_top, kth_best, update_best};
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
            initial: initial_genomes(
                context.encoding.as_ref(),
                &context.initial,
                self.evaluations,
                "the evaluations",
            )?,
            state: State {
                rng: seeded_rng(context.seed, "random_search"),
                next_index: 0,
                pending: Vec::new(),
                best: None,
                top: Vec::new(),
            },
        }))
    }

    fn validate(&self) -> Result<(), ConfigError> {
        check_evaluations(self.evaluations)?;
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

/// Uniformly random genomes, decoded by the tune's encoding.
#[derive(Debug)]
pub struct RandomSearch {
    config: RandomSearchConfig,
    encoding: Arc<dyn Encoding>,
    /// How many best candidates the result must keep exact (the pruning bound's rank).
    keep: usize,
    /// Asked first, in place of the first random genomes ([`OptimizerContext::initial`]).
    initial: Vec<Genome>,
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
            // Drawn even for an initial set, so the later draws are those of a search
            // without them.
            let mut genome = random_genome(&mut self.state.rng, self.encoding.genome_len());
            if let Some(g) = self.initial.get(self.state.next_index as usize) {
                genome = g.clone();
            }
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
        save_state(&self.state)
    }

    fn load_state(&mut self, state: serde_json::Value) -> Result<(), OptimizerError> {
        let mut state: State = load_state(state)?;
        if state.top.is_empty() {
            state.top.extend(state.best.clone());
        }
        self.state = state;
        Ok(())
    }
}
