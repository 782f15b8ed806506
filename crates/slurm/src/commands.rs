//! The Slurm commands the executor runs, and what it reads from their output.

use std::ffi::OsString;
use std::fs::File;
use std::io::Read;
use std::os::fd::{AsRawFd, OwnedFd};
use std::os::unix::process::CommandExt;
use std::process::{Child, Command as Process, ExitStatus, Stdio};
use std::time::{Duration, Instant};

use gadrl_core::ExecutorError;

/// Whether `program` is an executable on `PATH`.
pub fn on_path(program: &str) -> bool {
    std::env::var_os("PATH").is_some_and(|paths| {
        std::env::split_paths(&paths).any(|dir| {
            let p = dir.join(program);
            p.is_file()
        })
    })
}

/// One command line.
pub struct Command {
    program: String,
    args: Vec<OsString>,
}

impl Command {
    /// `program args…`.
    pub fn new<I, S>(program: &str, args: I) -> Self
    where
        I: IntoIterator<Item = S>,
        S: Into<OsString>,
    {
        Self {
            program: program.to_string(),
            args: args.into_iter().map(Into::into).collect(),
        }
    }

    fn line(&self) -> String {
        let mut line = self.program.clone();
        for a in &self.args {
            line.push(' ');
            line.push_str(&a.to_string_lossy());
        }
        line
    }

    /// Runs it with [`COMMAND_TIMEOUT`]; its stdout, or an error with its stderr when it
    /// fails. The user's `SQUEUE_*`, `SBATCH_*` and `SLURM_CLUSTERS` settings are cleared:
    /// they would filter what `squeue` lists, or send a job to another cluster than the one
    /// the driver follows.
    pub fn output(&self) -> Result<String, ExecutorError> {
        self.output_within(COMMAND_TIMEOUT)
    }

    /// [`Command::output`] with another time limit, a hard bound on the call: the command
    /// runs in a process group of its own, killed whole (`SIGKILL`) once the limit passes;
    /// its pipes are read without blocking, so a process it left behind holding them (a
    /// site's wrapper starting something in the background) delays nothing; and the killed
    /// command is waited for only [`KILL_GRACE`] (a process stuck in uninterruptible I/O is
    /// left behind and the call reports it).
    pub fn output_within(&self, limit: Duration) -> Result<String, ExecutorError> {
        let fail = |message: String| ExecutorError::Command {
            command: self.line(),
            message,
        };
        let mut running = self.start(limit).map_err(fail)?;
        let status = running.wait(limit).map_err(fail)?;
        if !status.success() {
            return Err(fail(format!(
                "{status}: {}",
                String::from_utf8_lossy(&running.err.bytes).trim()
            )));
        }
        Ok(String::from_utf8_lossy(&running.out.bytes).into_owned())
    }

    /// Starts it in a process group of its own, without the user's `SQUEUE_*`, `SBATCH_*`
    /// and `SLURM_CLUSTERS`, its output pipes made non-blocking; its deadline is `limit` from
    /// just before the spawn. The error is the reason for [`Command::output_within`]'s.
    fn start(&self, limit: Duration) -> Result<Running, String> {
        let mut process = self.process();
        process
            .stdin(Stdio::null())
            .stdout(Stdio::piped())
            .stderr(Stdio::piped())
            .process_group(0);
        for (key, _) in std::env::vars_os() {
            let k = key.to_string_lossy();
            if k.starts_with("SQUEUE_") || k.starts_with("SBATCH_") || k == "SLURM_CLUSTERS" {
                process.env_remove(&key);
            }
        }
        let deadline = Instant::now() + limit;
        let mut child = process
            .spawn()
            .map_err(|e| format!("could not run it: {e}"))?;
        // Its own group: the group's id is its pid.
        let group = i32::try_from(child.id()).unwrap_or(0);
        let pipes = Pipe::new(child.stdout.take().map(OwnedFd::from))
            .and_then(|out| Ok((out, Pipe::new(child.stderr.take().map(OwnedFd::from))?)));
        match pipes {
            Ok((out, err)) => Ok(Running {
                child,
                group,
                out,
                err,
                deadline,
            }),
            Err(e) => {
                kill_group(group);
                let _ = reap(&mut child, KILL_GRACE);
                Err(format!("reading its output: {e}"))
            }
        }
    }

