//! The Slurm executor: submits with `sbatch --array`, follows with `squeue`, cancels with
//! `scancel`; each array task's record arrives as a file in the tune directory.

use std::collections::{BTreeMap, BTreeSet};
use std::path::{Path, PathBuf};
use std::sync::Mutex;
use std::time::{Duration, Instant};

use gadrl_core::{
    CancelFlag, Executor, ExecutorContext, ExecutorError, Finished, Job, JobFiles, JobHandle,
    JobResult,
};

use serde::Serialize;

use crate::commands::{
    job_named, job_state, never_clears, queued_tasks, Command, JobState, QueuedTask,
};
use crate::submission::{slurm_dir, Submission};
use crate::SlurmConfig;

/// A submitted evaluation.
#[derive(Debug)]
struct Task {
    job: Job,
    /// `<array job id>_<task id>`; `None` for a job found finished on resume.
    id: Option<String>,
    attempt: u32,
    /// When Slurm was first seen to have ended it (or to know nothing of it) while it had no
    /// record.
    ended_since: Option<Instant>,
}

/// Runs a tune's evaluations as Slurm array tasks (see [`SlurmConfig`]).
pub struct SlurmExecutor {
    config: SlurmConfig,
    dir: PathBuf,
    files: JobFiles,
    program: PathBuf,
    /// Every job name of this tune directory starts with it.
    prefix: String,
    next_submission: u64,
    tasks: BTreeMap<u64, Task>,
    cancelled: bool,
    /// Since when `squeue` has been failing, if it is.
    unanswered_since: Option<Instant>,
    /// Whether the directory held submissions of an earlier driver.
    inherited: bool,
    /// Ctrl-C: back-off waits end when it is set.
    interrupt: CancelFlag,
    /// The queue as last seen, for the progress line.
    status: Option<String>,
    /// The status `wait` last returned with (it returns early when the status changes).
    reported: Option<String>,
    /// Consecutive looks at the queue that found a task pending for a reason that never
    /// clears by itself.
    stuck_polls: u32,
}

/// Every array job this process submitted: a second Ctrl-C, which exits at once, still
/// cancels them ([`cancel_all_submitted`]).
static SUBMITTED: Mutex<BTreeSet<String>> = Mutex::new(BTreeSet::new());

/// Cancels every array job this process submitted (`scancel`, within 10 s): for an exit that
/// cannot wait for the driver's own cancellation (a second Ctrl-C). Jobs already ended are
/// not affected.
pub fn cancel_all_submitted() {
    let ids: Vec<String> = SUBMITTED
        .lock()
        .map(|s| s.iter().cloned().collect())
        .unwrap_or_default();
    if !ids.is_empty() {
        let _ = Command::new("scancel", ids).output_within(Duration::from_secs(10));
    }
}

/// Sleeps `wait`, or less once `interrupt` is set; returns whether it was.
fn sleep_unless(interrupt: &CancelFlag, wait: Duration) -> bool {
    let until = Instant::now() + wait;
    while Instant::now() < until {
        if interrupt.is_cancelled() {
            return true;
        }
        std::thread::sleep(Duration::from_millis(50).min(until - Instant::now()));
    }
    interrupt.is_cancelled()
}

/// How many consecutive looks at the queue a never-clearing pending reason must show before
/// the tune stops on it (a reason can be stale for one look while Slurm re-evaluates).
const STUCK_POLLS: u32 = 3;

/// How long the controller may fail to answer `squeue` or `sbatch` before the tune stops.
const SCHEDULER_PATIENCE: Duration = Duration::from_secs(600);

