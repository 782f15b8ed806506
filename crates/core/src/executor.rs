//! Where a tune's evaluations run: the [`Executor`] trait the driver submits to and waits on,
//! and its configuration plugin. [`LocalExecutor`](crate::LocalExecutor) runs them in this
//! process; `gadrl-slurm` submits them as Slurm job arrays.

use std::path::PathBuf;

use serde::{Deserialize, Serialize};

use crate::{CancelFlag, Candidate, ConfigError, Evaluation, Evaluator};

/// One evaluation to run: a planned candidate and the seeds it trains on.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Job {
    /// The candidate (its `must_beat` sets the epoch bound).
    pub candidate: Candidate,
    /// The tune's evaluation seeds.
    pub seeds: Vec<u64>,
}

/// How a submitted job ended.
#[derive(Debug, Clone, PartialEq)]
pub enum JobResult {
    /// It wrote its record (a failed evaluation — divergence, an env error — included).
    Done(Evaluation),
    /// The evaluation itself failed without writing its record (a panic in this process): a
    /// failed evaluation with this reason, cached like any result.
    Failed(String),
    /// It ended without a record for a reason outside the evaluation — a scheduler's time
    /// limit or cancellation, a crashed node, an I/O error — after the executor's retries.
    /// It is no result: nothing is recorded or cached, the tune stops once the other running
    /// jobs end, and a resume runs it again.
    Lost(String),
    /// It never ran, or was stopped by [`Executor::cancel`]: nothing is recorded and a resume
    /// runs it again.
    NotRun,
}

/// A finished job.
#[derive(Debug, Clone, PartialEq)]
pub struct Finished {
    /// The candidate's index.
    pub index: u64,
    /// How it ended.
    pub result: JobResult,
}

/// A running job as a cluster scheduler knows it, kept in `state.json` so that a restarted
/// driver finds it again instead of submitting it twice.
#[derive(Debug, Clone, PartialEq, Eq, Serialize, Deserialize)]
pub struct JobHandle {
    /// The candidate's index.
    pub index: u64,
    /// The scheduler's id of the job (Slurm: `<array job id>_<task id>`).
    pub job: String,
    /// Which attempt this is (0 first, then retries).
    #[serde(default)]
    pub attempt: u32,
}

/// Why an executor could not go on (distinct from a failed evaluation, which is a record).
#[derive(Debug, thiserror::Error)]
pub enum ExecutorError {
    /// A scheduler command failed.
    #[error("{command}: {message}")]
    Command {
        /// The command line.
        command: String,
        /// What went wrong (its stderr, or why it could not start).
        message: String,
    },
    /// Reading or writing the tune directory failed.
    #[error("{context}: {source}")]
    Io {
        /// What was being done.
        context: String,
        /// The I/O error.
        source: std::io::Error,
    },
}

/// Runs a tune's evaluations. The driver submits jobs, then waits; an executor reports each
/// submitted job exactly once.
pub trait Executor: Send {
    /// How many evaluations run at once (the asynchronous scheme keeps this many busy).
    fn slots(&self) -> usize;

    /// Starts these jobs (those beyond [`Executor::slots`] queue).
    fn submit(&mut self, jobs: &[Job]) -> Result<(), ExecutorError>;

    /// Blocks until at least one submitted job finished and returns every finished one; returns
    /// early (possibly with none) once `cancel` is set, or when its [`Executor::status`]
    /// changed. Empty when nothing is outstanding.
    fn wait(&mut self, cancel: &CancelFlag) -> Result<Vec<Finished>, ExecutorError>;

    /// Submitted jobs not yet reported.
    fn outstanding(&self) -> usize;

    /// Stops what it can (Ctrl-C): a cluster executor cancels its jobs, which then come back
    /// from [`Executor::wait`] as [`JobResult::NotRun`]; evaluations running in this process
    /// finish and are reported, queued ones do not start.
    fn cancel(&mut self) -> Result<(), ExecutorError>;

    /// What the executor knows of its jobs now, for the progress line (a cluster's queue:
    /// how many run, how many wait and why); `None` when it has nothing to say.
    fn status(&self) -> Option<String> {
        None
    }

    /// The running jobs a restarted driver could find again (kept in `state.json`).
    fn handles(&self) -> Vec<JobHandle> {
        Vec::new()
    }

    /// On resume: takes over the jobs among `jobs` that a previous driver submitted and that
    /// still run or have finished (known from `handles` or the executor's own files), and
    /// returns their indices; the driver submits the others.
    fn reattach(
        &mut self,
        _jobs: &[Job],
        _handles: &[JobHandle],
    ) -> Result<Vec<u64>, ExecutorError> {
        Ok(Vec::new())
    }
}

/// What an executor is built from.
#[derive(Debug, Clone)]
pub struct ExecutorContext {
    /// Evaluates a candidate in this process.
    pub evaluator: Evaluator,
    /// Run local evaluations in parallel (on rayon's global pool).
    pub parallel: bool,
    /// The tune directory (on a filesystem the cluster's nodes share, for a cluster executor).
    pub dir: PathBuf,
    /// The `gadrl` program a cluster job runs (`gadrl evaluate DIR --index I`).
    pub program: PathBuf,
    /// The tune's name (in job names).
    pub name: String,
    /// The tune's identity ([`crate::tune_identity`] of its config): in every job file and
    /// job name, so that another tune's are never taken for this one's.
    pub identity: String,
    /// The process's cancellation flag (Ctrl-C): an executor waiting on something else than
    /// its jobs (a controller that does not answer) stops waiting once it is set.
    pub cancel: CancelFlag,
}

/// An executor configuration (`executor = { type = "...", ... }`, a typetag plugin).
#[typetag::serde(tag = "type")]
pub trait ExecutorConfig: Send + Sync + std::fmt::Debug {
    /// Checks every field, and that what the executor needs is there (a scheduler's commands,
    /// a partition): called once, before anything is written. The error names the field.
    fn validate(&self) -> Result<(), ConfigError> {
        Ok(())
    }

    /// Builds the executor for one tune.
    fn build(&self, context: &ExecutorContext) -> Result<Box<dyn Executor>, ExecutorError>;
}

/// `executor = { type = "local" }`: evaluations in this process, on rayon's global pool (the
/// default).
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct LocalExecutorConfig {}

#[typetag::serde(name = "local")]
impl ExecutorConfig for LocalExecutorConfig {
    fn build(&self, context: &ExecutorContext) -> Result<Box<dyn Executor>, ExecutorError> {
        Ok(Box::new(crate::LocalExecutor::new(
            context.evaluator.clone(),
            context.parallel,
        )))
    }
}
