//! Shared helpers for the GA's integration tests.
#![allow(dead_code)]

use std::collections::HashMap;
use std::sync::Arc;

use gadrl_core::{
    Encoding, Fitness, Objective, ObjectiveConfig, ObjectiveContext, Optimizer, OptimizerConfig,
    OptimizerContext, ParamSpec, SearchSpace, StopRule, TuneRecorder, TuneSettings, TuneSummary,
    Tuner,
};
use gadrl_ga::{BinaryEncoding, Decoding};

pub fn context(space: SearchSpace, decoding: Decoding, seed: u64) -> OptimizerContext {
    let encoding: Arc<dyn Encoding> =
        Arc::new(BinaryEncoding::new(space.clone(), decoding).unwrap());
    OptimizerContext {
        space,
        encoding,
        seed,
        keep: 1,
        initial: Vec::new(),
    }
}

/// 66 one-bit parameters: OneMax in hyperparameter clothing.
pub fn bits_space(n: usize) -> SearchSpace {
    SearchSpace::new(
        (0..n)
            .map(|i| ParamSpec::linear(&format!("b{i}"), 0.0, 1.0, 1, None))
            .collect(),
    )
}

/// Asks and tells until `budget` distinct genomes were evaluated or `stop(fitness)` holds;
/// returns the distinct evaluations used and the best fitness seen.
pub fn drive(
    optimizer: &mut dyn Optimizer,
    budget: usize,
    f: impl Fn(&gadrl_core::Candidate) -> f64,
    stop: impl Fn(f64) -> bool,
) -> (usize, f64) {
    let mut seen: HashMap<String, f64> = HashMap::new();
    let mut best = f64::NEG_INFINITY;
    loop {
        let batch = optimizer.ask().unwrap();
        if batch.is_empty() {
            return (seen.len(), best);
        }
        let mut fitness = Vec::new();
        for c in &batch {
            let key = c.genome.as_ref().unwrap().to_string();
            let v = *seen.entry(key).or_insert_with(|| f(c));
            best = best.max(v);
            fitness.push(v);
            if stop(best) || seen.len() >= budget {
                return (seen.len(), best);
            }
        }
        optimizer.tell(&fitness).unwrap();
    }
}

/// Runs a whole tune through the driver into a temporary directory.
pub fn tune(
    optimizer: &dyn OptimizerConfig,
    objective: &dyn ObjectiveConfig,
    fitness: Box<dyn Fitness>,
    space: SearchSpace,
    seed: u64,
    max_epochs: u32,
) -> (TuneSummary, Vec<gadrl_core::Scored>) {
    let ctx = context(space, Decoding::Binary, seed);
    let opt = optimizer.build(&ctx).unwrap();
    let obj: Box<dyn Objective> = objective
        .build(&ObjectiveContext {
            max_epochs,
            stop: StopRule::default(),
            run_to_cap: false,
        })
        .unwrap();
    let dir = tempfile::tempdir().unwrap();
    let mut recorder = TuneRecorder::create(dir.path()).unwrap();
    let settings = TuneSettings::in_code(seed, max_epochs);
    let mut tuner = Tuner::new(settings, opt, obj, fitness, None);
    let summary = tuner
        .run(&mut recorder, None, &mut (), &gadrl_core::CancelFlag::new())
        .unwrap();
    let population = tuner.optimizer().population();
    (summary, population)
}

/// Cancels the tune once `after` records were written.
pub struct CancelAfter {
    /// Records to let through.
    pub after: usize,
    /// Records seen so far.
    pub seen: usize,
    /// The flag it sets.
    pub flag: gadrl_core::CancelFlag,
}

impl gadrl_core::TuneObserver for CancelAfter {
    fn on_evaluation(&mut self, _e: &gadrl_core::Evaluation, _s: &gadrl_core::TuneSummary) {
        self.seen += 1;
        if self.seen == self.after {
            self.flag.cancel();
        }
    }
}

/// Asks and tells every candidate (fitness from `f`, a repeated set scored once); the
/// candidates in ask order and the optimizer. Batch and asynchronous optimizers alike.
pub fn drive_all(
    mut opt: Box<dyn Optimizer>,
    mut f: impl FnMut(&gadrl_core::Candidate) -> f64,
) -> (Vec<gadrl_core::Candidate>, Box<dyn Optimizer>) {
    let mut asked = Vec::new();
    let mut seen: HashMap<String, f64> = HashMap::new();
    if let Some(a) = opt.as_async() {
        loop {
            let batch = a.ask_more(3).unwrap();
            if batch.is_empty() {
                break;
            }
            for c in batch {
                let v = *seen
                    .entry(c.hyperparams.to_string())
                    .or_insert_with(|| f(&c));
                a.tell_one(c.index, v).unwrap();
                asked.push(c);
            }
        }
        return (asked, opt);
    }
    while !opt.is_finished() {
        let batch = opt.ask().unwrap();
        let v: Vec<f64> = batch
            .iter()
            .map(|c| {
                *seen
                    .entry(c.hyperparams.to_string())
                    .or_insert_with(|| f(c))
            })
            .collect();
        opt.tell(&v).unwrap();
        asked.extend(batch);
    }
    (asked, opt)
}
