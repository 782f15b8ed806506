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
    held_state, job_state, jobs_named, never_clears, queued_tasks, Command, JobState, QueuedTask,
    PAUSED_STATES,
};
use crate::program::task_program;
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
    /// The first wait before `sbatch` is tried again.
    sbatch_backoff: Duration,
    /// Job names submitted after an `sbatch` timed out, with the array followed: any other
    /// array under such a name is one the controller accepted late, cancelled when seen.
    followed: BTreeMap<String, String>,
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

/// What [`sbatch`] submitted.
#[derive(Debug, PartialEq, Eq)]
struct Submitted {
    /// The array's job id, the one the driver follows.
    array: String,
    /// Whether an `sbatch` timed out on the way: the controller may still accept that
    /// request after the one answered (it had a backlog), making a second array of the name.
    after_timeout: bool,
}

/// The job id `sbatch --parsable` printed (`id` or `id;cluster`).
fn array_id(out: &str) -> Result<String, ExecutorError> {
    let array = out.trim().split(';').next().unwrap_or_default().to_string();
    if array.is_empty() || !array.chars().all(|ch| ch.is_ascii_digit()) {
        return Err(ExecutorError::Command {
            command: "sbatch --parsable".into(),
            message: format!("expected a job id, got {out:?}"),
        });
    }
    Ok(array)
}

/// Cancels the arrays named `name` but `keep` (submitted twice: a timed-out request the
/// controller processed after all); those cancelled. A failed listing or `scancel` is left
/// to the next look at the queue ([`SlurmExecutor::followed`]).
fn cancel_duplicates(name: &str, keep: &str) -> Vec<String> {
    let others: Vec<String> = jobs_named(name)
        .unwrap_or_default()
        .into_iter()
        .filter(|id| id != keep)
        .collect();
    if !others.is_empty() {
        let _ = Command::new("scancel", others.iter()).output();
    }
    others
}