    /// The process to run: `program args…`; in this crate's tests, the fake of `program` when
    /// the thread set fakes ([`FAKE_BIN`]), run with `sh` (a script just written cannot be
    /// executed while another thread's fork holds it open for writing).
    fn process(&self) -> Process {
        #[cfg(test)]
        if let Some(dir) = FAKE_BIN.with(|b| b.borrow().clone()) {
            let mut process = Process::new("sh");
            process.arg(dir.join(&self.program)).args(&self.args);
            return process;
        }
        let mut process = Process::new(&self.program);
        process.args(&self.args);
        process
    }
}

#[cfg(test)]
thread_local! {
    /// In this crate's tests: the directory of fake Slurm commands this thread runs instead
    /// of the real ones.
    pub(crate) static FAKE_BIN: std::cell::RefCell<Option<std::path::PathBuf>> =
        const { std::cell::RefCell::new(None) };
}

/// How long a command that exited may keep its pipes open (held by a process it left
/// behind) before what it left is killed.
const EXIT_LINGER: Duration = Duration::from_secs(1);

/// How long a killed command is waited for before it is left behind.
pub const KILL_GRACE: Duration = Duration::from_secs(5);

/// The longest wait between two looks at a running command.
const POLL_STEP: Duration = Duration::from_millis(10);

/// A command [`Command::start`]ed: its process group, its output so far and its deadline.
struct Running {
    child: Child,
    /// The command's process group (its pid).
    group: i32,
    out: Pipe,
    err: Pipe,
    deadline: Instant,
}

impl Running {
    /// Reads its pipes until it exited and they closed: its exit status, all it wrote in
    /// `out` and `err`. Once it exited, a process it left holding the pipes gets
    /// [`EXIT_LINGER`] and is then killed; past the deadline (`limit` after the start) the
    /// group is killed and the error says so.
    fn wait(&mut self, limit: Duration) -> Result<ExitStatus, String> {
        let deadline = self.deadline;
        let mut exited: Option<(ExitStatus, Instant)> = None;
        loop {
            self.out.drain();
            self.err.drain();
            if exited.is_none() {
                match self.child.try_wait() {
                    Ok(Some(status)) => exited = Some((status, Instant::now())),
                    Ok(None) => {}
                    Err(e) => {
                        kill_group(self.group);
                        let _ = reap(&mut self.child, KILL_GRACE);
                        return Err(format!("waiting for it: {e}"));
                    }
                }
            }
            let now = Instant::now();
            match exited {
                Some((status, _)) if self.out.is_closed() && self.err.is_closed() => {
                    return Ok(status)
                }
                // It exited, but a process it started still holds its output open: all it
                // wrote itself is in the pipes (read below); what it left behind is killed.
                Some((status, at)) if now >= deadline.min(at + EXIT_LINGER) => {
                    kill_group(self.group);
                    self.out.drain();
                    self.err.drain();
                    return Ok(status);
                }
                None if now >= deadline => {
                    kill_group(self.group);
                    let gone = reap(&mut self.child, KILL_GRACE);
                    return Err(timed_out(limit, gone));
                }
                _ => {}
            }
            let until = match exited {
                Some((_, at)) => deadline.min(at + EXIT_LINGER),
                None => deadline,
            };
            wait_readable(
                &[&self.out, &self.err],
                POLL_STEP.min(until.saturating_duration_since(now)),
            );
        }
    }
}

