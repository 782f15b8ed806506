//! The tune driver: ask → evaluate (cache, prune, run in parallel, record) → tell → checkpoint.

use std::collections::BTreeMap;
use std::time::Instant;

use serde::{Deserialize, Serialize};

use crate::seeds::evaluation_seeds;
use crate::{
    fitness_serde, Candidate, EvalStatus, Evaluation, Executor, Fitness, Objective, Optimizer,
    OptimizerError, Outcome, Scored, SeedRun, TuneRecorder,
};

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
    /// refuses to go on (the log was lost or replaced).
    #[serde(default)]
    pub evaluations: u64,
    /// The optimizer's own state.
    pub optimizer: serde_json::Value,
}

/// What a tune has done so far.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
pub struct TuneSummary {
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
    /// The best candidate so far.
    pub best: Option<Scored>,
    /// The best candidate's mean epochs to target.
    pub best_epochs_to_target: Option<f64>,
}

impl TuneSummary {
    fn count(&mut self, e: &Evaluation) {
        self.evaluations += 1;
        if e.cached_of.is_some() {
            self.cache_hits += 1;
            return;
        }
        match e.status {
            EvalStatus::Failed { .. } => {
                self.evaluated += 1;
                self.failed += 1;
            }
            EvalStatus::Pruned { .. } => {
                self.evaluated += 1;
                self.pruned += 1;
            }
            EvalStatus::Ok => self.evaluated += 1,
        }
        self.epochs_trained += u64::from(e.epochs_trained);
    }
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
    pub genome: Option<crate::Genome>,
    /// Its hyperparameters.
    pub hyperparams: Option<crate::Hyperparams>,
    /// Its fitness.
    #[serde(with = "fitness_serde")]
    pub fitness: f64,
    /// Its mean epochs to target.
    pub epochs_to_target: Option<f64>,
    /// Counters.
    #[serde(flatten)]
    pub cost: CostCounters,
}

/// What a tune cost, as written into `best.json`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct CostCounters {
    /// Evaluation records.
    pub evaluations: u64,
    /// Evaluations run.
    pub evaluated: u64,
    /// Cache hits.
    pub cache_hits: u64,
    /// Failed evaluations.
    pub failed: u64,
    /// Pruned evaluations.
    pub pruned: u64,
    /// Epochs trained in all.
    pub epochs_trained: u64,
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

/// Receives progress as a tune runs.
pub trait TuneObserver {
    /// Before the first batch: records already done (resume) and the most candidates expected.
    fn on_start(&mut self, _done: &TuneSummary, _max_candidates: Option<u64>) {}
    /// After each new evaluation record.
    fn on_evaluation(&mut self, _evaluation: &Evaluation, _summary: &TuneSummary) {}
}

impl TuneObserver for () {}

/// Why a tune stopped.
#[derive(Debug, thiserror::Error)]
pub enum TuneError {
    /// Writing or reading results failed.
    #[error("{context}: {source}")]
    Io {
        /// What was being done.
        context: String,
        /// The I/O error.
        source: std::io::Error,
    },
    /// The optimizer failed.
    #[error(transparent)]
    Optimizer(#[from] OptimizerError),
    /// The directory holds a different tune, or a state that cannot be continued.
    #[error("cannot resume: {0}")]
    Resume(String),
}

fn io_err(context: &str) -> impl FnOnce(std::io::Error) -> TuneError + '_ {
    move |source| TuneError::Io {
        context: context.to_string(),
        source,
    }
}

/// Drives one tune: owns the loop, the cache and the checkpoint; the optimizer only steps.
pub struct Tuner {
    settings: TuneSettings,
    optimizer: Box<dyn Optimizer>,
    objective: Box<dyn Objective>,
    fitness: Box<dyn Fitness>,
    max_candidates: Option<u64>,
}

/// The cache key: the genome, or the hyperparameters for genome-free optimizers.
fn key_of(genome: Option<&crate::Genome>, hyperparams: &crate::Hyperparams) -> String {
    match genome {
        Some(g) => g.to_string(),
        None => hyperparams.to_string(),
    }
}

fn cache_key(c: &Candidate) -> String {
    key_of(c.genome.as_ref(), &c.hyperparams)
}

fn record_key(r: &Evaluation) -> String {
    key_of(r.genome.as_ref(), &r.hyperparams)
}

/// Whether a stored result answers a candidate with this epoch bound: any finished result
/// does; a pruned one only if it trained at least as far as the new bound allows.
fn answers(stored: &Evaluation, bound: Option<u32>) -> bool {
    match stored.status {
        EvalStatus::Pruned { at } => bound.is_some_and(|b| b <= at),
        _ => true,
    }
}

