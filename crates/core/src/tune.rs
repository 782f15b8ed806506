//! The tune driver. Each batch goes through named phases: **plan** (which candidates are
//! already recorded, answered by the cache, or must run), **evaluate** (on the
//! [`Executor`], each record appended as it finishes), **commit** (tell the optimizer) and
//! **checkpoint** (state and best so far); a resume first **restores** from the records.
//! Asynchronous optimizers skip the batches (`tune_async.rs`).

use std::cmp::Reverse;
use std::collections::BTreeMap;
use std::sync::Arc;

use crate::seeds::evaluation_seeds;
use crate::{
    first_difference, BestRecord, CancelFlag, Candidate, EvalStatus, Evaluation, Evaluator,
    Executor, ExecutorError, Finished, Fitness, Genome, Hyperparams, Job, JobHandle, JobResult,
    LocalExecutor, Objective, Optimizer, OptimizerError, Recorder, Scored, TuneSettings, TuneState,
    TuneSummary, STATE_SCHEMA,
};

/// Receives progress as a tune runs.
pub trait TuneObserver {
    /// Before the first batch: records already done (resume) and the most candidates expected.
    fn on_start(&mut self, _done: &TuneSummary, _max_candidates: Option<u64>) {}
    /// After each new evaluation record.
    fn on_evaluation(&mut self, _evaluation: &Evaluation, _summary: &TuneSummary) {}
    /// What the executor says of its jobs while the tune waits (a cluster's queue: how many
    /// run, how many wait and why).
    fn on_status(&mut self, _status: &str) {}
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
    /// The executor failed (a scheduler command, its files).
    #[error(transparent)]
    Executor(#[from] ExecutorError),
    /// The directory holds a different tune, or a state that cannot be continued.
    #[error("cannot resume: {0}")]
    Resume(String),
    /// An evaluation was lost to the executor (see [`JobResult::Lost`]): the other results
    /// are recorded, nothing of this one is, and a resume runs it again.
    #[error(
        "evaluation #{index} ended without a result: {reason}; nothing of it is recorded, the \
         other results are (resume to run it again)"
    )]
    Lost {
        /// The candidate's index.
        index: u64,
        /// What the executor saw.
        reason: String,
    },
    /// The cancellation flag was set: the evaluations that were running are recorded and
    /// the tune can be resumed.
    #[error("cancelled; the finished evaluations are recorded (resume to go on)")]
    Cancelled,
}

pub(crate) fn io_err(context: &str) -> impl FnOnce(std::io::Error) -> TuneError + '_ {
    move |source| TuneError::Io {
        context: context.to_string(),
        source,
    }
}

/// What a resume read back: the checkpoint, if one was written, and every complete record.
pub type Resumed = (Option<TuneState>, Vec<Evaluation>);

/// Drives one tune: owns the loop, the cache and the checkpoint; the optimizer only steps.
pub struct Tuner {
    pub(crate) settings: TuneSettings,
    pub(crate) optimizer: Box<dyn Optimizer>,
    objective: Arc<dyn Objective>,
    fitness: Arc<dyn Fitness>,
    max_candidates: Option<u64>,
    executor: Option<Box<dyn Executor>>,
}

/// The cache key of a candidate or a record: its genome, or its hyperparameters for
/// genome-free optimizers. Two candidates of one key are the same evaluation, so a stored
/// result of that key may answer the later one ([`answers_bar`]). Public so that the Python
/// package's ask/tell optimizer keys its told results by the same rule.
pub fn cache_key(genome: Option<&Genome>, hyperparams: &Hyperparams) -> String {
    match genome {
        Some(g) => g.to_string(),
        None => hyperparams.to_string(),
    }
}

/// The cache rule's pruning half, one rule for the tune's driver and the Python package's
/// ask/tell optimizer: whether a stored result answers a candidate whose bar is `bar`
/// (`None`: unbounded). A result that finished (`pruned_under` `None`) answers any
/// candidate; one pruned under a bar answers only a candidate whose bar is at least as
/// strict (it would have been pruned no later). Bars are ordered by strictness, stricter
/// greater: the driver compares epoch bounds, fewer epochs stricter (as
/// [`std::cmp::Reverse`]); Python, which knows no epochs, the must-beat fitnesses, higher
/// stricter.
pub fn answers_bar<B: PartialOrd>(pruned_under: Option<B>, bar: Option<B>) -> bool {
    match (pruned_under, bar) {
        (None, _) => true,
        (Some(stored), Some(bar)) => bar >= stored,
        (Some(_), None) => false,
    }
}