/// The reason of a command killed at its time `limit`; `gone`: whether it then exited
/// within [`KILL_GRACE`].
fn timed_out(limit: Duration, gone: bool) -> String {
    format!(
        "timed out after {:.1} s (its process group was killed{})",
        limit.as_secs_f64(),
        if gone {
            String::new()
        } else {
            format!(
                "; it had not exited {} s later — stuck in uninterruptible I/O? \
                 — and was left behind",
                KILL_GRACE.as_secs()
            )
        }
    )
}

/// Kills process group `group` (`SIGKILL`); a no-op for an id that cannot be a child's.
fn kill_group(group: i32) {
    if group > 1 {
        // SAFETY: kill(2) takes no pointer. A negative id names the command's own process
        // group: its leader is not reaped yet (a timeout), or was reaped at most a moment ago
        // (EXIT_LINGER) with members left holding its pipes, which keep the id; and pids are
        // handed out cyclically, so the id does not name another group in that moment.
        unsafe {
            libc::kill(-group, libc::SIGKILL);
        }
    }
}

/// Waits up to `grace` for a killed child to exit; whether it did.
fn reap(child: &mut Child, grace: Duration) -> bool {
    let until = Instant::now() + grace;
    loop {
        match child.try_wait() {
            Ok(Some(_)) => return true,
            Ok(None) if Instant::now() < until => std::thread::sleep(POLL_STEP),
            _ => return false,
        }
    }
}

/// One of a command's output pipes, read without blocking.
struct Pipe {
    /// `None` once it reached its end (or failed).
    file: Option<File>,
    bytes: Vec<u8>,
}

impl Pipe {
    fn new(fd: Option<OwnedFd>) -> std::io::Result<Self> {
        let file = match fd {
            Some(fd) => {
                // SAFETY: fcntl(2) on a descriptor this process owns, no pointers.
                let flags = unsafe { libc::fcntl(fd.as_raw_fd(), libc::F_GETFL) };
                if flags < 0
                    || unsafe {
                        libc::fcntl(fd.as_raw_fd(), libc::F_SETFL, flags | libc::O_NONBLOCK)
                    } < 0
                {
                    return Err(std::io::Error::last_os_error());
                }
                Some(File::from(fd))
            }
            None => None,
        };
        Ok(Self {
            file,
            bytes: Vec::new(),
        })
    }

    fn is_closed(&self) -> bool {
        self.file.is_none()
    }

    /// Reads all it holds now.
    fn drain(&mut self) {
        let Some(file) = self.file.as_mut() else {
            return;
        };
        let mut buf = [0u8; 8192];
        loop {
            match file.read(&mut buf) {
                Ok(0) => break,
                Ok(n) => self.bytes.extend_from_slice(&buf[..n]),
                Err(e) if e.kind() == std::io::ErrorKind::Interrupted => {}
                Err(e) if e.kind() == std::io::ErrorKind::WouldBlock => return,
                Err(_) => break,
            }
        }
        self.file = None;
    }
}

/// Waits until one of `pipes` has something to read or is closed, at most `wait`.
fn wait_readable(pipes: &[&Pipe], wait: Duration) {
    let mut fds: Vec<libc::pollfd> = pipes
        .iter()
        .filter_map(|p| p.file.as_ref())
        .map(|f| libc::pollfd {
            fd: f.as_raw_fd(),
            events: libc::POLLIN,
            revents: 0,
        })
        .collect();
    let ms = i32::try_from(wait.as_millis()).unwrap_or(i32::MAX).max(1);
    if fds.is_empty() {
        std::thread::sleep(wait);
        return;
    }
    // SAFETY: `fds` is a live array of `fds.len()` pollfd structs for the call's duration.
    unsafe {
        libc::poll(fds.as_mut_ptr(), fds.len() as libc::nfds_t, ms);
    }
}

/// How long one Slurm command may take before it is killed and counts as unanswered.
pub const COMMAND_TIMEOUT: Duration = Duration::from_secs(60);