/// `sbatch args`, tried again (after 5, 10, 20, … s, within [`SCHEDULER_PATIENCE`]) while the
/// controller does not answer; a refusal for any other reason is returned at once. A timeout
/// can follow an accepted job, so after one the job is looked up by its `name` (asking until
/// the controller answers): found, its id is the answer, never a second submission.
fn sbatch(args: Vec<String>, name: &str, interrupt: &CancelFlag) -> Result<String, ExecutorError> {
    let start = Instant::now();
    let mut wait = Duration::from_secs(5);
    // Ctrl-C while the controller does not answer: a job it may have accepted is cancelled by
    // its name, and the submission fails (the tune stops, resumable).
    let interrupted = |command: String| {
        let _ = Command::new("scancel", [format!("--name={name}")]).output();
        ExecutorError::Command {
            command,
            message: "interrupted while the controller did not answer (any job it accepted \
                      under this name was cancelled)"
                .into(),
        }
    };
    loop {
        match Command::new("sbatch", args.iter().cloned()).output() {
            Ok(out) => return Ok(out),
            Err(ExecutorError::Command { command, message }) => {
                let transient = [
                    "timed out",
                    "Socket timed out",
                    "Unable to contact",
                    "try again",
                ]
                .iter()
                .any(|m| message.contains(m));
                if !transient {
                    return Err(ExecutorError::Command { command, message });
                }
                // An accepted job is listed at once; ask until the controller answers.
                loop {
                    match job_named(name) {
                        Ok(Some(id)) => return Ok(id),
                        Ok(None) => break,
                        Err(e) if start.elapsed() + wait > SCHEDULER_PATIENCE => return Err(e),
                        Err(_) => {
                            if sleep_unless(interrupt, wait) {
                                return Err(interrupted(command));
                            }
                            wait *= 2;
                        }
                    }
                }
                if start.elapsed() + wait > SCHEDULER_PATIENCE {
                    return Err(ExecutorError::Command { command, message });
                }
                if sleep_unless(interrupt, wait) {
                    return Err(interrupted(command));
                }
                wait *= 2;
            }
            Err(e) => return Err(e),
        }
    }
}

fn io_err(context: String) -> impl FnOnce(std::io::Error) -> ExecutorError {
    move |source| ExecutorError::Io { context, source }
}

/// Seconds since the Unix epoch.
fn unix_now() -> f64 {
    std::time::SystemTime::now()
        .duration_since(std::time::UNIX_EPOCH)
        .map_or(0.0, |d| d.as_secs_f64())
}

/// A line of `slurm/submissions.jsonl`: what was submitted when (for following a tune and
/// measuring the scheduler's overhead).
#[derive(Debug, Serialize)]
struct SubmissionLog {
    number: u64,
    array_job: String,
    indices: Vec<u64>,
    attempts: Vec<u32>,
    /// Unix seconds when the executor got the jobs (just after the optimizer's ask).
    handed_at: f64,
    /// How long `sbatch` took.
    sbatch_s: f64,
}

impl SubmissionLog {
    const FILE: &'static str = "submissions.jsonl";
}

fn append_line(path: &Path, value: &impl Serialize) -> std::io::Result<()> {
    let mut f = gadrl_core::open_jsonl_append(path)?;
    gadrl_core::append_jsonl(&mut f, value)
}

/// FNV-1a: a stable short tag of the tune directory's path and the tune's identity for job
/// names.
fn path_tag(path: &Path, identity: &str) -> u32 {
    let mut h: u64 = 0xcbf2_9ce4_8422_2325;
    let bytes = path.as_os_str().as_encoded_bytes().iter();
    for b in bytes.chain(b"\0").chain(identity.as_bytes()) {
        h ^= u64::from(*b);
        h = h.wrapping_mul(0x0100_0000_01b3);
    }
    (h ^ (h >> 32)) as u32
}

impl SlurmExecutor {
    /// An executor for the tune in `context.dir` (which must exist, on a filesystem the nodes
    /// share).
    pub fn new(config: SlurmConfig, context: &ExecutorContext) -> Result<Self, ExecutorError> {
        let dir = context.dir.canonicalize().map_err(io_err(format!(
            "resolving the tune directory {}",
            context.dir.display()
        )))?;
        let name: String = context
            .name
            .chars()
            .map(|c| {
                if c.is_ascii_alphanumeric() || c == '-' {
                    c
                } else {
                    '_'
                }
            })
            .take(40)
            .collect();
        // The tag covers the directory and the tune's identity: an earlier tune's tasks in
        // the same directory are not this one's.
        let prefix = format!("gadrl-{name}-{:08x}-s", path_tag(&dir, &context.identity));
        let next_submission = Submission::next_number(&dir)
            .map_err(io_err(format!("reading {}", slurm_dir(&dir).display())))?;
        Ok(Self {
            config,
            files: JobFiles::new(&dir, &context.identity),
            dir,
            program: context.program.clone(),
            prefix,
            next_submission,
            tasks: BTreeMap::new(),
            cancelled: false,
            unanswered_since: None,
            inherited: next_submission > 0,
            interrupt: context.cancel.clone(),
            status: None,
            reported: None,
            stuck_polls: 0,
        })
    }

