//! The in-process executor: evaluations as tasks of rayon's global pool, or one at a time on
//! the driver's thread.

use std::collections::VecDeque;
use std::panic::{catch_unwind, AssertUnwindSafe};
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::{mpsc, Arc};
use std::time::Duration;

use crate::local_pool::panic_text;
use crate::{CancelFlag, Evaluator, Executor, ExecutorError, Finished, Job, JobResult};

/// Runs evaluations in this process. Parallel: each job is a task of rayon's global pool (the
/// pool the networks' matmuls share, so N evaluations never become 2N busy threads);
/// sequential: each runs on the driver's thread inside [`Executor::wait`].
pub struct LocalExecutor {
    evaluator: Evaluator,
    parallel: bool,
    /// Sequential mode's queue.
    queue: VecDeque<Job>,
    sender: mpsc::Sender<Finished>,
    receiver: mpsc::Receiver<Finished>,
    /// Set by [`Executor::cancel`]: queued jobs do not start.
    stopped: Arc<AtomicBool>,
    outstanding: usize,
}

impl LocalExecutor {
    /// An executor over `evaluator`.
    pub fn new(evaluator: Evaluator, parallel: bool) -> Self {
        let (sender, receiver) = mpsc::channel();
        Self {
            evaluator,
            parallel: parallel && rayon::current_num_threads() > 1,
            queue: VecDeque::new(),
            sender,
            receiver,
            stopped: Arc::new(AtomicBool::new(false)),
            outstanding: 0,
        }
    }
}

/// One job. A failure the machine caused, and a panic (a bug, not the candidate's result),
/// is a lost job: never recorded or cached as the candidate's fitness.
fn run_job(evaluator: &Evaluator, job: &Job) -> JobResult {
    match catch_unwind(AssertUnwindSafe(|| {
        evaluator.evaluate(&job.candidate, &job.seeds)
    })) {
        Ok(Ok(record)) => JobResult::Done(record),
        Ok(Err(lost)) => JobResult::Lost(lost.0),
        Err(payload) => JobResult::Lost(format!(
            "the evaluation panicked (a bug: please report it): {}",
            panic_text(payload)
        )),
    }
}

impl Executor for LocalExecutor {
    fn slots(&self) -> usize {
        if self.parallel {
            rayon::current_num_threads()
        } else {
            1
        }
    }

    fn submit(&mut self, jobs: &[Job]) -> Result<(), ExecutorError> {
        self.outstanding += jobs.len();
        if !self.parallel {
            self.queue.extend(jobs.iter().cloned());
            return Ok(());
        }
        for job in jobs {
            let job = job.clone();
            let evaluator = self.evaluator.clone();
            let sender = self.sender.clone();
            let stopped = self.stopped.clone();
            rayon::spawn(move || {
                let result = if stopped.load(Ordering::SeqCst) {
                    JobResult::NotRun
                } else {
                    run_job(&evaluator, &job)
                };
                // The receiver lives as long as the executor; a driver gone stops caring.
                let _ = sender.send(Finished {
                    index: job.candidate.index,
                    result,
                });
            });
        }
        Ok(())
    }

    fn wait(&mut self, cancel: &CancelFlag) -> Result<Vec<Finished>, ExecutorError> {
        if self.outstanding == 0 {
            return Ok(Vec::new());
        }
        if !self.parallel {
            let Some(job) = self.queue.pop_front() else {
                return Ok(Vec::new());
            };
            self.outstanding -= 1;
            let result = if self.stopped.load(Ordering::SeqCst) || cancel.is_cancelled() {
                JobResult::NotRun
            } else {
                run_job(&self.evaluator, &job)
            };
            return Ok(vec![Finished {
                index: job.candidate.index,
                result,
            }]);
        }
        loop {
            match self.receiver.recv_timeout(Duration::from_millis(100)) {
                Ok(first) => {
                    let mut done = vec![first];
                    done.extend(self.receiver.try_iter());
                    self.outstanding -= done.len();
                    return Ok(done);
                }
                Err(mpsc::RecvTimeoutError::Timeout) => {
                    if cancel.is_cancelled() {
                        self.stopped.store(true, Ordering::SeqCst);
                        return Ok(Vec::new());
                    }
                }
                Err(mpsc::RecvTimeoutError::Disconnected) => return Ok(Vec::new()),
            }
        }
    }

    fn outstanding(&self) -> usize {
        self.outstanding
    }

    fn cancel(&mut self) -> Result<(), ExecutorError> {
        self.stopped.store(true, Ordering::SeqCst);
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use std::sync::Arc;

    use super::*;
    use crate::{
        Candidate, EvalStatus, FailureCause, Hyperparams, InverseEpochs, Objective, ObjectiveError,
        Outcome,
    };

    /// Fails as its name says.
    struct Failing(Option<FailureCause>);

    impl Objective for Failing {
        fn evaluate(
            &self,
            _hyperparams: &Hyperparams,
            _seed: u64,
            _epoch_bound: Option<u32>,
        ) -> Result<Outcome, ObjectiveError> {
            match self.0 {
                Some(FailureCause::Candidate) => Err(ObjectiveError::candidate("diverged")),
                Some(FailureCause::Machine) => {
                    Err(ObjectiveError::machine("backend error: the bridge raised"))
                }
                None => panic!("index out of bounds"),
            }
        }
    }

    fn job_result(objective: Failing) -> JobResult {
        let evaluator = Evaluator {
            objective: Arc::new(objective),
            fitness: Arc::new(InverseEpochs {}),
            max_epochs: 10,
            seeds_per_evaluation: 1,
        };
        let job = Job {
            candidate: Candidate {
                index: 0,
                genome: None,
                hyperparams: Hyperparams::new(),
                must_beat: None,
            },
            seeds: vec![1],
        };
        run_job(&evaluator, &job)
    }

    /// Finding: every failure became a failed record (fitness −∞, cached by genome, never
    /// run again), a backend's exception and a panic included. Only the candidate's own
    /// failure is a result; the machine's and a panic are lost jobs.
    #[test]
    fn only_the_candidates_failures_are_results() {
        match job_result(Failing(Some(FailureCause::Candidate))) {
            JobResult::Done(record) => {
                assert!(
                    matches!(record.status, EvalStatus::Failed { .. }),
                    "{record:?}"
                );
                assert_eq!(record.fitness, f64::NEG_INFINITY);
            }
            other => panic!("a divergence is a result: {other:?}"),
        }
        match job_result(Failing(Some(FailureCause::Machine))) {
            JobResult::Lost(reason) => assert!(reason.contains("the bridge raised"), "{reason}"),
            other => panic!("a backend failure is no result: {other:?}"),
        }
        match job_result(Failing(None)) {
            JobResult::Lost(reason) => {
                assert!(reason.contains("panicked") && reason.contains("out of bounds"));
            }
            other => panic!("a panic is no result: {other:?}"),
        }
    }
}
