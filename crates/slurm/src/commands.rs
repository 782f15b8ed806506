//! The Slurm commands the executor runs, and what it reads from their output.

use std::ffi::OsString;
use std::process::Command as Process;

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

    /// Runs it; its stdout, or an error with its stderr when it fails.
    pub fn output(&self) -> Result<String, ExecutorError> {
        let out = Process::new(&self.program)
            .args(&self.args)
            .output()
            .map_err(|e| ExecutorError::Command {
                command: self.line(),
                message: format!("could not run it: {e}"),
            })?;
        if !out.status.success() {
            return Err(ExecutorError::Command {
                command: self.line(),
                message: format!(
                    "{}: {}",
                    out.status,
                    String::from_utf8_lossy(&out.stderr).trim()
                ),
            });
        }
        Ok(String::from_utf8_lossy(&out.stdout).into_owned())
    }
}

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
}

/// The format [`parse_squeue`] reads: array job id, array task id, name, state.
pub const SQUEUE_FORMAT: &str = "%F|%K|%j|%T";

/// Reads `squeue --noheader --array --format=SQUEUE_FORMAT`; lines of jobs that are not
/// array tasks are skipped.
pub fn parse_squeue(text: &str) -> Vec<QueuedTask> {
    text.lines()
        .filter_map(|line| {
            let mut f = line.trim().splitn(4, '|');
            let array_job = f.next()?.to_string();
            let task = f.next()?.parse().ok()?;
            let name = f.next()?.to_string();
            let state = f.next()?.to_string();
            Some(QueuedTask {
                array_job,
                task,
                name,
                state,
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

/// Why a job ended, from `scontrol show job` (kept for the controller's MinJobAge after the
/// end), else `sacct` (where accounting is on); a plain sentence when neither knows.
pub fn end_reason(job: &str) -> String {
    if let Ok(text) = Command::new("scontrol", ["show", "job", job]).output() {
        if let Some(reason) = parse_scontrol(&text) {
            return reason;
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
                return format!("{state} (reason {reason}, exit code {exit})");
            }
        }
    }
    "ended without writing a record (Slurm no longer knows the job)".into()
}

/// `JobState`, `Reason` and `ExitCode` of `scontrol show job`'s output.
pub fn parse_scontrol(text: &str) -> Option<String> {
    let field = |key: &str| {
        text.split_whitespace()
            .find_map(|t| t.strip_prefix(key).map(str::to_string))
    };
    let state = field("JobState=")?;
    let reason = field("Reason=").unwrap_or_else(|| "None".into());
    let exit = field("ExitCode=").unwrap_or_else(|| "?".into());
    Some(format!("{state} (reason {reason}, exit code {exit})"))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn squeue_lines_become_tasks() {
        let text = "5|2|gadrl-x-s0|PENDING\n5|0|gadrl-x-s0|RUNNING\n9|N/A|other|RUNNING\n";
        let tasks = parse_squeue(text);
        assert_eq!(tasks.len(), 2);
        assert_eq!(tasks[0].array_job, "5");
        assert_eq!(tasks[0].task, 2);
        assert_eq!(tasks[1].state, "RUNNING");
    }

    #[test]
    fn scontrol_gives_state_reason_and_exit_code() {
        let text = "JobId=6 ArrayJobId=5 ArrayTaskId=0 JobName=x\n   JobState=TIMEOUT \
                    Reason=TimeLimit Dependency=(null)\n   ExitCode=0:15\n";
        assert_eq!(
            parse_scontrol(text).unwrap(),
            "TIMEOUT (reason TimeLimit, exit code 0:15)"
        );
        assert!(parse_scontrol("nothing").is_none());
    }
}
