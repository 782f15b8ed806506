//! A job the executor loses (a cluster's time limit, a crashed node) is not a result: nothing
//! of it is recorded or cached, the tune stops once the other jobs end, and a resume runs it
//! again — ending where an uninterrupted tune ends.

use gadrl_core::{
    CancelFlag, Evaluation, Executor, ExecutorError, Finished, Job, JobResult, LocalExecutor,
    MemoryRecorder, Resumed, TuneError,
};
use gadrl_ga::{synthetic_tuner, GaConfig, Scheme};

/// Runs jobs locally but reports candidate `lose` lost, as a cluster executor does after its
/// retries.
struct Losing {
    inner: LocalExecutor,
    lose: u64,
}

impl Executor for Losing {
    fn slots(&self) -> usize {
        self.inner.slots()
    }
    fn submit(&mut self, jobs: &[Job]) -> Result<(), ExecutorError> {
        self.inner.submit(jobs)
    }
    fn wait(&mut self, cancel: &CancelFlag) -> Result<Vec<Finished>, ExecutorError> {
        let mut finished = self.inner.wait(cancel)?;
        for f in &mut finished {
            if f.index == self.lose {
                f.result = JobResult::Lost("slurm job 7_3: TIMEOUT (after 2 attempts)".into());
            }
        }
        Ok(finished)
    }
    fn outstanding(&self) -> usize {
        self.inner.outstanding()
    }
    fn cancel(&mut self) -> Result<(), ExecutorError> {
        self.inner.cancel()
    }
}

fn key(e: &Evaluation) -> (u64, String, f64, u32) {
    (
        e.index,
        format!("{:?}", e.status),
        e.fitness,
        e.epochs_trained,
    )
}

fn check(ga: &GaConfig, lose: u64) {
    let mut whole = MemoryRecorder::default();
    let mut tuner = synthetic_tuner(ga, 3).unwrap();
    tuner
        .run(&mut whole, None, &mut (), &CancelFlag::new())
        .unwrap();

    let mut first = MemoryRecorder::default();
    let mut tuner = synthetic_tuner(ga, 3).unwrap();
    let inner = LocalExecutor::new(tuner.evaluator(), false);
    tuner.set_executor(Box::new(Losing { inner, lose }));
    let err = tuner
        .run(&mut first, None, &mut (), &CancelFlag::new())
        .unwrap_err();
    match &err {
        TuneError::Lost { index, reason } => {
            assert_eq!(*index, lose);
            assert!(reason.contains("TIMEOUT"), "{reason}");
        }
        other => panic!("expected a lost evaluation, got {other}"),
    }
    assert!(
        first.evaluations.iter().all(|e| e.index != lose),
        "the lost evaluation left a record"
    );
    assert!(
        first
            .evaluations
            .iter()
            .all(|e| !matches!(e.status, gadrl_core::EvalStatus::Failed { .. })),
        "a lost job became a failed evaluation"
    );

    let resumed: Resumed = (first.state.clone(), first.evaluations.clone());
    let mut second = MemoryRecorder {
        evaluations: first.evaluations.clone(),
        ..MemoryRecorder::default()
    };
    let mut tuner = synthetic_tuner(ga, 3).unwrap();
    tuner
        .run(&mut second, Some(resumed), &mut (), &CancelFlag::new())
        .unwrap();
    let rerun = second
        .evaluations
        .iter()
        .find(|e| e.index == lose)
        .expect("the resume ran the lost evaluation");
    assert!(rerun.cached_of.is_none() || rerun.epochs_trained == 0);
    let mut got: Vec<_> = second.evaluations.iter().map(key).collect();
    got.sort_by_key(|k| k.0);
    let mut want: Vec<_> = whole.evaluations.iter().map(key).collect();
    want.sort_by_key(|k| k.0);
    assert_eq!(got, want, "{:?} losing #{lose}", ga.scheme);
}

#[test]
fn a_lost_job_is_not_recorded_and_runs_again_on_resume() {
    check(&GaConfig::default(), 3);
    // In a later generation, so that the population is told before the loss.
    check(&GaConfig::default(), 35);
}

#[test]
fn a_lost_job_of_the_asynchronous_scheme_runs_again_on_resume() {
    let ga = GaConfig {
        scheme: Scheme::SteadyStateAsync,
        ..GaConfig::default()
    };
    check(&ga, 3);
    check(&ga, 40);
}
