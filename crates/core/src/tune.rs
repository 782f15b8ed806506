//! The tune driver. Each batch goes through named phases: **plan** (which candidates are
//! already recorded, answered by the cache, or must run), **evaluate** (in parallel, each
//! record appended as it finishes), **commit** (cache, tell the optimizer) and
//! **checkpoint** (state and best so far); a resume first **restores** from the records.

use std::collections::BTreeMap;

use crate::evaluator::Evaluator;
use crate::seeds::evaluation_seeds;
use crate::{
    first_difference, BestRecord, CancelFlag, Candidate, EvalStatus, Evaluation, Executor, Fitness,
    Genome, Hyperparams, Objective, Optimizer, OptimizerError, Recorder, Scored, TuneSettings,
    TuneState, TuneSummary, STATE_SCHEMA,
};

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
    /// The cancellation flag was set: the evaluations that were running are recorded and
    /// the tune can be resumed.
    #[error("cancelled; the finished evaluations are recorded (resume to go on)")]
    Cancelled,
}

fn io_err(context: &str) -> impl FnOnce(std::io::Error) -> TuneError + '_ {
    move |source| TuneError::Io {
        context: context.to_string(),
        source,
    }
}

/// What a resume read back: the checkpoint, if one was written, and every complete record.
pub type Resumed = (Option<TuneState>, Vec<Evaluation>);

/// Drives one tune: owns the loop, the cache and the checkpoint; the optimizer only steps.
pub struct Tuner {
    settings: TuneSettings,
    optimizer: Box<dyn Optimizer>,
    objective: Box<dyn Objective>,
    fitness: Box<dyn Fitness>,
    max_candidates: Option<u64>,
}

