//! `<out>/sessions.jsonl`: which command, code and machine produced a study. Every `gadrl run`
//! on the directory (the first and each `--resume`) appends a `start` line before any unit
//! runs and an `end` line when it stops, so a study resumed on another machine, or killed,
//! says so.

use std::io::{self, BufRead};
use std::path::Path;
use std::time::{SystemTime, UNIX_EPOCH};

use serde::{Deserialize, Serialize};

/// Version of a `sessions.jsonl` line's layout.
pub const SESSIONS_SCHEMA: u32 = 1;

/// The file, in the study directory.
pub const SESSIONS_FILE: &str = "sessions.jsonl";

/// The machine a session ran on, as far as the OS tells (fields it does not are `None`).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Machine {
    /// Host name.
    pub hostname: Option<String>,
    /// CPU model (`/proc/cpuinfo`'s first `model name`).
    pub cpu_model: Option<String>,
    /// Logical cores this process may use.
    pub logical_cores: usize,
    /// Physical memory in GiB.
    pub memory_gib: Option<f64>,
    /// `linux`, `macos`, …
    pub os: String,
    /// `x86_64`, `aarch64`, …
    pub arch: String,
}

impl Machine {
    /// This machine.
    pub fn this() -> Self {
        let read = |p: &str| std::fs::read_to_string(p).ok();
        let hostname = read("/proc/sys/kernel/hostname")
            .or_else(|| std::env::var("HOSTNAME").ok())
            .map(|s| s.trim().to_string())
            .filter(|s| !s.is_empty());
        let cpu_model = read("/proc/cpuinfo").and_then(|s| {
            s.lines()
                .find(|l| l.starts_with("model name"))
                .and_then(|l| l.split_once(':'))
                .map(|(_, v)| v.trim().to_string())
        });
        let memory_gib = read("/proc/meminfo").and_then(|s| {
            let kib: f64 = s
                .lines()
                .find(|l| l.starts_with("MemTotal:"))?
                .split_whitespace()
                .nth(1)?
                .parse()
                .ok()?;
            Some((kib / (1024.0 * 1024.0) * 10.0).round() / 10.0)
        });
        Self {
            hostname,
            cpu_model,
            logical_cores: std::thread::available_parallelism().map_or(1, |n| n.get()),
            memory_gib,
            os: std::env::consts::OS.to_string(),
            arch: std::env::consts::ARCH.to_string(),
        }
    }

    /// One line: `host (CPU, N logical cores, M GiB, os/arch)`.
    pub fn describe(&self) -> String {
        let mut parts = vec![self
            .cpu_model
            .clone()
            .unwrap_or_else(|| "unknown CPU".into())];
        parts.push(format!("{} logical cores", self.logical_cores));
        if let Some(m) = self.memory_gib {
            parts.push(format!("{m} GiB"));
        }
        parts.push(format!("{}/{}", self.os, self.arch));
        format!(
            "{} ({})",
            self.hostname.as_deref().unwrap_or("unknown host"),
            parts.join(", ")
        )
    }
}

/// The code a binary was built from.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Build {
    /// gadrl's version.
    pub gadrl_version: String,
    /// The git commit HEAD pointed to when the binary was built; `None` outside a checkout.
    pub git_commit: Option<String>,
    /// Whether tracked files differed from that commit at build time.
    pub git_dirty: bool,
}

impl Build {
    /// This binary's.
    pub fn this() -> Self {
        let commit = env!("GADRL_GIT_COMMIT");
        Self {
            gadrl_version: env!("CARGO_PKG_VERSION").to_string(),
            git_commit: (!commit.is_empty()).then(|| commit.to_string()),
            git_dirty: env!("GADRL_GIT_DIRTY") == "true",
        }
    }

    /// `gadrl 0.1.0 at commit 4b5bcc0152b5` (`+ uncommitted changes`, or `commit unknown`).
    pub fn describe(&self) -> String {
        let commit = match &self.git_commit {
            Some(c) => format!(
                "commit {}{}",
                &c[..c.len().min(12)],
                if self.git_dirty {
                    " + uncommitted changes"
                } else {
                    ""
                }
            ),
            None => "commit unknown".into(),
        };
        format!("gadrl {} at {commit}", self.gadrl_version)
    }
}