/// A cache hit: the source's result (its status too, `pruned` included) under the new index.
fn cached_copy(source: &Evaluation, candidate: &Candidate) -> Evaluation {
    Evaluation {
        index: candidate.index,
        cached_of: Some(source.index),
        epochs_trained: 0,
        wall_s: 0.0,
        ..source.clone()
    }
}

/// The first key path at which two resolved configs differ (`tune.optimizer.population`),
/// or `None` if they are equal.
pub fn first_difference(a: &serde_json::Value, b: &serde_json::Value) -> Option<String> {
    use serde_json::Value;
    match (a, b) {
        (Value::Object(x), Value::Object(y)) => {
            for (k, va) in x {
                match y.get(k) {
                    None => return Some(k.clone()),
                    Some(vb) => {
                        if let Some(rest) = first_difference(va, vb) {
                            return Some(join_path(k, &rest));
                        }
                    }
                }
            }
            y.keys().find(|k| !x.contains_key(*k)).cloned()
        }
        (Value::Array(x), Value::Array(y)) => {
            for (i, (va, vb)) in x.iter().zip(y).enumerate() {
                if let Some(rest) = first_difference(va, vb) {
                    return Some(join_path(&format!("[{i}]"), &rest));
                }
            }
            (x.len() != y.len()).then(|| format!("[{}]", x.len().min(y.len())))
        }
        _ => (a != b).then(String::new),
    }
}

fn join_path(head: &str, rest: &str) -> String {
    match (rest.is_empty(), rest.starts_with('[')) {
        (true, _) => head.to_string(),
        (false, true) => format!("{head}{rest}"),
        (false, false) => format!("{head}.{rest}"),
    }
}

/// Checks that a stored record is the evaluation `candidate` would be: a record written by
/// another config (or another seed) must not be taken for this one's.
fn check_record(
    record: &Evaluation,
    candidate: &Candidate,
    seeds: &[u64],
) -> Result<(), TuneError> {
    let what = if record.genome != candidate.genome {
        Some("genome")
    } else if record.hyperparams != candidate.hyperparams {
        Some("hyperparams")
    } else if record.seeds != seeds {
        Some("seeds")
    } else {
        None
    };
    match what {
        Some(what) => Err(TuneError::Resume(format!(
            "evaluation #{} in evaluations.jsonl has another {what} than this config asks for \
             (the directory holds a tune of a different config or seed)",
            record.index
        ))),
        None => Ok(()),
    }
}

/// The parts of a tune an evaluation needs, shareable across threads.
struct Evaluator<'a> {
    objective: &'a dyn Objective,
    fitness: &'a dyn Fitness,
    max_epochs: u32,
    seeds_per_evaluation: usize,
}

impl Evaluator<'_> {
    /// Evaluates one candidate on every evaluation seed.
    fn evaluate(&self, candidate: &Candidate, seeds: &[u64]) -> Evaluation {
        let start = Instant::now();
        let bound = self.bound(candidate);
        let mut values = Vec::new();
        let mut outcomes = Vec::new();
        let mut failure = None;
        for &seed in seeds {
            match self.objective.evaluate(&candidate.hyperparams, seed, bound) {
                Ok(Outcome::Value(v)) => values.push(v),
                Ok(Outcome::Train(o)) => outcomes.push((seed, o)),
                Err(e) => {
                    failure = Some(e.0);
                    break;
                }
            }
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
        let mut record = Evaluation {
            epochs_trained,
            runs,
            ..Evaluation::untrained(candidate, seeds, EvalStatus::Ok)
        };
        if let Some(reason) = failure {
            record.status = EvalStatus::Failed { reason };
        } else if !values.is_empty() && outcomes.is_empty() {
            let mean = values.iter().sum::<f64>() / values.len() as f64;
            record.fitness = mean;
            record.value = Some(mean);
        } else if values.is_empty() {
            let runs: Vec<_> = outcomes.into_iter().map(|(_, o)| o).collect();
            record.fitness = self.fitness.score(&runs);
            if let Some(at) = runs.iter().find_map(|o| o.pruned_at) {
                record.status = EvalStatus::Pruned { at };
            }
            let reached: Option<Vec<u32>> = runs.iter().map(|o| o.epochs_to_target).collect();
            record.epochs_to_target =
                reached.map(|r| r.iter().map(|e| f64::from(*e)).sum::<f64>() / r.len() as f64);
        } else {
            record.status = EvalStatus::Failed {
                reason: "the objective mixed values and training runs".into(),
            };
        }
        record.wall_s = start.elapsed().as_secs_f64();
        record
    }

    fn bound(&self, candidate: &Candidate) -> Option<u32> {
        candidate.must_beat.and_then(|m| {
            self.fitness
                .epoch_bound(m, self.max_epochs, self.seeds_per_evaluation)
        })
    }
}

