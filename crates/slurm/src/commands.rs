//! The Slurm commands the executor runs, and what it reads from their output.

use std::ffi::OsString;
use std::io::Read;
use std::process::{Command as Process, Stdio};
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

    /// [`Command::output`] with another time limit.
    pub fn output_within(&self, limit: Duration) -> Result<String, ExecutorError> {
        let fail = |message: String| ExecutorError::Command {
            command: self.line(),
            message,
        };
        let mut process = Process::new(&self.program);
        process
            .args(&self.args)
            .stdin(Stdio::null())
            .stdout(Stdio::piped())
            .stderr(Stdio::piped());
        for (key, _) in std::env::vars_os() {
            let k = key.to_string_lossy();
            if k.starts_with("SQUEUE_") || k.starts_with("SBATCH_") || k == "SLURM_CLUSTERS" {
                process.env_remove(&key);
            }
        }
        let mut child = process
            .spawn()
            .map_err(|e| fail(format!("could not run it: {e}")))?;
        // Read both pipes while waiting, so a long output cannot block the child.
        let mut stdout = child.stdout.take();
        let mut stderr = child.stderr.take();
        let out_reader = std::thread::spawn(move || {
            let mut b = Vec::new();
            if let Some(p) = stdout.as_mut() {
                let _ = p.read_to_end(&mut b);
            }
            b
        });
        let err_reader = std::thread::spawn(move || {
            let mut b = Vec::new();
            if let Some(p) = stderr.as_mut() {
                let _ = p.read_to_end(&mut b);
            }
            b
        });
        let start = Instant::now();
        let status = loop {
            match child.try_wait() {
                Ok(Some(status)) => break status,
                Ok(None) if start.elapsed() >= limit => {
                    let _ = child.kill();
                    let _ = child.wait();
                    return Err(fail(format!(
                        "timed out after {} s (killed)",
                        limit.as_secs()
                    )));
                }
                Ok(None) => std::thread::sleep(Duration::from_millis(10)),
                Err(e) => return Err(fail(format!("waiting for it: {e}"))),
            }
        };
        let out = out_reader.join().unwrap_or_default();
        let err = err_reader.join().unwrap_or_default();
        if !status.success() {
            return Err(fail(format!(
                "{status}: {}",
                String::from_utf8_lossy(&err).trim()
            )));
        }
        Ok(String::from_utf8_lossy(&out).into_owned())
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
/// partition, QOS or account allows, or is held. Each with what to do about it.
pub const NEVER_CLEARS: [(&str, &str); 14] = [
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
        "QOSMaxMemoryPerJob",
        "the memory asked is above the QOS's limit",
    ),
    ("InvalidQOS", "the QOS asked for is not valid"),
    ("InvalidAccount", "the account asked for is not valid"),
    ("AccountNotAllowed", "the account may not use the partition"),
    ("BadConstraints", "its constraints cannot be met"),
    ("JobHeldUser", "it is held (scontrol release it, or cancel)"),
    ("JobHeldAdmin", "an administrator holds it"),
];

/// What to do about a pending `reason` that never clears by itself, if it is one.
pub fn never_clears(reason: &str) -> Option<&'static str> {
    NEVER_CLEARS
        .iter()
        .find(|(r, _)| reason.trim() == *r)
        .map(|(_, hint)| *hint)
}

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

/// The job id of this user's job named `name`, if the controller lists one (an `sbatch`
/// that timed out may still have been accepted).
pub fn job_named(name: &str) -> Result<Option<String>, ExecutorError> {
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
    Ok(text
        .lines()
        .map(str::trim)
        .find(|l| !l.is_empty() && l.chars().all(|c| c.is_ascii_digit()))
        .map(str::to_string))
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
        let slow = Command::new("sleep", ["5"]);
        let start = Instant::now();
        let err = slow.output_within(Duration::from_millis(200)).unwrap_err();
        assert!(start.elapsed() < Duration::from_secs(3));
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
