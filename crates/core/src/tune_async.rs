//! The driver for asynchronous optimizers: no batches; whenever an executor slot frees, a new
//! candidate is asked, and each result is told the moment it arrives. `state.json` is written
//! after every ask and every tell, so a resume continues from exactly where the driver was:
//! candidates in flight are found again (or submitted), results recorded but not yet told are
//! told in the order of the log.

use std::collections::BTreeMap;

use crate::tune::{
    cache_key, cached_copy, check_record, classify, record_of, Progress, Sink, Source,
};
use crate::{
    AsyncOptimizer, CancelFlag, Candidate, Executor, Finished, Job, OptimizerError, TuneError,
    Tuner,
};

/// What is in flight: the running candidates, by index and by cache key, and the duplicates
/// waiting for a running candidate's result.
#[derive(Default)]
struct Flight {
    running: BTreeMap<u64, Candidate>,
    by_key: BTreeMap<String, u64>,
    followers: BTreeMap<u64, Vec<Candidate>>,
}

impl Tuner {
    pub(crate) fn run_async(
        &mut self,
        executor: &mut dyn Executor,
        seeds: &[u64],
        progress: &mut Progress,
        sink: &mut Sink,
        cancel: &CancelFlag,
    ) -> Result<(), TuneError> {
        let mut flight = Flight::default();
        let waiting = self.resume_in_flight(seeds, progress)?;
        self.launch(executor, waiting, seeds, &mut flight, progress, sink)?;
        // Once a job is lost nothing new is asked: the running ones end, then the tune stops.
        let mut lost = None;
        loop {
            if cancel.is_cancelled() {
                let running: Vec<Candidate> = flight.running.values().cloned().collect();
                return Err(self.stop(executor, &running, seeds, None, progress, sink));
            }
            // Fill every free slot; cache hits answered at once free theirs again.
            let mut asked_any = false;
            while lost.is_none() {
                let free = executor.slots().saturating_sub(flight.running.len());
                let fresh = if free > 0 {
                    self.async_optimizer()?.ask_more(free)?
                } else {
                    Vec::new()
                };
                if fresh.is_empty() {
                    break;
                }
                asked_any = true;
                self.launch(executor, fresh, seeds, &mut flight, progress, sink)?;
            }
            if executor.outstanding() == 0 {
                if let Some(lost) = lost {
                    self.save(executor, progress, sink)?;
                    return Err(lost);
                }
                if self.optimizer.is_finished() {
                    return Ok(());
                }
                if !asked_any {
                    return Err(OptimizerError::State(
                        "the asynchronous optimizer asked nothing while nothing was running".into(),
                    )
                    .into());
                }
                continue;
            }
            let finished = executor.wait(cancel)?;
            if let Some(status) = executor.status() {
                sink.observer.on_status(&status);
            }
            self.tell_finished(finished, seeds, &mut flight, progress, sink, &mut lost)?;
            self.save(executor, progress, sink)?;
        }
    }

    /// A resume: results that reached the log after the last state are told first, in log
    /// order; the other candidates in flight are handed back, to run (or be found running)
    /// again. A fresh tune has nothing in flight, and this hands back nothing.
    fn resume_in_flight(
        &mut self,
        seeds: &[u64],
        progress: &Progress,
    ) -> Result<Vec<Candidate>, TuneError> {
        let asked = self.async_optimizer()?.in_flight();
        let recorded: Vec<u64> = progress
            .order
            .iter()
            .copied()
            .filter(|i| asked.iter().any(|c| c.index == *i))
            .collect();
        for index in &recorded {
            let record = &progress.done[index];
            if let Some(c) = asked.iter().find(|c| c.index == *index) {
                check_record(record, c, seeds, self.evaluator().bound(c))?;
            }
            self.async_optimizer()?.tell_one(*index, record.fitness)?;
        }
        Ok(asked
            .into_iter()
            .filter(|c| !recorded.contains(&c.index))
            .collect())
    }

    /// Records and tells each finished candidate's result, and copies of it for the
    /// duplicates that waited for it. A job not run (stopped) or lost is neither: a resume
    /// runs it and its duplicates again (the first loss is kept in `lost`).
    fn tell_finished(
        &mut self,
        finished: Vec<Finished>,
        seeds: &[u64],
        flight: &mut Flight,
        progress: &mut Progress,
        sink: &mut Sink,
        lost: &mut Option<TuneError>,
    ) -> Result<(), TuneError> {
        for finished in finished {
            let Some(candidate) = flight.running.remove(&finished.index) else {
                continue;
            };
            flight.by_key.remove(&cache_key(
                candidate.genome.as_ref(),
                &candidate.hyperparams,
            ));
            let followers = flight.followers.remove(&candidate.index);
            let bound = self.evaluator().bound(&candidate);
            let Some(record) = record_of(finished, &candidate, seeds, bound, None, lost)? else {
                continue;
            };
            sink.append(progress, &record)?;
            self.async_optimizer()?
                .tell_one(record.index, record.fitness)?;
            for f in followers.unwrap_or_default() {
                let copy = cached_copy(&record, &f, None);
                sink.append(progress, &copy)?;
                self.async_optimizer()?.tell_one(copy.index, copy.fitness)?;
            }
        }
        Ok(())
    }

    /// Plans newly asked (or resumed) candidates: a recorded one is told its record, a cache
    /// hit is recorded and told at once, a duplicate of a running candidate waits for it, the
    /// rest run. `state.json` is written before anything is submitted and again after.
    fn launch(
        &mut self,
        executor: &mut dyn Executor,
        candidates: Vec<Candidate>,
        seeds: &[u64],
        flight: &mut Flight,
        progress: &mut Progress,
        sink: &mut Sink,
    ) -> Result<(), TuneError> {
        if candidates.is_empty() {
            return Ok(());
        }
        self.save(executor, progress, sink)?;
        let evaluator = self.evaluator();
        let mut jobs = Vec::new();
        for c in candidates {
            match classify(&evaluator, &c, seeds, progress, &mut flight.by_key, None)? {
                Source::Recorded(record) => {
                    self.async_optimizer()?.tell_one(c.index, record.fitness)?;
                }
                Source::Cached(record) => {
                    sink.append(progress, &record)?;
                    self.async_optimizer()?.tell_one(c.index, record.fitness)?;
                }
                Source::SameAs(original) => flight.followers.entry(original).or_default().push(c),
                Source::Run => {
                    flight.running.insert(c.index, c.clone());
                    jobs.push(Job {
                        candidate: c,
                        seeds: seeds.to_vec(),
                    });
                }
            }
        }
        self.start(executor, &jobs, progress, sink.recorder)?;
        self.save(executor, progress, sink)
    }

    /// The optimizer's asynchronous protocol (this driver runs only when it has one).
    fn async_optimizer(&mut self) -> Result<&mut dyn AsyncOptimizer, TuneError> {
        self.optimizer.as_async().ok_or_else(|| {
            OptimizerError::State("the optimizer has no asynchronous protocol".into()).into()
        })
    }

    /// Writes the optimizer's current state, the running jobs and the best so far.
    fn save(
        &self,
        executor: &dyn Executor,
        progress: &mut Progress,
        sink: &mut Sink,
    ) -> Result<(), TuneError> {
        self.checkpoint(progress, sink.recorder, executor.handles())
    }
}