/// One line of `sessions.jsonl`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(tag = "event", rename_all = "snake_case")]
pub enum SessionEvent {
    /// Written before the session's first unit.
    Start {
        /// [`SESSIONS_SCHEMA`].
        schema: u32,
        /// Unix seconds.
        at_unix: f64,
        /// The command line (`gadrl run configs/… --jobs 2`).
        command: Vec<String>,
        /// Whether this session continued an earlier one (`--resume`).
        resume: bool,
        /// Units run at once.
        jobs: usize,
        /// Where the code came from.
        build: Build,
        /// Where it ran.
        machine: Machine,
    },
    /// Written when the session stops, by finishing, by a failure or by cancellation (a
    /// kill leaves no `end`).
    End {
        /// [`SESSIONS_SCHEMA`].
        schema: u32,
        /// Unix seconds.
        at_unix: f64,
        /// Seconds since this session's `start`.
        wall_s: f64,
        /// `finished`, `cancelled` or `failed: <why>`.
        outcome: String,
    },
}

/// Unix seconds now.
pub fn now_unix() -> f64 {
    SystemTime::now()
        .duration_since(UNIX_EPOCH)
        .map_or(0.0, |d| d.as_secs_f64())
}

/// Appends one line and flushes it to disk.
pub fn append(out: &Path, event: &SessionEvent) -> io::Result<()> {
    let mut file = gadrl_core::open_jsonl_append(&out.join(SESSIONS_FILE))?;
    gadrl_core::append_jsonl(&mut file, event)
}

/// A session as the report tells it: its start and, unless it was killed, its end.
#[derive(Debug, Clone, PartialEq)]
pub struct Session {
    /// The `start` line's fields.
    pub start: SessionEvent,
    /// `(wall_s, outcome)` of its `end` line; `None` when the session was killed (or runs).
    pub end: Option<(f64, String)>,
}

/// Reads `sessions.jsonl` (an empty list when the study predates it); lines that do not
/// parse (a kill mid-write, a newer layout) are skipped.
pub fn read_sessions(out: &Path) -> io::Result<Vec<Session>> {
    let file = match std::fs::File::open(out.join(SESSIONS_FILE)) {
        Ok(f) => f,
        Err(e) if e.kind() == io::ErrorKind::NotFound => return Ok(Vec::new()),
        Err(e) => return Err(e),
    };
    let mut sessions: Vec<Session> = Vec::new();
    for line in io::BufReader::new(file).lines() {
        let Ok(event) = serde_json::from_str::<SessionEvent>(&line?) else {
            continue;
        };
        match event {
            SessionEvent::Start { .. } => sessions.push(Session {
                start: event,
                end: None,
            }),
            SessionEvent::End {
                wall_s, outcome, ..
            } => {
                if let Some(last) = sessions.last_mut().filter(|s| s.end.is_none()) {
                    last.end = Some((wall_s, outcome));
                }
            }
        }
    }
    Ok(sessions)
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::io::Write;

    fn start(resume: bool) -> SessionEvent {
        SessionEvent::Start {
            schema: SESSIONS_SCHEMA,
            at_unix: 1.0,
            command: vec!["gadrl".into(), "run".into(), "x.toml".into()],
            resume,
            jobs: 2,
            build: Build::this(),
            machine: Machine::this(),
        }
    }

    #[test]
    fn sessions_pair_starts_with_ends_and_keep_killed_ones() {
        let dir = tempfile::tempdir().unwrap();
        append(dir.path(), &start(false)).unwrap();
        // Killed: no end. Then a resume that finished.
        append(dir.path(), &start(true)).unwrap();
        let end = SessionEvent::End {
            schema: SESSIONS_SCHEMA,
            at_unix: 5.0,
            wall_s: 4.0,
            outcome: "finished".into(),
        };
        append(dir.path(), &end).unwrap();
        std::fs::OpenOptions::new()
            .append(true)
            .open(dir.path().join(SESSIONS_FILE))
            .unwrap()
            .write_all(b"{\"event\":\"sta")
            .unwrap();
        let sessions = read_sessions(dir.path()).unwrap();
        assert_eq!(sessions.len(), 2);
        assert_eq!(sessions[0].end, None);
        assert_eq!(sessions[1].end, Some((4.0, "finished".into())));
        assert!(matches!(
            sessions[1].start,
            SessionEvent::Start { resume: true, .. }
        ));
        assert!(read_sessions(&dir.path().join("none")).unwrap().is_empty());
    }

    #[test]
    fn this_machine_and_build_describe_themselves() {
        let m = Machine::this();
        assert!(m.logical_cores >= 1);
        assert!(m.describe().contains("logical cores"));
        let b = Build::this();
        assert!(b
            .describe()
            .starts_with(&format!("gadrl {}", env!("CARGO_PKG_VERSION"))));
        // Built in this repository's checkout: the commit is a 40-digit hex hash.
        if let Some(c) = &b.git_commit {
            assert_eq!(c.len(), 40);
            assert!(c.chars().all(|ch| ch.is_ascii_hexdigit()));
        }
    }
}