/// One array task as `squeue` lists it.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct QueuedTask {
    /// The array's job id.
    pub array_job: String,
    /// The task's index in the array.
    pub task: u32,
    /// The job's name.
    pub name: String,
    /// PENDING, RUNNING, COMPLETING, …
    pub state: String,
    /// Why it waits (`Resources`, `Priority`, `PartitionTimeLimit`, …; `None` when running).
    pub reason: String,
}

/// The format [`parse_squeue`] reads: array job id, array task id, name, state, reason.
pub const SQUEUE_FORMAT: &str = "%F|%K|%j|%T|%r";

/// Pending reasons that do not clear by themselves: the job asks for more than its
/// partition, QOS or account allows, or is held. Each with what to do about it. (A spent
/// budget of TRES-minutes is a family of reasons: see [`never_clears`].)
pub const NEVER_CLEARS: [(&str, &str); 19] = [
    (
        "PartitionTimeLimit",
        "`time` is above the partition's limit",
    ),
    (
        "PartitionNodeLimit",
        "it asks for more nodes than the partition allows",
    ),
    (
        "PartitionConfig",
        "the partition cannot run it (its configuration)",
    ),
    (
        "QOSMaxWallDurationPerJobLimit",
        "`time` is above the QOS's limit",
    ),
    (
        "AssocMaxWallDurationPerJobLimit",
        "`time` is above the account's limit",
    ),
    (
        "QOSMaxCpuPerJobLimit",
        "`cpus_per_task` is above the QOS's limit",
    ),
    (
        "AssocMaxCpuPerJobLimit",
        "`cpus_per_task` is above the account's limit",
    ),
    (
        "QOSMaxCpuMinutesPerJobLimit",
        "`cpus_per_task` × `time` is above the QOS's limit",
    ),
    (
        "AssocMaxCpuMinutesPerJobLimit",
        "`cpus_per_task` × `time` is above the account's limit",
    ),
    (
        "QOSMaxMemoryPerJob",
        "the memory asked is above the QOS's limit",
    ),
    ("InvalidQOS", "the QOS asked for is not valid"),
    ("InvalidAccount", "the account asked for is not valid"),
    ("AccountNotAllowed", "the account may not use the partition"),
    ("BadConstraints", "its constraints cannot be met"),
    ("JobHeldUser", "it is held (scontrol release it, or cancel)"),
    ("JobHeldAdmin", "an administrator holds it"),
    (
        "launch failed requeued held",
        "Slurm could not launch it and holds it (scontrol release it once its node works, \
         or cancel)",
    ),
    (
        "JobHoldMaxRequeue",
        "it was requeued too many times and is held",
    ),
    (
        "DependencyNeverSatisfied",
        "a job it depends on ended in a way that can never satisfy the dependency",
    ),
];

/// What to do about a pending `reason` that never clears by itself, if it is one: those of
/// [`NEVER_CLEARS`], and a spent budget of TRES-minutes (`GrpTRESMins`: `AssocGrpCPUMinutesLimit`,
/// `AssocGrpGRESMinutes`, `AssocGrpBillingMinutes`, … and their `QOSGrp` twins), which only
/// an administrator (or usage decaying over days) clears. The `…RunMinutes…` limits are not
/// among them: they clear as running jobs progress.
pub fn never_clears(reason: &str) -> Option<&'static str> {
    let reason = reason.trim();
    if let Some((_, hint)) = NEVER_CLEARS.iter().find(|(r, _)| reason == *r) {
        return Some(hint);
    }
    let budget = (reason.starts_with("AssocGrp") || reason.starts_with("QOSGrp"))
        && reason.contains("Minutes")
        && !reason.contains("RunMinutes");
    budget.then_some(
        "the account's (or QOS's) budget of TRES-minutes (GrpTRESMins) is spent: ask its \
         administrator, or use another account",
    )
}