/// `sbatch args`, tried again (after `backoff`, then twice as long each time, within
/// [`SCHEDULER_PATIENCE`]) while the controller does not answer; a refusal for any other
/// reason is returned at once. A timeout can follow an accepted job, so after one the job is
/// looked up by its `name` (asking until the controller answers): found, its id is the
/// answer, never a second submission. And once a timeout happened, the arrays of that name
/// are listed after the submission and all but the one followed cancelled: a controller with
/// a backlog may process the timed-out request after the lookup found nothing.
fn sbatch(
    args: Vec<String>,
    name: &str,
    interrupt: &CancelFlag,
    backoff: Duration,
) -> Result<Submitted, ExecutorError> {
    let start = Instant::now();
    let mut wait = backoff;
    let mut after_timeout = false;
    let followed = |array: String, after_timeout: bool| -> Result<Submitted, ExecutorError> {
        if after_timeout {
            cancel_duplicates(name, &array);
        }
        Ok(Submitted {
            array,
            after_timeout,
        })
    };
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
            Ok(out) => return followed(array_id(&out)?, after_timeout),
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
                after_timeout = true;
                // An accepted job is listed at once; ask until the controller answers.
                loop {
                    match jobs_named(name) {
                        Ok(ids) if !ids.is_empty() => {
                            return followed(ids[0].clone(), after_timeout);
                        }
                        Ok(_) => break,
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

/// Whether the job described in a pending file differs from `asked` in its pruning bound
/// (`must_beat`) alone.
fn only_the_bound_differs(pending: &Job, asked: &Job) -> bool {
    let (p, a) = (&pending.candidate, &asked.candidate);
    p.must_beat != a.must_beat
        && p.index == a.index
        && p.genome == a.genome
        && p.hyperparams == a.hyperparams
        && pending.seeds == asked.seeds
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
            program: task_program(&context.program)?,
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
            sbatch_backoff: Duration::from_secs(5),
            followed: BTreeMap::new(),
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
        let Submitted {
            array,
            after_timeout,
        } = sbatch(args, &name, &self.interrupt, self.sbatch_backoff)?;
        let sbatch_s = unix_now() - sbatch_at;
        if after_timeout {
            self.followed.insert(name, array.clone());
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

    /// Reads the queue for the progress line — how many run, how many wait and why, how many
    /// are suspended or held — and stops the tune (cancelling its tasks) when one has waited
    /// [`STUCK_POLLS`] looks in a row for something that never clears by itself: a pending
    /// reason such as `time` above the partition's limit, a hold or a QOS limit, or a held
    /// state ([`crate::commands::HELD_STATES`]): waiting would be for ever.
    fn look_at_queue(&mut self, tasks: &[QueuedTask]) -> Result<(), ExecutorError> {
        let mut running = 0;
        let mut pending: BTreeMap<&str, usize> = BTreeMap::new();
        let mut held: BTreeMap<&str, usize> = BTreeMap::new();
        let mut paused: BTreeMap<&str, usize> = BTreeMap::new();
        let mut stuck = None;
        for t in tasks {
            let id = || format!("{}_{}", t.array_job, t.task);
            if t.state == "PENDING" {
                *pending.entry(t.reason.as_str()).or_default() += 1;
                if let Some(hint) = never_clears(&t.reason) {
                    stuck.get_or_insert_with(|| {
                        format!(
                            "slurm job {} is pending for a reason that does not clear by \
                             itself: {} ({hint})",
                            id(),
                            t.reason
                        )
                    });
                }
            } else if let Some(hint) = held_state(&t.state) {
                *held.entry(t.state.as_str()).or_default() += 1;
                stuck.get_or_insert_with(|| {
                    format!(
                        "slurm job {} is held in state {}, which does not clear by itself \
                         ({hint})",
                        id(),
                        t.state
                    )
                });
            } else if PAUSED_STATES.contains(&t.state.as_str()) {
                *paused.entry(t.state.as_str()).or_default() += 1;
            } else {
                running += 1;
            }
        }
        let mut status = format!("slurm: {running} running");
        for (what, counts) in [("pending", &pending), ("held", &held), ("paused", &paused)] {
            let n: usize = counts.values().sum();
            if n > 0 {
                let each: Vec<String> = counts.iter().map(|(r, n)| format!("{r} {n}")).collect();
                status.push_str(&format!(", {n} {what} ({})", each.join(", ")));
            }
        }
        self.status = Some(status);
        let Some(why) = stuck else {
            self.stuck_polls = 0;
            return Ok(());
        };
        self.stuck_polls += 1;
        if self.stuck_polls < STUCK_POLLS {
            return Ok(());
        }
        let _ = self.cancel();
        Err(ExecutorError::Command {
            command: "squeue".into(),
            message: format!(
                "{why}; this tune's tasks were cancelled — fix the executor's config (or \
                 release the job's hold) and resume"
            ),
        })
    }

    /// Cancels, and takes out of `tasks`, the arrays listed under a name in
    /// [`SlurmExecutor::followed`] that are not the one followed: a request that timed out,
    /// processed by the controller after the one the driver follows.
    fn cancel_late_duplicates(&self, tasks: &mut Vec<QueuedTask>) {
        let late: BTreeSet<String> = tasks
            .iter()
            .filter(|t| {
                self.followed
                    .get(&t.name)
                    .is_some_and(|keep| *keep != t.array_job)
            })
            .map(|t| t.array_job.clone())
            .collect();
        if late.is_empty() {
            return;
        }
        let _ = Command::new("scancel", late.iter()).output();
        tasks.retain(|t| !late.contains(&t.array_job));
    }

    /// Cancels the tasks `ids` and waits until Slurm reports each ended (within
    /// [`SCHEDULER_PATIENCE`]).
    fn cancel_and_wait(&self, ids: &[String]) -> Result<(), ExecutorError> {
        if ids.is_empty() {
            return Ok(());
        }
        Command::new("scancel", ids).output()?;
        let start = Instant::now();
        let mut left = ids.to_vec();
        loop {
            left.retain(|id| matches!(job_state(id), JobState::Alive(_)));
            if left.is_empty() {
                return Ok(());
            }
            let why = if start.elapsed() > SCHEDULER_PATIENCE {
                format!(
                    "did not end within {} s of being cancelled",
                    SCHEDULER_PATIENCE.as_secs()
                )
            } else if sleep_unless(&self.interrupt, Duration::from_secs_f64(self.config.poll_s)) {
                "were cancelled, and the wait for their end interrupted".to_string()
            } else {
                continue;
            };
            return Err(ExecutorError::Command {
                command: format!("scancel {}", ids.join(" ")),
                message: format!(
                    "tasks {} (of candidates described otherwise than this resume asks them, \
                     under another pruning bound say) {why}",
                    left.join(", ")
                ),
            });
        }
    }

    /// Moves candidate `index`'s record, if there is one, to `slurm/superseded-<index>.json`:
    /// it was made under another pruning bound than the candidate is asked with now.
    fn set_record_aside(&self, index: u64) -> Result<(), ExecutorError> {
        let from = self.files.record_path(index);
        let to = slurm_dir(&self.dir).join(format!("superseded-{index}.json"));
        match std::fs::rename(&from, &to) {
            Err(e) if e.kind() != std::io::ErrorKind::NotFound => Err(ExecutorError::Io {
                context: format!("moving {} to {}", from.display(), to.display()),
                source: e,
            }),
            _ => Ok(()),
        }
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
        // The queue first: a task writes its record before it leaves the queue.
        let alive = self.alive_tasks()?;
        let listed = self.files.recorded().map_err(io_err(format!(
            "listing {}",
            self.dir.join(JobFiles::RECORDS).display()
        )))?;
        let mut done = Vec::new();
        let mut retry = Vec::new();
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
            // Without an answer from the queue nothing is judged ended this poll.
            let Some(alive) = &alive else {
                continue;
            };
            let Some((id, description)) = self.ended_past_patience(index, alive) else {
                continue;
            };
            let Some(task) = self.tasks.remove(&index) else {
                continue;
            };
            match self.retry_or_lose(task, &id, &description) {
                Ok(again) => retry.push(again),
                Err(lost) => done.push(Finished {
                    index,
                    result: JobResult::Lost(lost),
                }),
            }
        }
        self.submit_array(retry)?;
        Ok(done)
    }

    /// The ids (`<array job>_<task>`) of this tune's tasks in the queue, with late duplicate
    /// arrays cancelled and held or stuck tasks looked at; `None` when the controller did not
    /// answer. A controller that does not answer (busy, restarting) is asked again at the
    /// next poll; only a silence longer than [`SCHEDULER_PATIENCE`] stops the tune.
    fn alive_tasks(&mut self) -> Result<Option<BTreeSet<String>>, ExecutorError> {
        match queued_tasks(&self.prefix) {
            Ok(mut tasks) => {
                self.unanswered_since = None;
                self.cancel_late_duplicates(&mut tasks);
                self.look_at_queue(&tasks)?;
                Ok(Some(
                    tasks
                        .into_iter()
                        .map(|t| format!("{}_{}", t.array_job, t.task))
                        .collect(),
                ))
            }
            Err(e) => {
                let since = *self.unanswered_since.get_or_insert_with(Instant::now);
                if since.elapsed() > SCHEDULER_PATIENCE {
                    return Err(e);
                }
                Ok(None)
            }
        }
    }

    /// Whether the task of candidate `index`, without a record and absent from the queue's
    /// `alive` ids, has been ended for longer than its patience: then its Slurm id and what
    /// Slurm says of its end. A task seen alive again starts its patience afresh.
    fn ended_past_patience(
        &mut self,
        index: u64,
        alive: &BTreeSet<String>,
    ) -> Option<(String, String)> {
        let grace = Duration::from_secs_f64(self.config.grace_s);
        let task = self.tasks.get_mut(&index)?;
        let id = task.id.clone().unwrap_or_default();
        if alive.contains(&id) {
            task.ended_since = None;
            return None;
        }
        let (description, patience) = match job_state(&id) {
            JobState::Alive(_) => {
                task.ended_since = None;
                return None;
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
            return None;
        }
        Some((id, description))
    }

    /// What becomes of a `task` that ended without a record: `Ok` with the job and its next
    /// attempt to submit again (the old attempt cancelled first), or, its retries spent,
    /// `Err` with why it is lost ([`JobResult::Lost`]'s text).
    fn retry_or_lose(&self, task: Task, id: &str, description: &str) -> Result<(Job, u32), String> {
        let mut reason = format!("slurm job {id}: {description}");
        if let Some(line) = self.last_output(id) {
            reason.push_str(&format!("; its last output: {line}"));
        }
        if task.attempt < self.config.retries {
            // Whatever Slurm said, the old attempt must not run beside the new one.
            let _ = Command::new("scancel", [id]).output();
            Ok((task.job, task.attempt + 1))
        } else {
            let tries = task.attempt + 1;
            Err(format!(
                "{reason} (after {tries} attempt{})",
                if tries == 1 { "" } else { "s" }
            ))
        }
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
        // Tasks of a candidate described otherwise than it is asked now (another pruning
        // bound) are not this candidate's: they are cancelled and waited for, so that none
        // writes its record from here on, and a record made under another bound is set aside:
        // the candidate runs again, under its bound.
        let mut stale = Vec::new();
        let mut rebound = Vec::new();
        for job in jobs {
            let index = job.candidate.index;
            let Ok(pending) = self.files.read_pending(index) else {
                continue;
            };
            if pending == *job {
                continue;
            }
            stale.extend(
                queued
                    .iter()
                    .filter(|t| self.index_of(t) == Some(index))
                    .map(|t| format!("{}_{}", t.array_job, t.task)),
            );
            if only_the_bound_differs(&pending, job) {
                rebound.push(index);
            }
        }
        self.cancel_and_wait(&stale)?;
        for index in rebound {
            self.set_record_aside(index)?;
        }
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

#[cfg(test)]
mod tests {
    use std::sync::Arc;

    use gadrl_core::{
        Candidate, EvalStatus, Evaluation, Evaluator, Hyperparams, MeanSuccess, Objective,
        ObjectiveError, Outcome,
    };

    use super::*;
    use crate::fake::FakeSlurm;

    struct Nothing;

    impl Objective for Nothing {
        fn evaluate(
            &self,
            _: &Hyperparams,
            _: u64,
            _: Option<u32>,
        ) -> Result<Outcome, ObjectiveError> {
            Ok(Outcome::Value(0.0))
        }
    }

    fn executor(dir: &Path) -> SlurmExecutor {
        let context = ExecutorContext {
            evaluator: Evaluator {
                objective: Arc::new(Nothing),
                fitness: Arc::new(MeanSuccess {}),
                max_epochs: 10,
                seeds_per_evaluation: 1,
            },
            parallel: false,
            dir: dir.to_path_buf(),
            program: PathBuf::from("/opt/gadrl/bin/gadrl"),
            name: "t".into(),
            identity: "0123456789abcdef".into(),
            cancel: CancelFlag::new(),
        };
        let config = SlurmConfig {
            poll_s: 0.1,
            ..SlurmConfig::default()
        };
        let mut executor = SlurmExecutor::new(config, &context).unwrap();
        executor.sbatch_backoff = Duration::from_millis(10);
        executor
    }

    fn job(index: u64, must_beat: Option<f64>) -> Job {
        Job {
            candidate: Candidate {
                index,
                genome: None,
                hyperparams: Hyperparams::new(),
                must_beat,
            },
            seeds: vec![1],
        }
    }

    /// `sbatch` times out on its first call, the lookup by name finds nothing, the second
    /// call is accepted as array 101; the controller has then processed the first request
    /// too, as array 100 (`$F/ids`, what `squeue --name` lists).
    fn sbatch_that_times_out_once(fake: &FakeSlurm, late_at_once: bool) {
        let ids = if late_at_once { "100\n101" } else { "101" };
        fake.script(
            "sbatch",
            &format!(
                "if [ ! -e \"$F/timed-out\" ]; then touch \"$F/timed-out\"; \
                 echo 'sbatch: error: Batch job submission failed: Socket timed out on \
                 send/recv operation' >&2; exit 1; fi\nprintf '{ids}\\n' > \"$F/ids\"\necho 101"
            ),
        );
        // `--array` lists tasks (`$F/tasks`), `--name=` job ids.
        fake.script(
            "squeue",
            "case \"$*\" in *--array*) cat \"$F/tasks\" 2>/dev/null ;; \
             *) cat \"$F/ids\" 2>/dev/null ;; esac\nexit 0",
        );
        fake.script("scancel", "echo \"$@\" >> \"$F/scancel.log\"");
    }

    /// Before, the retry after a timeout made a second array that nobody followed or
    /// cancelled; now the arrays of the name are listed after it and the others cancelled.
    #[test]
    fn an_sbatch_request_processed_after_its_retry_leaves_one_array() {
        let fake = FakeSlurm::new();
        sbatch_that_times_out_once(&fake, true);
        let dir = tempfile::tempdir().unwrap();
        let mut executor = executor(dir.path());
        executor.submit(&[job(0, None)]).unwrap();
        assert_eq!(fake.read("scancel.log"), "100\n");
        assert_eq!(executor.tasks[&0].id.as_deref(), Some("101_0"));
    }

    /// The late array shows up only after the listing that followed the submission: the
    /// next look at the queue cancels it, and does not count it.
    #[test]
    fn a_late_duplicate_array_is_cancelled_when_the_queue_shows_it() {
        let fake = FakeSlurm::new();
        sbatch_that_times_out_once(&fake, false);
        let dir = tempfile::tempdir().unwrap();
        let mut executor = executor(dir.path());
        executor.submit(&[job(0, None)]).unwrap();
        assert_eq!(fake.read("scancel.log"), "");
        let name = format!("{}0", executor.prefix);
        std::fs::write(
            fake.path("tasks"),
            format!("100|0|{name}|PENDING|Priority\n101|0|{name}|RUNNING|None\n"),
        )
        .unwrap();
        assert!(executor.poll().unwrap().is_empty());
        assert_eq!(fake.read("scancel.log"), "100\n");
        assert_eq!(executor.status.as_deref(), Some("slurm: 1 running"));
        // The name stays watched (a slow controller may list the late array again).
        assert_eq!(
            executor.followed.get(&name).map(String::as_str),
            Some("101")
        );
    }

    /// Before, a queued task of a candidate whose pending file described another bound was
    /// left running (its record, written later, taken for the new candidate's), and a record
    /// made under another bound was taken as this candidate's. Now the task is cancelled
    /// (and waited for), the record set aside, and the candidate runs again.
    #[test]
    fn resume_cancels_the_tasks_and_sets_aside_the_records_of_another_bound() {
        let fake = FakeSlurm::new();
        let dir = tempfile::tempdir().unwrap();
        let tune = dir.path().canonicalize().unwrap();
        Submission {
            number: 0,
            indices: vec![3, 4, 5],
        }
        .write(Path::new("/opt/gadrl/bin/gadrl"), &tune)
        .unwrap();
        let mut executor = executor(&tune);
        assert!(executor.inherited);
        for index in [3, 4, 5] {
            executor
                .files
                .write_pending(&job(index, Some(0.5)))
                .unwrap();
        }
        // #3 ran under must_beat 0.5; #4 and #5 still run.
        let made = Evaluation::untrained(&job(3, Some(0.5)).candidate, &[1], EvalStatus::Ok);
        executor.files.write_record(&made).unwrap();
        let name = format!("{}0", executor.prefix);
        std::fs::write(
            fake.path("tasks"),
            format!(
                "77|0|{name}|RUNNING|None\n77|1|{name}|RUNNING|None\n77|2|{name}|RUNNING|None\n"
            ),
        )
        .unwrap();
        fake.script("squeue", "[ -e \"$F/cancelled\" ] || cat \"$F/tasks\"");
        fake.script(
            "scancel",
            "echo \"$@\" >> \"$F/scancel.log\"; touch \"$F/cancelled\"",
        );
        fake.script(
            "scontrol",
            "if [ -e \"$F/cancelled\" ]; then echo 'JobState=CANCELLED Reason=None \
             ExitCode=0:15'; else echo 'JobState=RUNNING Reason=None ExitCode=0:0'; fi",
        );
        // Asked now: #3 and #5 under another bound, #4 as submitted.
        let asked = [job(3, Some(0.25)), job(4, Some(0.5)), job(5, None)];
        let taken = executor.reattach(&asked, &[]).unwrap();
        assert_eq!(taken, [4]);
        assert_eq!(executor.tasks[&4].id.as_deref(), Some("77_1"));
        assert_eq!(fake.read("scancel.log"), "77_0 77_2\n");
        assert_eq!(executor.files.read_record(3).unwrap(), None);
        assert!(slurm_dir(&tune).join("superseded-3.json").exists());
    }

    /// Before, a task held in a state other than PENDING (REQUEUE_HOLD, SPECIAL_EXIT, …)
    /// counted as running and the tune waited for ever; a suspended one counted as running.
    #[test]
    fn held_states_stop_the_tune_and_suspended_tasks_do_not_count_as_running() {
        let dir = tempfile::tempdir().unwrap();
        let mut executor = executor(dir.path());
        let task = |task, state: &str| QueuedTask {
            array_job: "9".into(),
            task,
            name: "x".into(),
            state: state.into(),
            reason: "None".into(),
        };
        let paused = [task(0, "RUNNING"), task(1, "SUSPENDED"), task(2, "STOPPED")];
        for _ in 0..2 * STUCK_POLLS {
            executor.look_at_queue(&paused).unwrap();
        }
        assert_eq!(
            executor.status.as_deref(),
            Some("slurm: 1 running, 2 paused (STOPPED 1, SUSPENDED 1)")
        );
        for state in ["REQUEUE_HOLD", "SPECIAL_EXIT", "RESV_DEL_HOLD"] {
            let held = [task(0, "RUNNING"), task(1, state)];
            for _ in 1..STUCK_POLLS {
                executor.look_at_queue(&held).unwrap();
            }
            assert_eq!(
                executor.status,
                Some(format!("slurm: 1 running, 1 held ({state} 1)"))
            );
            let e = executor.look_at_queue(&held).unwrap_err().to_string();
            assert!(
                e.contains(&format!("slurm job 9_1 is held in state {state}"))
                    && e.contains("does not clear by itself"),
                "{e}"
            );
            executor.stuck_polls = 0;
        }
    }
}