impl Tuner {
    /// A tune of `optimizer` on `objective`, scored by `fitness`.
    pub fn new(
        settings: TuneSettings,
        optimizer: Box<dyn Optimizer>,
        objective: Box<dyn Objective>,
        fitness: Box<dyn Fitness>,
        max_candidates: Option<u64>,
    ) -> Self {
        Self {
            settings,
            optimizer,
            objective,
            fitness,
            max_candidates,
        }
    }

    /// The optimizer, e.g. to read its final population.
    pub fn optimizer(&self) -> &dyn Optimizer {
        self.optimizer.as_ref()
    }

    fn state(&self, batches_done: u64, evaluations: u64) -> Result<TuneState, TuneError> {
        Ok(TuneState {
            schema: STATE_SCHEMA,
            gadrl_version: crate::VERSION.to_string(),
            config: self.settings.config.clone(),
            batches_done,
            evaluations,
            optimizer: self.optimizer.save_state()?,
        })
    }

    /// Runs the tune to the end, writing through `recorder`. `resumed` is what
    /// [`TuneRecorder::resume`] read: the optimizer continues from the state, and candidates
    /// whose records exist are not evaluated again (resume never re-initialises).
    pub fn run(
        &mut self,
        recorder: &mut TuneRecorder,
        resumed: Option<(Option<TuneState>, Vec<Evaluation>)>,
        observer: &mut dyn TuneObserver,
    ) -> Result<TuneSummary, TuneError> {
        let seeds = evaluation_seeds(self.settings.seed, self.settings.seeds_per_evaluation);
        let executor = if self.settings.parallel {
            Executor::parallel()
        } else {
            Executor::sequential()
        };
        let evaluator = Evaluator {
            objective: self.objective.as_ref(),
            fitness: self.fitness.as_ref(),
            max_epochs: self.settings.max_epochs,
            seeds_per_evaluation: self.settings.seeds_per_evaluation,
        };
        let mut summary = TuneSummary::default();
        let mut done: BTreeMap<u64, Evaluation> = BTreeMap::new();
        let mut cache: BTreeMap<String, Evaluation> = BTreeMap::new();
        let mut batches_done = 0;
        match resumed {
            Some((state, records)) => {
                if let Some(state) = state {
                    if let Some(key) = first_difference(&state.config, &self.settings.config) {
                        return Err(TuneError::Resume(format!(
                            "the directory holds a tune of a different config (first \
                             difference at `{key}`)"
                        )));
                    }
                    if (records.len() as u64) < state.evaluations {
                        return Err(TuneError::Resume(format!(
                            "state.json counts {} evaluation records but evaluations.jsonl \
                             holds {}: the log was lost or replaced",
                            state.evaluations,
                            records.len()
                        )));
                    }
                    self.optimizer.load_state(state.optimizer)?;
                    batches_done = state.batches_done;
                }
                for record in records {
                    if done.contains_key(&record.index) {
                        return Err(TuneError::Resume(format!(
                            "evaluations.jsonl holds evaluation #{} twice",
                            record.index
                        )));
                    }
                    summary.count(&record);
                    if record.cached_of.is_none() {
                        cache.insert(record_key(&record), record.clone());
                    }
                    done.insert(record.index, record);
                }
            }
            None => recorder
                .write_state(&self.state(0, 0)?)
                .map_err(io_err("writing state.json"))?,
        }
        observer.on_start(&summary, self.max_candidates);

        loop {
            let candidates = self.optimizer.ask()?;
            if candidates.is_empty() {
                break;
            }
            let mut results: Vec<Option<Evaluation>> = vec![None; candidates.len()];
            let mut jobs = Vec::new();
            let mut same_as: Vec<(usize, usize)> = Vec::new();
            let mut first_in_batch: BTreeMap<String, usize> = BTreeMap::new();
            for (i, c) in candidates.iter().enumerate() {
                if let Some(r) = done.get(&c.index) {
                    check_record(r, c, &seeds)?;
                    results[i] = Some(r.clone());
                    continue;
                }
                let key = cache_key(c);
                let bound = evaluator.bound(c);
                if let Some(src) = cache.get(&key).filter(|s| answers(s, bound)) {
                    let record = cached_copy(src, c);
                    append_record(recorder, &mut summary, observer, &record)?;
                    results[i] = Some(record);
                } else if let Some(&j) = first_in_batch.get(&key) {
                    same_as.push((i, j));
                } else {
                    first_in_batch.insert(key, i);
                    jobs.push(i);
                }
            }

            let mut io_failure = None;
            executor.run(
                &jobs,
                |&i| evaluator.evaluate(&candidates[i], &seeds),
                |k, result| {
                    let i = jobs[k];
                    let record = result.unwrap_or_else(|reason| {
                        Evaluation::failed(&candidates[i], &seeds, reason)
                    });
                    if io_failure.is_none() {
                        if let Err(e) = append_record(recorder, &mut summary, observer, &record) {
                            io_failure = Some(e);
                        }
                    }
                    results[i] = Some(record);
                },
            );
            if let Some(e) = io_failure {
                return Err(e);
            }
            for &(i, j) in &same_as {
                let src = results[j].clone().expect("evaluated above");
                let record = cached_copy(&src, &candidates[i]);
                append_record(recorder, &mut summary, observer, &record)?;
                results[i] = Some(record);
            }
            for (c, r) in candidates.iter().zip(&results) {
                let r = r.as_ref().expect("every candidate has a result");
                if r.cached_of.is_none() {
                    cache.insert(cache_key(c), r.clone());
                }
                done.insert(c.index, r.clone());
            }
            let fitness: Vec<f64> = results.iter().flatten().map(|r| r.fitness).collect();
            self.optimizer.tell(&fitness)?;
            batches_done += 1;
            recorder
                .write_state(&self.state(batches_done, done.len() as u64)?)
                .map_err(io_err("writing state.json"))?;
            self.write_best(recorder, &mut summary, &done)?;
        }
        self.write_best(recorder, &mut summary, &done)?;
        Ok(summary)
    }