/// Job states (not PENDING) in which a job is held and waits for someone to release it:
/// never running by itself. Each with what to do about it.
pub const HELD_STATES: [(&str, &str); 3] = [
    (
        "REQUEUE_HOLD",
        "it was requeued and is held (scontrol release it, or cancel)",
    ),
    (
        "SPECIAL_EXIT",
        "it exited with the special exit code and is held (scontrol release it, or cancel)",
    ),
    (
        "RESV_DEL_HOLD",
        "its reservation was deleted and it is held (scontrol release it, or cancel)",
    ),
];

/// What to do about a job in a held `state` ([`HELD_STATES`]), if it is one.
pub fn held_state(state: &str) -> Option<&'static str> {
    HELD_STATES
        .iter()
        .find(|(s, _)| state.trim() == *s)
        .map(|(_, hint)| *hint)
}

/// Job states in which a job has started but does not run now: suspended (preemption, an
/// administrator) or stopped; it may go on by itself, so the tune waits, saying so.
pub const PAUSED_STATES: [&str; 2] = ["SUSPENDED", "STOPPED"];

/// Seconds in a Slurm time limit: `M`, `M:S`, `H:M:S`, `D-H`, `D-H:M`, `D-H:M:S`; `None` for
/// `infinite`/`UNLIMITED` or anything else.
pub fn time_limit_s(text: &str) -> Option<u64> {
    let text = text.trim();
    let (days, rest) = match text.split_once('-') {
        Some((d, r)) => (d.parse::<u64>().ok()?, r),
        None => (0, text),
    };
    let parts: Vec<u64> = rest
        .split(':')
        .map(|p| p.parse().ok())
        .collect::<Option<_>>()?;
    let (h, m, sec) = match (text.contains('-'), parts.as_slice()) {
        (false, &[m]) => (0, m, 0),
        (false, &[m, s]) => (0, m, s),
        (_, &[h, m, s]) => (h, m, s),
        (true, &[h]) => (h, 0, 0),
        (true, &[h, m]) => (h, m, 0),
        _ => return None,
    };
    Some(((days * 24 + h) * 60 + m) * 60 + sec)
}

/// The time limit of `partition` (or the default partition's), in seconds; `None` when
/// unlimited or unknown.
pub fn partition_time_limit_s(partition: Option<&str>) -> Result<Option<u64>, ExecutorError> {
    let text = Command::new("sinfo", ["--noheader", "--format=%P|%l"]).output()?;
    for line in text.lines() {
        let Some((name, limit)) = line.trim().split_once('|') else {
            continue;
        };
        let is_default = name.ends_with('*');
        let name = name.trim_end_matches('*');
        let wanted = match partition {
            Some(p) => p == name,
            None => is_default,
        };
        if wanted {
            return Ok(time_limit_s(limit));
        }
    }
    Ok(None)
}

/// Reads `squeue --noheader --array --format=SQUEUE_FORMAT`; lines of jobs that are not
/// array tasks are skipped.
pub fn parse_squeue(text: &str) -> Vec<QueuedTask> {
    text.lines()
        .filter_map(|line| {
            let mut f = line.trim().splitn(5, '|');
            let array_job = f.next()?.to_string();
            let task = f.next()?.parse().ok()?;
            let name = f.next()?.to_string();
            let state = f.next()?.to_string();
            let reason = f.next().unwrap_or("None").to_string();
            Some(QueuedTask {
                array_job,
                task,
                name,
                state,
                reason,
            })
        })
        .collect()
}

/// This user's array tasks whose job names start with `prefix`.
pub fn queued_tasks(prefix: &str) -> Result<Vec<QueuedTask>, ExecutorError> {
    let text = Command::new(
        "squeue",
        [
            "--me",
            "--noheader",
            "--array",
            &format!("--format={SQUEUE_FORMAT}"),
        ],
    )
    .output()?;
    Ok(parse_squeue(&text)
        .into_iter()
        .filter(|t| t.name.starts_with(prefix))
        .collect())
}