    /// Submits `jobs` (each with its attempt number) as one job array.
    fn submit_array(&mut self, jobs: Vec<(Job, u32)>) -> Result<(), ExecutorError> {
        if jobs.is_empty() {
            return Ok(());
        }
        let handed_at = unix_now();
        for (job, _) in &jobs {
            self.files.write_pending(job).map_err(io_err(format!(
                "writing the job of #{}",
                job.candidate.index
            )))?;
        }
        let submission = Submission {
            number: self.next_submission,
            indices: jobs.iter().map(|(j, _)| j.candidate.index).collect(),
        };
        self.next_submission += 1;
        submission
            .write(&self.program, &self.dir)
            .map_err(io_err(format!("writing submission {}", submission.number)))?;
        let c = &self.config;
        let mut args = vec![
            "--parsable".to_string(),
            format!("--job-name={}{}", self.prefix, submission.number),
            format!("--array=0-{}%{}", jobs.len() - 1, c.max_parallel),
            format!("--cpus-per-task={}", c.cpus_per_task),
            // `%%` is sbatch's literal `%`: a `%` in the path must not be expanded.
            format!(
                "--output={}/%A_%a.out",
                slurm_dir(&self.dir)
                    .display()
                    .to_string()
                    .replace('%', "%%")
            ),
        ];
        if let Some(p) = &c.partition {
            args.push(format!("--partition={p}"));
        }
        if let Some(t) = &c.time {
            args.push(format!("--time={t}"));
        }
        args.extend(c.sbatch_args.iter().cloned());
        args.push(submission.script_path(&self.dir).display().to_string());
        let sbatch_at = unix_now();
        let name = format!("{}{}", self.prefix, submission.number);
        let out = sbatch(args, &name, &self.interrupt)?;
        let sbatch_s = unix_now() - sbatch_at;
        let array = out.trim().split(';').next().unwrap_or_default().to_string();
        if array.is_empty() || !array.chars().all(|ch| ch.is_ascii_digit()) {
            return Err(ExecutorError::Command {
                command: "sbatch --parsable".into(),
                message: format!("expected a job id, got {out:?}"),
            });
        }
        if let Ok(mut submitted) = SUBMITTED.lock() {
            submitted.insert(array.clone());
        }
        let logged = SubmissionLog {
            number: submission.number,
            array_job: array.clone(),
            indices: submission.indices.clone(),
            attempts: jobs.iter().map(|(_, a)| *a).collect(),
            handed_at,
            sbatch_s,
        };
        append_line(&slurm_dir(&self.dir).join(SubmissionLog::FILE), &logged)
            .map_err(io_err(format!("writing {}", SubmissionLog::FILE)))?;
        for (k, (job, attempt)) in jobs.into_iter().enumerate() {
            self.tasks.insert(
                job.candidate.index,
                Task {
                    job,
                    id: Some(format!("{array}_{k}")),
                    attempt,
                    ended_since: None,
                },
            );
        }
        Ok(())
    }

    /// This tune's queued tasks, asking again every `poll_s` while the controller does not
    /// answer (within [`SCHEDULER_PATIENCE`]).
    fn queued_patiently(&self) -> Result<Vec<QueuedTask>, ExecutorError> {
        let start = Instant::now();
        loop {
            match queued_tasks(&self.prefix) {
                Ok(tasks) => return Ok(tasks),
                Err(e) if start.elapsed() > SCHEDULER_PATIENCE => return Err(e),
                Err(e) => {
                    if sleep_unless(&self.interrupt, Duration::from_secs_f64(self.config.poll_s)) {
                        return Err(e);
                    }
                }
            }
        }
    }

    /// The candidate index a queued task of this tune evaluates.
    fn index_of(&self, task: &QueuedTask) -> Option<u64> {
        let number = task.name.strip_prefix(&self.prefix)?.parse().ok()?;
        let submission = Submission::read(&self.dir, number).ok()?;
        submission.indices.get(task.task as usize).copied()
    }

