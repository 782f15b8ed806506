//! An executor on a simulated clock: each evaluation is computed at once but occupies one of
//! `slots` slots for a duration a function gives it, so schemes can be compared on a
//! 32-slot "cluster" in milliseconds (slot utilisation, makespan).

use std::collections::VecDeque;
use std::sync::{Arc, Mutex, PoisonError};

use crate::{CancelFlag, Evaluation, Evaluator, Executor, ExecutorError, Finished, Job, JobResult};

/// One simulated evaluation: when it held its slot.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SimulatedRun {
    /// The candidate's index.
    pub index: u64,
    /// Simulated start, seconds.
    pub start: f64,
    /// Simulated end, seconds.
    pub end: f64,
}

/// How long a simulated evaluation takes, from its record (e.g. epochs trained × seconds).
pub type DurationFn = Box<dyn Fn(&Evaluation) -> f64 + Send>;

/// What a [`SimulatedExecutor`] ran, readable after the tuner that owns the executor is
/// done (clones share it).
#[derive(Debug, Clone, Default)]
pub struct Timeline {
    slots: usize,
    runs: Arc<Mutex<Vec<SimulatedRun>>>,
}

impl Timeline {
    /// Every evaluation that ran, in start order.
    pub fn runs(&self) -> Vec<SimulatedRun> {
        self.runs
            .lock()
            .unwrap_or_else(PoisonError::into_inner)
            .clone()
    }

    /// Simulated seconds from the first start to the last end.
    pub fn makespan(&self) -> f64 {
        self.runs().iter().map(|r| r.end).fold(0.0, f64::max)
    }

    /// Busy slot-seconds over all slot-seconds of the makespan.
    pub fn utilisation(&self) -> f64 {
        let busy: f64 = self.runs().iter().map(|r| r.end - r.start).sum();
        let span = self.makespan();
        if span > 0.0 {
            busy / (self.slots as f64 * span)
        } else {
            0.0
        }
    }

    /// Idle slot-seconds before the last evaluation started: time a slot waited while work
    /// remained (0 for a scheme that keeps every slot busy).
    pub fn idle_while_work_remained(&self) -> f64 {
        let runs = self.runs();
        let last_start = runs.iter().map(|r| r.start).fold(0.0, f64::max);
        let busy: f64 = runs
            .iter()
            .map(|r| (r.end.min(last_start) - r.start).max(0.0))
            .sum();
        self.slots as f64 * last_start - busy
    }
}

/// Evaluations on a simulated clock with `slots` slots (see the module docs).
pub struct SimulatedExecutor {
    evaluator: Evaluator,
    slots: usize,
    duration: DurationFn,
    now: f64,
    queue: VecDeque<Job>,
    /// Running: (its run, its result).
    running: Vec<(SimulatedRun, JobResult)>,
    timeline: Timeline,
    cancelled: bool,
}

impl SimulatedExecutor {
    /// `slots` simulated slots; `duration` gives each evaluation's simulated seconds.
    pub fn new(evaluator: Evaluator, slots: usize, duration: DurationFn) -> Self {
        let slots = slots.max(1);
        Self {
            evaluator,
            slots,
            duration,
            now: 0.0,
            queue: VecDeque::new(),
            running: Vec::new(),
            timeline: Timeline {
                slots,
                runs: Arc::default(),
            },
            cancelled: false,
        }
    }

    /// A handle on what this executor runs, to read after the tune.
    pub fn timeline(&self) -> Timeline {
        self.timeline.clone()
    }

    fn start_queued(&mut self) {
        while self.running.len() < self.slots {
            let Some(job) = self.queue.pop_front() else {
                return;
            };
            let (result, duration) = match self.evaluator.evaluate(&job.candidate, &job.seeds) {
                Ok(record) => {
                    let duration = (self.duration)(&record).max(0.0);
                    (JobResult::Done(record), duration)
                }
                Err(lost) => (JobResult::Lost(lost.0), 0.0),
            };
            let run = SimulatedRun {
                index: job.candidate.index,
                start: self.now,
                end: self.now + duration,
            };
            self.timeline
                .runs
                .lock()
                .unwrap_or_else(PoisonError::into_inner)
                .push(run);
            self.running.push((run, result));
        }
    }
}

impl Executor for SimulatedExecutor {
    fn slots(&self) -> usize {
        self.slots
    }

    fn submit(&mut self, jobs: &[Job]) -> Result<(), ExecutorError> {
        self.queue.extend(jobs.iter().cloned());
        self.start_queued();
        Ok(())
    }

    fn wait(&mut self, _cancel: &CancelFlag) -> Result<Vec<Finished>, ExecutorError> {
        if self.cancelled {
            let mut done: Vec<Finished> = self
                .queue
                .drain(..)
                .map(|j| Finished {
                    index: j.candidate.index,
                    result: JobResult::NotRun,
                })
                .collect();
            done.extend(self.running.drain(..).map(|(r, _)| Finished {
                index: r.index,
                result: JobResult::NotRun,
            }));
            return Ok(done);
        }
        let Some(next) = self.running.iter().map(|(r, _)| r.end).reduce(f64::min) else {
            return Ok(Vec::new());
        };
        self.now = next;
        let (ended, still): (Vec<_>, Vec<_>) =
            self.running.drain(..).partition(|(r, _)| r.end <= next);
        self.running = still;
        self.start_queued();
        Ok(ended
            .into_iter()
            .map(|(r, result)| Finished {
                index: r.index,
                result,
            })
            .collect())
    }

    fn outstanding(&self) -> usize {
        self.queue.len() + self.running.len()
    }

    fn cancel(&mut self) -> Result<(), ExecutorError> {
        self.cancelled = true;
        Ok(())
    }
}