/// Whether a stored result answers a candidate with this epoch bound ([`answers_bar`]):
/// any finished result does; a pruned one only if it trained at least as far as the new
/// bound allows.
pub(crate) fn answers(stored: &Evaluation, bound: Option<u32>) -> bool {
    let pruned_at = match stored.status {
        EvalStatus::Pruned { at } => Some(Reverse(at)),
        _ => None,
    };
    answers_bar(pruned_at, bound.map(Reverse))
}

/// A cache hit: the source's result (its status too, `pruned` included) under the new index.
pub(crate) fn cached_copy(
    source: &Evaluation,
    candidate: &Candidate,
    batch: Option<u64>,
) -> Evaluation {
    Evaluation {
        index: candidate.index,
        batch,
        cached_of: Some(source.index),
        epochs_trained: 0,
        wall_s: 0.0,
        ..source.clone()
    }
}

/// Checks that a stored record is the evaluation `candidate` would be: a record written by
/// another config (or another seed) must not be taken for this one's, nor one pruned under
/// a lower bound than the candidate's `bound` (a job queued by an earlier driver whose bar
/// was lower: it stopped where this candidate may still reach).
pub(crate) fn check_record(
    record: &Evaluation,
    candidate: &Candidate,
    seeds: &[u64],
    bound: Option<u32>,
) -> Result<(), TuneError> {
    if let (EvalStatus::Pruned { at }, false) = (&record.status, answers(record, bound)) {
        return Err(TuneError::Resume(format!(
            "evaluation #{} was pruned at epoch {at}, under another pruning bound than this \
             candidate trains to ({}): it was made by an earlier run of the tune whose bar was \
             lower; remove its record (records/{}.json, or its line in evaluations.jsonl) to \
             run it again",
            record.index,
            bound.map_or("no bound".to_string(), |b| format!("epoch {b}")),
            record.index
        )));
    }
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
pub(crate) struct Progress {
    pub summary: TuneSummary,
    pub done: BTreeMap<u64, Evaluation>,
    /// Indices in log order (the asynchronous scheme tells results in this order).
    pub order: Vec<u64>,
    pub cache: BTreeMap<String, Evaluation>,
    pub batches_done: u64,
    /// The optimizer's state at the last checkpoint (written again beside running jobs).
    pub checkpoint: serde_json::Value,
    /// Jobs the previous driver left running (from `state.json`), for the executor to find.
    pub handles: Vec<JobHandle>,
    /// Indices the batch scheme's optimizer asked in this run (replay included).
    pub asked: std::collections::BTreeSet<u64>,
}

impl Progress {
    /// Takes a record that was just made (or read back): counted, cached if it ran.
    fn add(&mut self, record: Evaluation) {
        self.summary.cost.count(&record);
        if record.cached_of.is_none() {
            let key = cache_key(record.genome.as_ref(), &record.hyperparams);
            self.cache.insert(key, record.clone());
        }
        self.order.push(record.index);
        self.done.insert(record.index, record);
    }
}

/// The record a finished job leaves, `None` if it did not run or was lost (a lost job's
/// reason is kept in `lost`, the first one only).
pub(crate) fn record_of(
    finished: Finished,
    candidate: &Candidate,
    seeds: &[u64],
    bound: Option<u32>,
    batch: Option<u64>,
    lost: &mut Option<TuneError>,
) -> Result<Option<Evaluation>, TuneError> {
    let record = match finished.result {
        JobResult::NotRun => return Ok(None),
        JobResult::Lost(reason) => {
            lost.get_or_insert(TuneError::Lost {
                index: finished.index,
                reason,
            });
            return Ok(None);
        }
        JobResult::Done(record) => {
            check_record(&record, candidate, seeds, bound)?;
            record
        }
        JobResult::Failed(reason) => Evaluation::failed(candidate, seeds, reason),
    };
    Ok(Some(Evaluation { batch, ..record }))
}

/// Where a candidate gets its record from: one rule for the batch driver and the
/// asynchronous one.
pub(crate) enum Source {
    /// Recorded before a resume.
    Recorded(Evaluation),
    /// Answered by the cache: a new record (the source's result under this index), to be
    /// appended.
    Cached(Evaluation),
    /// The same genome as candidate `index`, which runs now: it takes that result.
    SameAs(u64),
    /// Runs.
    Run,
}

/// Classifies candidate `c`: recorded (a resume; checked against `c`), answered by the
/// cache (a stored result answers it if it finished, or was pruned no earlier than `c`'s own
/// bound), the same genome as a candidate in `running` (cache key → index), or a job — which
/// is then added to `running`.
pub(crate) fn classify(
    evaluator: &Evaluator,
    c: &Candidate,
    seeds: &[u64],
    progress: &Progress,
    running: &mut BTreeMap<String, u64>,
    batch: Option<u64>,
) -> Result<Source, TuneError> {
    if let Some(r) = progress.done.get(&c.index) {
        check_record(r, c, seeds, evaluator.bound(c))?;
        return Ok(Source::Recorded(r.clone()));
    }
    let key = cache_key(c.genome.as_ref(), &c.hyperparams);
    let bound = evaluator.bound(c);
    if let Some(source) = progress.cache.get(&key).filter(|s| answers(s, bound)) {
        return Ok(Source::Cached(cached_copy(source, c, batch)));
    }
    if let Some(&original) = running.get(&key) {
        return Ok(Source::SameAs(original));
    }
    running.insert(key, c.index);
    Ok(Source::Run)
}

/// The parts of a run the phases share: where records go and who hears of them.
pub(crate) struct Sink<'r> {
    pub recorder: &'r mut dyn Recorder,
    pub observer: &'r mut dyn TuneObserver,
}