    /// Reads the queue for the progress line — how many run, how many wait and why — and stops
    /// the tune (cancelling its tasks) when one has waited [`STUCK_POLLS`] looks in a row for
    /// a reason that never clears by itself (`time` above the partition's limit, a hold, a
    /// QOS limit): waiting would be for ever.
    fn look_at_queue(&mut self, tasks: &[QueuedTask]) -> Result<(), ExecutorError> {
        let mut running = 0;
        let mut pending: BTreeMap<&str, usize> = BTreeMap::new();
        let mut stuck = None;
        for t in tasks {
            if t.state == "PENDING" {
                *pending.entry(t.reason.as_str()).or_default() += 1;
                if let Some(hint) = never_clears(&t.reason) {
                    stuck.get_or_insert((format!("{}_{}", t.array_job, t.task), t, hint));
                }
            } else {
                running += 1;
            }
        }
        let waiting: usize = pending.values().sum();
        let reasons: Vec<String> = pending.iter().map(|(r, n)| format!("{r} {n}")).collect();
        self.status = Some(if waiting == 0 {
            format!("slurm: {running} running")
        } else {
            format!(
                "slurm: {running} running, {waiting} pending ({})",
                reasons.join(", ")
            )
        });
        let Some((id, task, hint)) = stuck else {
            self.stuck_polls = 0;
            return Ok(());
        };
        self.stuck_polls += 1;
        if self.stuck_polls < STUCK_POLLS {
            return Ok(());
        }
        let reason = task.reason.clone();
        let _ = self.cancel();
        Err(ExecutorError::Command {
            command: "squeue".into(),
            message: format!(
                "slurm job {id} is pending for a reason that does not clear by itself: \
                 {reason} ({hint}); this tune's tasks were cancelled — fix the executor's \
                 config and resume"
            ),
        })
    }

    /// The last non-empty line a task printed, for a failure's reason.
    fn last_output(&self, id: &str) -> Option<String> {
        let text = std::fs::read_to_string(slurm_dir(&self.dir).join(format!("{id}.out"))).ok()?;
        let line = text.lines().rev().find(|l| !l.trim().is_empty())?;
        Some(line.trim().chars().take(300).collect())
    }

    /// One look at the records and the queue: what finished, and retries submitted.
    ///
    /// A task ends only by its record, or by a terminal state Slurm reports for it
    /// (`scontrol`, else `sacct`): absence from `squeue` alone proves nothing (the user's
    /// filters, another cluster, a slow controller). A task that completed waits `grace_s`
    /// for its record to show on the shared filesystem; one Slurm knows nothing of waits
    /// [`SCHEDULER_PATIENCE`]. Before a retry the old attempt is cancelled, so two never run.
    fn poll(&mut self) -> Result<Vec<Finished>, ExecutorError> {
        // The queue first: a task writes its record before it leaves the queue. A controller
        // that does not answer (busy, restarting) is asked again at the next poll; only a
        // silence longer than SCHEDULER_PATIENCE stops the tune.
        let alive: Option<BTreeSet<String>> = match queued_tasks(&self.prefix) {
            Ok(tasks) => {
                self.unanswered_since = None;
                self.look_at_queue(&tasks)?;
                Some(
                    tasks
                        .into_iter()
                        .map(|t| format!("{}_{}", t.array_job, t.task))
                        .collect(),
                )
            }
            Err(e) => {
                let since = *self.unanswered_since.get_or_insert_with(Instant::now);
                if since.elapsed() > SCHEDULER_PATIENCE {
                    return Err(e);
                }
                None
            }
        };
        let listed = self.files.recorded().map_err(io_err(format!(
            "listing {}",
            self.dir.join(JobFiles::RECORDS).display()
        )))?;
        let mut done = Vec::new();
        let mut retry = Vec::new();
        let grace = Duration::from_secs_f64(self.config.grace_s);
        let indices: Vec<u64> = self.tasks.keys().copied().collect();
        for index in indices {
            let record = if listed.contains(&index) {
                self.files
                    .read_record(index)
                    .map_err(io_err(format!("reading the record of #{index}")))?
            } else {
                None
            };
            if let Some(record) = record {
                self.tasks.remove(&index);
                done.push(Finished {
                    index,
                    result: JobResult::Done(record),
                });
                continue;
            }
            let Some(alive) = &alive else {
                continue;
            };
            let Some(task) = self.tasks.get_mut(&index) else {
                continue;
            };
            let id = task.id.clone().unwrap_or_default();
            if alive.contains(&id) {
                task.ended_since = None;
                continue;
            }
            let (description, patience) = match job_state(&id) {
                JobState::Alive(_) => {
                    task.ended_since = None;
                    continue;
                }
                JobState::Ended {
                    succeeded: true,
                    description,
                    ..
                } => (
                    format!("{description}, but its record did not appear within grace_s"),
                    grace,
                ),
                JobState::Ended { description, .. } => (description, grace),
                JobState::Unknown => (
                    "ended without writing a record (Slurm no longer knows the job)".to_string(),
                    SCHEDULER_PATIENCE.max(grace),
                ),
            };
            if task.ended_since.get_or_insert_with(Instant::now).elapsed() < patience {
                continue;
            }
            let Some(task) = self.tasks.remove(&index) else {
                continue;
            };
            let mut reason = format!("slurm job {id}: {description}");
            if let Some(line) = self.last_output(&id) {
                reason.push_str(&format!("; its last output: {line}"));
            }
            if task.attempt < self.config.retries {
                // Whatever Slurm said, the old attempt must not run beside the new one.
                let _ = Command::new("scancel", [id.as_str()]).output();
                retry.push((task.job, task.attempt + 1));
            } else {
                let tries = task.attempt + 1;
                done.push(Finished {
                    index,
                    result: JobResult::Lost(format!(
                        "{reason} (after {tries} attempt{})",
                        if tries == 1 { "" } else { "s" }
                    )),
                });
            }
        }
        self.submit_array(retry)?;
        Ok(done)
    }
}