    fn write_best(
        &self,
        recorder: &TuneRecorder,
        summary: &mut TuneSummary,
        done: &BTreeMap<u64, Evaluation>,
    ) -> Result<(), TuneError> {
        // The optimizer's best, unless its record is not a measurement (a pruned run's bound
        // can tie, never beat, what it had to beat): then the best measured record.
        let measured = |b: &Scored| done.get(&b.index).is_none_or(|e| e.has_measured_fitness());
        summary.best = self.optimizer.best().filter(measured).or_else(|| {
            // The first of the fittest, as the optimizers keep their best.
            done.values()
                .filter(|e| e.has_measured_fitness())
                .min_by(|a, b| b.fitness.total_cmp(&a.fitness))
                .map(|e| Scored {
                    index: e.index,
                    genome: e.genome.clone(),
                    hyperparams: e.hyperparams.clone(),
                    fitness: e.fitness,
                })
        });
        let record = summary.best.as_ref().and_then(|b| done.get(&b.index));
        summary.best_epochs_to_target = record.and_then(|e| e.epochs_to_target);
        let best = BestRecord {
            schema: STATE_SCHEMA,
            gadrl_version: crate::VERSION.to_string(),
            seed: self.settings.seed,
            finished: self.optimizer.is_finished(),
            index: summary.best.as_ref().map(|b| b.index),
            seeds: record.map(|e| e.seeds.clone()).unwrap_or_default(),
            genome: summary.best.as_ref().and_then(|b| b.genome.clone()),
            hyperparams: summary.best.as_ref().map(|b| b.hyperparams.clone()),
            fitness: summary
                .best
                .as_ref()
                .map_or(f64::NEG_INFINITY, |b| b.fitness),
            epochs_to_target: summary.best_epochs_to_target,
            cost: CostCounters {
                evaluations: summary.evaluations,
                evaluated: summary.evaluated,
                cache_hits: summary.cache_hits,
                failed: summary.failed,
                pruned: summary.pruned,
                epochs_trained: summary.epochs_trained,
            },
        };
        recorder
            .write_best(&best)
            .map_err(io_err("writing best.json"))
    }
}

/// Appends a new record, counts it and tells the observer.
fn append_record(
    recorder: &mut TuneRecorder,
    summary: &mut TuneSummary,
    observer: &mut dyn TuneObserver,
    record: &Evaluation,
) -> Result<(), TuneError> {
    recorder
        .append(record)
        .map_err(io_err("appending to evaluations.jsonl"))?;
    summary.count(record);
    observer.on_evaluation(record, summary);
    Ok(())
}