/// The cache key of a genome (or of the hyperparameters, for genome-free optimizers).
fn cache_key(genome: Option<&Genome>, hyperparams: &Hyperparams) -> String {
    match genome {
        Some(g) => g.to_string(),
        None => hyperparams.to_string(),
    }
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
fn cached_copy(source: &Evaluation, candidate: &Candidate, batch: u64) -> Evaluation {
    Evaluation {
        index: candidate.index,
        batch: Some(batch),
        cached_of: Some(source.index),
        epochs_trained: 0,
        wall_s: 0.0,
        ..source.clone()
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

/// Everything the driver knows between batches: the records, the cache over them and the
/// counters.
#[derive(Default)]
struct Progress {
    summary: TuneSummary,
    done: BTreeMap<u64, Evaluation>,
    cache: BTreeMap<String, Evaluation>,
    batches_done: u64,
}

impl Progress {
    /// Takes a record that was just made (or read back): counted, cached if it ran.
    fn add(&mut self, record: Evaluation) {
        self.summary.cost.count(&record);
        if record.cached_of.is_none() {
            let key = cache_key(record.genome.as_ref(), &record.hyperparams);
            self.cache.insert(key, record.clone());
        }
        self.done.insert(record.index, record);
    }
}

/// Where each candidate of a batch gets its record from.
enum Source {
    /// Recorded before a resume.
    Recorded(Evaluation),
    /// Answered by the cache: a new record, appended when planned.
    Cached(Evaluation),
    /// Runs: job `k` of the batch.
    Run,
    /// The same genome as candidate `j` of this batch, which runs.
    SameAs(usize),
}

/// The parts of a run the phases share: where records go and who hears of them.
struct Sink<'r> {
    recorder: &'r mut dyn Recorder,
    observer: &'r mut dyn TuneObserver,
}

impl Sink<'_> {
    /// Appends a new record, counts it and tells the observer.
    fn append(&mut self, progress: &mut Progress, record: &Evaluation) -> Result<(), TuneError> {
        self.recorder
            .append(record)
            .map_err(io_err("appending to evaluations.jsonl"))?;
        progress.add(record.clone());
        self.observer.on_evaluation(record, &progress.summary);
        Ok(())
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

    /// Runs evaluations in parallel on rayon's global pool, or one at a time.
    pub fn set_parallel(&mut self, parallel: bool) {
        self.settings.parallel = parallel;
    }

    /// At most this many candidates will be asked, if the optimizer knows.
    pub fn max_candidates(&self) -> Option<u64> {
        self.max_candidates
    }

    /// The seeds every evaluation of this tune trains on.
    pub fn evaluation_seeds(&self) -> Vec<u64> {
        evaluation_seeds(self.settings.seed, self.settings.seeds_per_evaluation)
    }

    /// Runs the tune to the end, writing through `recorder`. `resumed` is what
    /// [`crate::TuneRecorder::resume`] read: the optimizer continues from the state, and
    /// candidates whose records exist are not evaluated again (resume never re-initialises).
    /// Once `cancel` is set no new evaluation starts; the running ones finish and are
    /// recorded, and the tune returns [`TuneError::Cancelled`].
    pub fn run(
        &mut self,
        recorder: &mut dyn Recorder,
        resumed: Option<Resumed>,
        observer: &mut dyn TuneObserver,
        cancel: &CancelFlag,
    ) -> Result<TuneSummary, TuneError> {
        let mut sink = Sink { recorder, observer };
        let mut progress = self.restore(&mut sink, resumed)?;
        sink.observer
            .on_start(&progress.summary, self.max_candidates);
        let seeds = self.evaluation_seeds();
        loop {
            if cancel.is_cancelled() {
                return Err(TuneError::Cancelled);
            }
            let candidates = self.optimizer.ask()?;
            if candidates.is_empty() {
                break;
            }
            let plan = self.plan(&candidates, &seeds, &mut progress, &mut sink)?;
            let results =
                self.evaluate(&candidates, plan, &seeds, &mut progress, &mut sink, cancel)?;
            self.commit(&results)?;
            progress.batches_done += 1;
            self.checkpoint(&mut progress, sink.recorder)?;
        }
        self.write_best(sink.recorder, &mut progress)?;
        Ok(progress.summary)
    }

    /// **Restore**: a fresh tune writes its first checkpoint; a resumed one checks the
    /// checkpoint against this config, loads the optimizer's state and takes back every
    /// record (counted and cached).
    fn restore(
        &mut self,
        sink: &mut Sink,
        resumed: Option<Resumed>,
    ) -> Result<Progress, TuneError> {
        let mut progress = Progress::default();
        let Some((state, records)) = resumed else {
            sink.recorder
                .write_state(&self.state(0, 0)?)
                .map_err(io_err("writing state.json"))?;
            return Ok(progress);
        };
        if let Some(state) = state {
            if let Some(key) = first_difference(&state.config, &self.settings.config) {
                return Err(TuneError::Resume(format!(
                    "the directory holds a tune of a different config (first difference at \
                     `{key}`)"
                )));
            }
            if (records.len() as u64) < state.evaluations {
                return Err(TuneError::Resume(format!(
                    "state.json counts {} evaluation records but evaluations.jsonl holds {}: \
                     the log was lost or replaced",
                    state.evaluations,
                    records.len()
                )));
            }
            self.optimizer.load_state(state.optimizer)?;
            progress.batches_done = state.batches_done;
        }
        for record in records {
            if progress.done.contains_key(&record.index) {
                return Err(TuneError::Resume(format!(
                    "evaluations.jsonl holds evaluation #{} twice",
                    record.index
                )));
            }
            progress.add(record);
        }
        Ok(progress)
    }

    /// **Plan** a batch: each candidate is already recorded (a resume), answered by the cache
    /// (its record appended now), the same genome as an earlier candidate of the batch, or a
    /// job to run.
    fn plan(
        &self,
        candidates: &[Candidate],
        seeds: &[u64],
        progress: &mut Progress,
        sink: &mut Sink,
    ) -> Result<Vec<Source>, TuneError> {
        let evaluator = self.evaluator();
        let mut first_in_batch: BTreeMap<String, usize> = BTreeMap::new();
        let mut plan = Vec::with_capacity(candidates.len());
        for (i, c) in candidates.iter().enumerate() {
            if let Some(r) = progress.done.get(&c.index) {
                check_record(r, c, seeds)?;
                plan.push(Source::Recorded(r.clone()));
                continue;
            }
            let key = cache_key(c.genome.as_ref(), &c.hyperparams);
            let bound = evaluator.bound(c);
            let hit = progress.cache.get(&key).filter(|s| answers(s, bound));
            if let Some(source) = hit {
                let record = cached_copy(source, c, progress.batches_done);
                sink.append(progress, &record)?;
                plan.push(Source::Cached(record));
            } else if let Some(&j) = first_in_batch.get(&key) {
                plan.push(Source::SameAs(j));
            } else {
                first_in_batch.insert(key, i);
                plan.push(Source::Run);
            }
        }
        Ok(plan)
    }

    /// **Evaluate** the planned jobs on the executor, appending each record as it finishes,
    /// then the in-batch duplicates as copies. Returns one record per candidate.
    fn evaluate(
        &self,
        candidates: &[Candidate],
        plan: Vec<Source>,
        seeds: &[u64],
        progress: &mut Progress,
        sink: &mut Sink,
        cancel: &CancelFlag,
    ) -> Result<Vec<Evaluation>, TuneError> {
        let evaluator = self.evaluator();
        let executor = if self.settings.parallel {
            Executor::parallel()
        } else {
            Executor::sequential()
        };
        let jobs: Vec<usize> = (0..plan.len())
            .filter(|&i| matches!(plan[i], Source::Run))
            .collect();
        let mut results: Vec<Option<Evaluation>> = plan
            .iter()
            .map(|s| match s {
                Source::Recorded(r) | Source::Cached(r) => Some(r.clone()),
                Source::Run | Source::SameAs(_) => None,
            })
            .collect();
        let batch = progress.batches_done;
        let mut io_failure = None;
        executor.run(
            &jobs,
            // Once cancelled, jobs not yet started do not start.
            |&i| (!cancel.is_cancelled()).then(|| evaluator.evaluate(&candidates[i], seeds)),
            |k, result| {
                let i = jobs[k];
                let record = match result {
                    Ok(None) => return,
                    Ok(Some(record)) => record,
                    Err(reason) => Evaluation::failed(&candidates[i], seeds, reason),
                };
                let record = Evaluation {
                    batch: Some(batch),
                    ..record
                };
                if io_failure.is_none() {
                    if let Err(e) = sink.append(progress, &record) {
                        io_failure = Some(e);
                    }
                }
                results[i] = Some(record);
            },
        );
        if let Some(e) = io_failure {
            return Err(e);
        }
        if results
            .iter()
            .zip(&plan)
            .any(|(r, s)| r.is_none() && matches!(s, Source::Run))
        {
            return Err(TuneError::Cancelled);
        }
        for (i, source) in plan.iter().enumerate() {
            if let Source::SameAs(j) = *source {
                let Some(original) = results[j].clone() else {
                    return Err(TuneError::Cancelled);
                };
                let record = cached_copy(&original, &candidates[i], batch);
                sink.append(progress, &record)?;
                results[i] = Some(record);
            }
        }
        Ok(results.into_iter().flatten().collect())
    }

    /// **Commit** a batch: tell the optimizer its fitnesses, in ask order.
    fn commit(&mut self, results: &[Evaluation]) -> Result<(), TuneError> {
        let fitness: Vec<f64> = results.iter().map(|r| r.fitness).collect();
        self.optimizer.tell(&fitness)?;
        Ok(())
    }

    /// **Checkpoint**: the optimizer's state and the best so far, replaced atomically.
    fn checkpoint(
        &self,
        progress: &mut Progress,
        recorder: &mut dyn Recorder,
    ) -> Result<(), TuneError> {
        recorder
            .write_state(&self.state(progress.batches_done, progress.done.len() as u64)?)
            .map_err(io_err("writing state.json"))?;
        self.write_best(recorder, progress)
    }

    fn write_best(
        &self,
        recorder: &mut dyn Recorder,
        progress: &mut Progress,
    ) -> Result<(), TuneError> {
        let best = self.best_record(&progress.done, &mut progress.summary)?;
        recorder
            .write_best(&best)
            .map_err(io_err("writing best.json"))
    }

    fn evaluator(&self) -> Evaluator<'_> {
        Evaluator {
            objective: self.objective.as_ref(),
            fitness: self.fitness.as_ref(),
            max_epochs: self.settings.max_epochs,
            seeds_per_evaluation: self.settings.seeds_per_evaluation,
        }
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

    /// The best-so-far record; sets the summary's best.
    fn best_record(
        &self,
        done: &BTreeMap<u64, Evaluation>,
        summary: &mut TuneSummary,
    ) -> Result<BestRecord, TuneError> {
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
        let best = summary.best.as_ref();
        Ok(BestRecord {
            schema: STATE_SCHEMA,
            gadrl_version: crate::VERSION.to_string(),
            seed: self.settings.seed,
            finished: self.optimizer.is_finished(),
            index: best.map(|b| b.index),
            seeds: record.map(|e| e.seeds.clone()).unwrap_or_default(),
            genome: best.and_then(|b| b.genome.clone()),
            hyperparams: best.map(|b| b.hyperparams.clone()),
            fitness: best.map_or(f64::NEG_INFINITY, |b| b.fitness),
            epochs_to_target: summary.best_epochs_to_target,
            cost: summary.cost.clone(),
        })
    }
}