/// What Slurm says of a job that `squeue` does not list.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum JobState {
    /// Pending, running, completing, suspended, requeued…: `squeue` hid it (the user's
    /// filters, a slow controller), it has not ended.
    Alive(String),
    /// A terminal state, with `state (reason R, exit code E)`.
    Ended {
        /// `COMPLETED`, `FAILED`, `TIMEOUT`, …
        state: String,
        /// Whether it completed with exit code 0 (its record must then exist).
        succeeded: bool,
        /// The state, reason and exit code in words.
        description: String,
    },
    /// Neither `scontrol` nor `sacct` knows the job.
    Unknown,
}

/// Slurm's terminal job states (`man squeue`, JOB STATE CODES): only these end a task.
const TERMINAL: [&str; 10] = [
    "BOOT_FAIL",
    "CANCELLED",
    "COMPLETED",
    "DEADLINE",
    "FAILED",
    "NODE_FAIL",
    "OUT_OF_MEMORY",
    "PREEMPTED",
    "TIMEOUT",
    "REVOKED",
];

fn classify(state: &str, reason: &str, exit: &str) -> JobState {
    // sacct writes `CANCELLED by 1000`.
    let base = state.split_whitespace().next().unwrap_or_default();
    if TERMINAL.contains(&base) {
        JobState::Ended {
            state: base.to_string(),
            succeeded: base == "COMPLETED" && (exit == "0:0" || exit == "0"),
            description: format!("{state} (reason {reason}, exit code {exit})"),
        }
    } else {
        JobState::Alive(format!("{state} (reason {reason})"))
    }
}

/// The state of `job` (`<array>_<task>`) from `scontrol show job` (kept for the
/// controller's MinJobAge after the end), else `sacct` (where accounting is on).
pub fn job_state(job: &str) -> JobState {
    if let Ok(text) = Command::new("scontrol", ["show", "job", job]).output() {
        if let Some((state, reason, exit)) = parse_scontrol(&text) {
            return classify(&state, &reason, &exit);
        }
    }
    if let Ok(text) = Command::new(
        "sacct",
        [
            "--noheader",
            "--parsable2",
            "--jobs",
            job,
            "--format=State,ExitCode,Reason",
        ],
    )
    .output()
    {
        if let Some(line) = text.lines().find(|l| !l.trim().is_empty()) {
            let f: Vec<&str> = line.split('|').collect();
            if let [state, exit, reason, ..] = f[..] {
                return classify(state, reason, exit);
            }
        }
    }
    JobState::Unknown
}

/// `JobState`, `Reason` and `ExitCode` of `scontrol show job`'s output.
pub fn parse_scontrol(text: &str) -> Option<(String, String, String)> {
    let field = |key: &str| {
        text.split_whitespace()
            .find_map(|t| t.strip_prefix(key).map(str::to_string))
    };
    let state = field("JobState=")?;
    let reason = field("Reason=").unwrap_or_else(|| "None".into());
    let exit = field("ExitCode=").unwrap_or_else(|| "?".into());
    Some((state, reason, exit))
}