impl Sink<'_> {
    /// Appends a new record, counts it and tells the observer.
    pub fn append(
        &mut self,
        progress: &mut Progress,
        record: &Evaluation,
    ) -> Result<(), TuneError> {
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
            objective: Arc::from(objective),
            fitness: Arc::from(fitness),
            max_candidates,
            executor: None,
        }
    }

    /// Runs the evaluations on `executor` instead of in this process (the default, a
    /// [`LocalExecutor`] on rayon's global pool or sequential).
    pub fn set_executor(&mut self, executor: Box<dyn Executor>) {
        self.executor = Some(executor);
    }

    /// What evaluates one candidate of this tune, in this process (executors are built over
    /// it; `gadrl evaluate` runs one).
    pub fn evaluator(&self) -> Evaluator {
        Evaluator {
            objective: self.objective.clone(),
            fitness: self.fitness.clone(),
            max_epochs: self.settings.max_epochs,
            seeds_per_evaluation: self.settings.seeds_per_evaluation,
        }
    }

    /// The tune's identity: [`crate::tune_identity`] of its config.
    pub fn identity(&self) -> String {
        crate::tune_identity(&self.settings.config)
    }

    /// The optimizer, e.g. to read its final population.
    pub fn optimizer(&self) -> &dyn Optimizer {
        self.optimizer.as_ref()
    }

    /// Runs local evaluations in parallel on rayon's global pool, or one at a time.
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
        let mut executor = self.executor.take().unwrap_or_else(|| {
            Box::new(LocalExecutor::new(self.evaluator(), self.settings.parallel))
        });
        let result = self.drive(executor.as_mut(), recorder, resumed, observer, cancel);
        self.executor = Some(executor);
        result
    }

    fn drive(
        &mut self,
        executor: &mut dyn Executor,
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
        if self.optimizer.as_async().is_some() {
            self.run_async(executor, &seeds, &mut progress, &mut sink, cancel)?;
            self.write_best(sink.recorder, &mut progress)?;
            return Ok(progress.summary);
        }
        // A resume replays its recorded batches without writing: every record is checked
        // before any file changes, so a refused resume leaves the directory as it was. The
        // checkpoint is written once a batch brings something new (or at the end).
        let mut unwritten = false;
        loop {
            if cancel.is_cancelled() {
                return Err(TuneError::Cancelled);
            }
            let candidates = self.optimizer.ask()?;
            if candidates.is_empty() {
                break;
            }
            let plan = self.plan(&candidates, &seeds, &mut progress, &mut sink)?;
            let replayed = plan.iter().all(|s| matches!(s, Source::Recorded(_)));
            let results = self.evaluate(
                executor,
                &candidates,
                plan,
                &seeds,
                &mut progress,
                &mut sink,
                cancel,
            )?;
            self.commit(&results)?;
            progress.batches_done += 1;
            if replayed {
                progress.checkpoint = self.optimizer.save_state()?;
                unwritten = true;
            } else {
                self.checkpoint(&mut progress, sink.recorder, Vec::new())?;
                unwritten = false;
            }
        }
        // Every record answered a candidate the replay asked; one that answered none is not
        // this tune's.
        if let Some(index) = progress.done.keys().find(|i| !progress.asked.contains(i)) {
            return Err(TuneError::Resume(format!(
                "evaluations.jsonl holds evaluation #{index}, which this config never asks (the \
                 log was edited, or holds another tune's records)"
            )));
        }
        if unwritten {
            sink.recorder
                .write_state(&self.state(&progress, Vec::new()))
                .map_err(io_err("writing state.json"))?;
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
        let mut progress = Progress {
            checkpoint: self.optimizer.save_state()?,
            ..Progress::default()
        };
        let Some((state, records)) = resumed else {
            sink.recorder
                .write_state(&self.state(&progress, Vec::new()))
                .map_err(io_err("writing state.json"))?;
            return Ok(progress);
        };
        if let Some(state) = state {
            // Two versions may evaluate the same candidate differently: one tune's records
            // come from one version.
            if state.gadrl_version != crate::VERSION {
                return Err(TuneError::Resume(format!(
                    "the tune was started by gadrl {}, this is gadrl {}: its records would mix \
                     two versions' results (finish it with gadrl {}, or start a new tune)",
                    state.gadrl_version,
                    crate::VERSION,
                    state.gadrl_version
                )));
            }
            if let Some(key) = first_difference(&state.config, &self.settings.config) {
                return Err(TuneError::Resume(format!(
                    "the directory holds a tune of a different config (first difference at \
                     `{key}`)"
                )));
            }
            if records.is_empty() && state.evaluations > 0 {
                return Err(TuneError::Resume(format!(
                    "state.json counts {} evaluation records but evaluations.jsonl holds none: \
                     the log was lost or replaced",
                    state.evaluations,
                )));
            }
            progress.handles = state.running;
            // A batch scheme is replayed from its first batch whatever the checkpoint holds:
            // the optimizer asks the same candidates again and every record is checked
            // against the one it answers, so an edited or foreign record before the
            // checkpoint is refused, never trusted (a replay costs only asks and tells). The
            // asynchronous scheme's asks depend on the order results arrived in, which only
            // its checkpoint knows: it continues from there unless the log is shorter than
            // the checkpoint counts (its tail lost before it was synced).
            if self.optimizer.as_async().is_some() && records.len() as u64 >= state.evaluations {
                progress.checkpoint = state.optimizer.clone();
                self.optimizer.load_state(state.optimizer)?;
                progress.batches_done = state.batches_done;
            }
        }
        let seeds = self.evaluation_seeds();
        for record in records {
            if let Some(max) = self.max_candidates.filter(|&m| record.index >= m) {
                return Err(TuneError::Resume(format!(
                    "evaluations.jsonl holds evaluation #{}, beyond the {max} candidates this \
                     config asks (the log was edited, or holds another tune's records)",
                    record.index
                )));
            }
            if record.seeds != seeds {
                return Err(TuneError::Resume(format!(
                    "evaluation #{} in evaluations.jsonl has other seeds than this config asks \
                     for (the directory holds a tune of a different config or seed)",
                    record.index
                )));
            }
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
        let mut first_in_batch = BTreeMap::new();
        let mut plan = Vec::with_capacity(candidates.len());
        for c in candidates {
            progress.asked.insert(c.index);
            let batch = Some(progress.batches_done);
            let source = classify(&evaluator, c, seeds, progress, &mut first_in_batch, batch)?;
            if let Source::Cached(record) = &source {
                sink.append(progress, record)?;
            }
            plan.push(source);
        }
        Ok(plan)
    }

    /// **Evaluate** the planned jobs on the executor (those a previous driver left running
    /// are taken over), appending each record as it finishes, then the in-batch duplicates as
    /// copies. Returns one record per candidate.
    #[allow(clippy::too_many_arguments)]
    fn evaluate(
        &self,
        executor: &mut dyn Executor,
        candidates: &[Candidate],
        plan: Vec<Source>,
        seeds: &[u64],
        progress: &mut Progress,
        sink: &mut Sink,
        cancel: &CancelFlag,
    ) -> Result<Vec<Evaluation>, TuneError> {
        let jobs: Vec<Job> = plan
            .iter()
            .zip(candidates)
            .filter(|(s, _)| matches!(s, Source::Run))
            .map(|(_, c)| Job {
                candidate: c.clone(),
                seeds: seeds.to_vec(),
            })
            .collect();
        let mut results: Vec<Option<Evaluation>> = plan
            .iter()
            .map(|s| match s {
                Source::Recorded(r) | Source::Cached(r) => Some(r.clone()),
                Source::Run | Source::SameAs(_) => None,
            })
            .collect();
        let position: BTreeMap<u64, usize> = candidates
            .iter()
            .enumerate()
            .map(|(i, c)| (c.index, i))
            .collect();
        self.start(executor, &jobs, progress, sink.recorder)?;
        let batch = Some(progress.batches_done);
        // A lost job ends the batch without a result: the others run to their end (and are
        // recorded), then the tune stops.
        let mut lost = None;
        while executor.outstanding() > 0 {
            if cancel.is_cancelled() {
                return Err(self.stop(executor, candidates, seeds, batch, progress, sink));
            }
            let finished = executor.wait(cancel)?;
            if let Some(status) = executor.status() {
                sink.observer.on_status(&status);
            }
            for finished in finished {
                let Some(&i) = position.get(&finished.index) else {
                    continue;
                };
                let bound = self.evaluator().bound(&candidates[i]);
                let record = record_of(finished, &candidates[i], seeds, bound, batch, &mut lost)?;
                if let Some(record) = record {
                    sink.append(progress, &record)?;
                    results[i] = Some(record);
                }
            }
        }
        if let Some(lost) = lost {
            return Err(lost);
        }
        if results
            .iter()
            .zip(&plan)
            .any(|(r, s)| r.is_none() && matches!(s, Source::Run))
        {
            return Err(TuneError::Cancelled);
        }
        for (i, source) in plan.iter().enumerate() {
            if let Source::SameAs(original) = *source {
                let Some(original) = position.get(&original).and_then(|&j| results[j].clone())
                else {
                    return Err(TuneError::Cancelled);
                };
                let record = cached_copy(&original, &candidates[i], batch);
                sink.append(progress, &record)?;
                results[i] = Some(record);
            }
        }
        Ok(results.into_iter().flatten().collect())
    }

    /// Hands `jobs` to the executor — first those it finds from a previous driver — and records
    /// the running jobs in `state.json`, so a killed driver finds them again.
    pub(crate) fn start(
        &self,
        executor: &mut dyn Executor,
        jobs: &[Job],
        progress: &mut Progress,
        recorder: &mut dyn Recorder,
    ) -> Result<(), TuneError> {
        if jobs.is_empty() {
            return Ok(());
        }
        let handles = std::mem::take(&mut progress.handles);
        let taken = executor.reattach(jobs, &handles)?;
        let fresh: Vec<Job> = jobs
            .iter()
            .filter(|j| !taken.contains(&j.candidate.index))
            .cloned()
            .collect();
        executor.submit(&fresh)?;
        let running = executor.handles();
        if !running.is_empty() {
            recorder
                .write_state(&self.state(progress, running))
                .map_err(io_err("writing state.json"))?;
        }
        Ok(())
    }

    /// Cancelled: the executor stops what it can; what still finishes is recorded.
    pub(crate) fn stop(
        &self,
        executor: &mut dyn Executor,
        candidates: &[Candidate],
        seeds: &[u64],
        batch: Option<u64>,
        progress: &mut Progress,
        sink: &mut Sink,
    ) -> TuneError {
        if let Err(e) = executor.cancel() {
            return e.into();
        }
        // A fresh flag: waiting now means waiting for the running evaluations to end.
        let waiting = CancelFlag::new();
        while executor.outstanding() > 0 {
            let finished = match executor.wait(&waiting) {
                Ok(f) => f,
                Err(e) => return e.into(),
            };
            for f in finished {
                let Some(c) = candidates.iter().find(|c| c.index == f.index) else {
                    continue;
                };
                match record_of(f, c, seeds, self.evaluator().bound(c), batch, &mut None) {
                    Ok(Some(record)) => {
                        if let Err(e) = sink.append(progress, &record) {
                            return e;
                        }
                    }
                    Ok(None) => {}
                    Err(e) => return e,
                }
            }
        }
        TuneError::Cancelled
    }

    /// **Commit** a batch: tell the optimizer its fitnesses, in ask order.
    fn commit(&mut self, results: &[Evaluation]) -> Result<(), TuneError> {
        let fitness: Vec<f64> = results.iter().map(|r| r.fitness).collect();
        self.optimizer.tell(&fitness)?;
        Ok(())
    }

    /// **Checkpoint**: the optimizer's state (with the jobs still running) and the best so
    /// far, replaced atomically.
    pub(crate) fn checkpoint(
        &self,
        progress: &mut Progress,
        recorder: &mut dyn Recorder,
        running: Vec<JobHandle>,
    ) -> Result<(), TuneError> {
        progress.checkpoint = self.optimizer.save_state()?;
        recorder
            .write_state(&self.state(progress, running))
            .map_err(io_err("writing state.json"))?;
        self.write_best(recorder, progress)
    }

    pub(crate) fn write_best(
        &self,
        recorder: &mut dyn Recorder,
        progress: &mut Progress,
    ) -> Result<(), TuneError> {
        let best = self.best_record(&progress.done, &mut progress.summary)?;
        recorder
            .write_best(&best)
            .map_err(io_err("writing best.json"))
    }

    /// The checkpoint as of `progress`, with the jobs still running.
    pub(crate) fn state(&self, progress: &Progress, running: Vec<JobHandle>) -> TuneState {
        TuneState {
            schema: STATE_SCHEMA,
            gadrl_version: crate::VERSION.to_string(),
            config: self.settings.config.clone(),
            batches_done: progress.batches_done,
            evaluations: progress.done.len() as u64,
            optimizer: progress.checkpoint.clone(),
            running,
        }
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

#[cfg(test)]
mod tests {
    use super::*;

    fn candidate() -> Candidate {
        Candidate {
            index: 4,
            genome: None,
            hyperparams: Hyperparams::new(),
            must_beat: None,
        }
    }

    /// Finding: a record made under another pruning bound (a job an earlier driver queued
    /// with a lower bar) was taken for this candidate's. One pruned before this candidate's
    /// bound is refused; one pruned at or past it, or not pruned, answers it.
    #[test]
    fn a_record_pruned_under_a_lower_bound_is_not_the_candidates() {
        let c = candidate();
        let pruned = Evaluation::untrained(&c, &[1], EvalStatus::Pruned { at: 5 });
        let err = check_record(&pruned, &c, &[1], Some(8)).unwrap_err();
        assert!(err.to_string().contains("another pruning bound"), "{err}");
        assert!(
            check_record(&pruned, &c, &[1], None).is_err(),
            "no bound: it runs to the cap"
        );
        check_record(&pruned, &c, &[1], Some(5)).unwrap();
        check_record(&pruned, &c, &[1], Some(3)).unwrap();
        let finished = Evaluation::untrained(&c, &[1], EvalStatus::Ok);
        check_record(&finished, &c, &[1], Some(8)).unwrap();
        check_record(&finished, &c, &[1], None).unwrap();
    }

    /// The one cache rule in both of its units: epoch bounds (fewer epochs stricter, as the
    /// driver compares them) and must-beat fitnesses (higher stricter, as Python does).
    #[test]
    fn the_cache_rule_reads_the_same_in_epochs_and_in_bars() {
        use std::cmp::Reverse;
        // Pruned at epoch 5: answers bounds of 5 or fewer epochs, not 8, not unbounded.
        let at = Some(Reverse(5u32));
        assert!(answers_bar(at, Some(Reverse(5))));
        assert!(answers_bar(at, Some(Reverse(3))));
        assert!(!answers_bar(at, Some(Reverse(8))));
        assert!(!answers_bar(at, None));
        // Pruned under a bar of 0.2: answers bars of 0.2 or higher, not 0.1, not unbounded.
        assert!(answers_bar(Some(0.2), Some(0.2)));
        assert!(answers_bar(Some(0.2), Some(0.5)));
        assert!(!answers_bar(Some(0.2), Some(0.1)));
        assert!(!answers_bar(Some(0.2), None));
        // Finished: answers every candidate.
        assert!(answers_bar(None::<f64>, None));
        assert!(answers_bar(None, Some(0.1)));
    }
}