impl Executor for SlurmExecutor {
    fn slots(&self) -> usize {
        self.config.max_parallel as usize
    }

    fn submit(&mut self, jobs: &[Job]) -> Result<(), ExecutorError> {
        self.submit_array(jobs.iter().map(|j| (j.clone(), 0)).collect())
    }

    fn wait(&mut self, cancel: &CancelFlag) -> Result<Vec<Finished>, ExecutorError> {
        if self.cancelled {
            // After scancel: records that made it are kept, the rest did not run.
            let tasks = std::mem::take(&mut self.tasks);
            let mut done = Vec::new();
            for (index, _) in tasks {
                let result = match self.files.read_record(index) {
                    Ok(Some(record)) => JobResult::Done(record),
                    _ => JobResult::NotRun,
                };
                done.push(Finished { index, result });
            }
            return Ok(done);
        }
        loop {
            let done = self.poll()?;
            // A changed queue (a task started, a new pending reason) returns too, so that the
            // driver shows it.
            let changed = self.status != self.reported;
            if !done.is_empty() || self.tasks.is_empty() || changed {
                self.reported = self.status.clone();
                return Ok(done);
            }
            let until = Instant::now() + Duration::from_secs_f64(self.config.poll_s);
            while Instant::now() < until {
                if cancel.is_cancelled() {
                    return Ok(Vec::new());
                }
                std::thread::sleep(Duration::from_millis(50).min(until - Instant::now()));
            }
        }
    }

    fn outstanding(&self) -> usize {
        self.tasks.len()
    }

    fn cancel(&mut self) -> Result<(), ExecutorError> {
        self.cancelled = true;
        let ids: Vec<String> = self.tasks.values().filter_map(|t| t.id.clone()).collect();
        if ids.is_empty() {
            return Ok(());
        }
        Command::new("scancel", ids).output().map(|_| ())
    }

    fn status(&self) -> Option<String> {
        self.status.clone()
    }

    fn handles(&self) -> Vec<JobHandle> {
        self.tasks
            .iter()
            .filter_map(|(index, t)| {
                t.id.as_ref().map(|id| JobHandle {
                    index: *index,
                    job: id.clone(),
                    attempt: t.attempt,
                })
            })
            .collect()
    }

    fn reattach(&mut self, jobs: &[Job], handles: &[JobHandle]) -> Result<Vec<u64>, ExecutorError> {
        // Only a directory with earlier submissions can have tasks to take over.
        let queued = if self.inherited {
            self.queued_patiently()?
        } else {
            Vec::new()
        };
        let mut taken = Vec::new();
        for job in jobs {
            let index = job.candidate.index;
            let attempt = handles
                .iter()
                .find(|h| h.index == index)
                .map_or(0, |h| h.attempt);
            let recorded = self
                .files
                .read_record(index)
                .map_err(io_err(format!("reading the record of #{index}")))?
                .is_some();
            // A task still queued or running for this candidate, described as asked now.
            let same_job = self.files.read_pending(index).ok().as_ref() == Some(job);
            let running = queued
                .iter()
                .find(|t| same_job && self.index_of(t) == Some(index))
                .map(|t| format!("{}_{}", t.array_job, t.task));
            if recorded || running.is_some() {
                self.tasks.insert(
                    index,
                    Task {
                        job: job.clone(),
                        id: running,
                        attempt,
                        ended_since: None,
                    },
                );
                taken.push(index);
            }
        }
        Ok(taken)
    }
}