/// The ids of this user's jobs named `name` that the controller lists, lowest first (an
/// `sbatch` that timed out may still have been accepted, even after a retry was).
pub fn jobs_named(name: &str) -> Result<Vec<String>, ExecutorError> {
    let text = Command::new(
        "squeue",
        [
            "--me",
            "--noheader",
            &format!("--name={name}"),
            "--format=%F",
        ],
    )
    .output()?;
    let mut ids: Vec<u64> = text.lines().filter_map(|l| l.trim().parse().ok()).collect();
    ids.sort_unstable();
    ids.dedup();
    Ok(ids.into_iter().map(|id| id.to_string()).collect())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn squeue_lines_become_tasks() {
        let text = "5|2|gadrl-x-s0|PENDING|PartitionTimeLimit\n5|0|gadrl-x-s0|RUNNING|None\n\
                    9|N/A|other|RUNNING|None\n";
        let tasks = parse_squeue(text);
        assert_eq!(tasks.len(), 2);
        assert_eq!(tasks[0].array_job, "5");
        assert_eq!(tasks[0].task, 2);
        assert_eq!(tasks[0].reason, "PartitionTimeLimit");
        assert_eq!(tasks[1].state, "RUNNING");
        assert!(never_clears(&tasks[0].reason).is_some());
        assert!(never_clears("Resources").is_none() && never_clears("Priority").is_none());
    }

    /// Before, these waited for ever: matched exactly, the list lacked them.
    #[test]
    fn reasons_that_never_clear_include_held_launches_dead_dependencies_and_spent_budgets() {
        for reason in [
            "launch failed requeued held",
            "JobHoldMaxRequeue",
            "DependencyNeverSatisfied",
            "AssocGrpCPUMinutesLimit",
            "AssocGrpGRESMinutes",
            "AssocGrpBillingMinutes",
            "AssocGrpNodeMinutes",
            "QOSGrpCPUMinutesLimit",
            "AssocMaxCpuMinutesPerJobLimit",
        ] {
            assert!(never_clears(reason).is_some(), "{reason}");
        }
        // Limits that clear as jobs run or end.
        for reason in [
            "AssocGrpCPURunMinutesLimit",
            "AssocGrpGRESRunMinutes",
            "AssocGrpCpuLimit",
            "AssocGrpJobsLimit",
            "Dependency",
            "Resources",
            "JobArrayTaskLimit",
        ] {
            assert!(never_clears(reason).is_none(), "{reason}");
        }
        assert!(held_state("REQUEUE_HOLD").is_some() && held_state("SPECIAL_EXIT").is_some());
        assert!(held_state("RUNNING").is_none() && held_state("SUSPENDED").is_none());
    }

    /// Whether process `pid` is gone (or a zombie: killed, not yet reaped by its parent).
    fn gone(pid: &str) -> bool {
        match std::fs::read_to_string(format!("/proc/{pid}/stat")) {
            Err(_) => true,
            // `pid (comm) S …`: the state follows the last `)`.
            Ok(stat) => stat
                .rsplit_once(')')
                .is_some_and(|(_, rest)| rest.trim_start().starts_with('Z')),
        }
    }

    /// Runs `command` within `limit` on another thread; its result, or `None` if it has not
    /// returned after `bound` (a generous upper bound: the old code never returned).
    fn within(
        command: Command,
        limit: Duration,
        bound: Duration,
    ) -> Option<(Result<String, ExecutorError>, Duration)> {
        let (tx, rx) = std::sync::mpsc::channel();
        std::thread::spawn(move || {
            let start = Instant::now();
            let out = command.output_within(limit);
            let _ = tx.send((out, start.elapsed()));
        });
        rx.recv_timeout(bound).ok()
    }

    /// Before, the pipe readers were joined after the command exited: a process it left in
    /// the background holding stdout (a site's wrapper) made the call wait until that one
    /// ended. Now what the command wrote is read, what it left is killed.
    #[test]
    fn a_background_process_holding_stdout_does_not_hold_the_call() {
        let command = Command::new("sh", ["-c", "sleep 1000 & echo $!"]);
        let (out, took) = within(command, Duration::from_secs(2), Duration::from_secs(60))
            .expect("the call did not return");
        let pid = out.unwrap().trim().to_string();
        assert!(took < Duration::from_secs(30), "{took:?}");
        let start = Instant::now();
        while !gone(&pid) {
            assert!(
                start.elapsed() < Duration::from_secs(30),
                "sleep {pid} lives"
            );
            std::thread::sleep(Duration::from_millis(20));
        }
    }

    /// Before, a timeout killed the direct child only, and the readers' join waited for the
    /// rest of its process group (holding the pipes). Now the whole group is killed.
    #[test]
    fn a_timeout_kills_the_commands_whole_process_group() {
        let dir = tempfile::tempdir().unwrap();
        let pid_file = dir.path().join("pid");
        let script = format!("sleep 1000 & echo $! > '{}'; wait", pid_file.display());
        let command = Command::new("sh", ["-c", &script]);
        let (out, took) = within(command, Duration::from_millis(500), Duration::from_secs(60))
            .expect("the call did not return");
        assert!(took < Duration::from_secs(30), "{took:?}");
        let pid = std::fs::read_to_string(&pid_file).unwrap();
        let start = Instant::now();
        while !gone(pid.trim()) {
            assert!(
                start.elapsed() < Duration::from_secs(30),
                "sleep {pid} lives"
            );
            std::thread::sleep(Duration::from_millis(20));
        }
        let e = out.unwrap_err().to_string();
        assert!(e.contains("timed out"), "{e}");
    }

    #[test]
    fn slurm_time_limits_read_in_every_format() {
        for (text, s) in [
            ("30", Some(1_800)),
            ("30:15", Some(1_815)),
            ("01:30:00", Some(5_400)),
            ("1-00:00:00", Some(86_400)),
            ("2-12", Some(216_000)),
            ("1-01:30", Some(91_800)),
            ("infinite", None),
            ("UNLIMITED", None),
            ("1:2:3:4", None),
            ("", None),
        ] {
            assert_eq!(time_limit_s(text), s, "{text:?}");
        }
    }

    #[test]
    fn scontrol_gives_state_reason_and_exit_code() {
        let text = "JobId=6 ArrayJobId=5 ArrayTaskId=0 JobName=x\n   JobState=TIMEOUT \
                    Reason=TimeLimit Dependency=(null)\n   ExitCode=0:15\n";
        let (state, reason, exit) = parse_scontrol(text).unwrap();
        assert_eq!(
            classify(&state, &reason, &exit),
            JobState::Ended {
                state: "TIMEOUT".into(),
                succeeded: false,
                description: "TIMEOUT (reason TimeLimit, exit code 0:15)".into()
            }
        );
        assert!(parse_scontrol("nothing").is_none());
    }

    #[test]
    fn only_terminal_states_end_a_job() {
        for alive in [
            "PENDING",
            "RUNNING",
            "COMPLETING",
            "SUSPENDED",
            "REQUEUED",
            "CONFIGURING",
        ] {
            assert!(
                matches!(classify(alive, "None", "0:0"), JobState::Alive(_)),
                "{alive}"
            );
        }
        assert!(matches!(
            classify("COMPLETED", "None", "0:0"),
            JobState::Ended {
                succeeded: true,
                ..
            }
        ));
        assert!(matches!(
            classify("COMPLETED", "None", "1:0"),
            JobState::Ended {
                succeeded: false,
                ..
            }
        ));
        assert!(matches!(
            classify("CANCELLED by 1000", "None", "0:15"),
            JobState::Ended {
                succeeded: false,
                ..
            }
        ));
    }

    #[test]
    fn a_command_past_its_time_limit_is_killed_and_the_users_filters_are_cleared() {
        // Returning long before the sleep would end is the proof it was killed (a bound, not
        // a race: a loaded machine takes seconds, not a minute).
        let slow = Command::new("sleep", ["120"]);
        let start = Instant::now();
        let err = slow.output_within(Duration::from_millis(200)).unwrap_err();
        assert!(start.elapsed() < Duration::from_secs(60));
        assert!(err.to_string().contains("timed out"), "{err}");
        // SAFETY of the test: no other test of this crate reads these variables.
        std::env::set_var("SQUEUE_USERS", "someone-else");
        std::env::set_var("SLURM_CLUSTERS", "elsewhere");
        let env = Command::new("env", Vec::<String>::new()).output().unwrap();
        assert!(!env.contains("SQUEUE_USERS"), "{env}");
        assert!(!env.contains("SLURM_CLUSTERS"), "{env}");
        assert!(env.contains("PATH="));
    }
}
