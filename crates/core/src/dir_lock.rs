//! The lock on a results directory: a lease file made with an exclusive create, holding who
//! holds it and a heartbeat. Unlike `flock`, it works where results live on clusters: NFS
//! (where `flock` may be per-node under `local_lock`, and a crashed client's lock can outlive
//! it) and Lustre mounted `noflock` (where `flock` fails).
//!
//! A holder on this host that is gone (its pid no longer runs the process that took the
//! lock) is taken over at once, so a SIGKILL leaves nothing to clean. A holder on another
//! host cannot be checked from here: it is refused, with its last heartbeat, until the user
//! passes `--break-lock` ([`DirLock::set_breaking`]).

use std::fs::{self, OpenOptions};
use std::io::{self, Write};
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::mpsc;
use std::thread::JoinHandle;
use std::time::Duration;

use serde::{Deserialize, Serialize};

use crate::write_atomic;

/// Seconds between two heartbeats of a held lock.
const HEARTBEAT_S: u64 = 10;

/// Whether `--break-lock` was given: locks held by others are broken (and their holder named).
static BREAKING: AtomicBool = AtomicBool::new(false);

/// What the lease file holds.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
struct Lease {
    host: String,
    pid: u32,
    /// The process's start time (Linux: clock ticks after boot), so a reused pid is not
    /// taken for the holder.
    #[serde(default)]
    process_start: Option<u64>,
    gadrl: String,
    /// Unique to this acquisition.
    token: String,
    /// Unix seconds of the last heartbeat.
    heartbeat_unix: f64,
}

impl Lease {
    fn describe(&self) -> String {
        let age = (unix_now() - self.heartbeat_unix).max(0.0);
        format!(
            "pid {} on {}, gadrl {}, last heartbeat {} ago",
            self.pid,
            self.host,
            self.gadrl,
            human_age(age)
        )
    }
}

fn human_age(s: f64) -> String {
    if s < 120.0 {
        format!("{s:.0} s")
    } else if s < 7200.0 {
        format!("{:.0} min", s / 60.0)
    } else {
        format!("{:.1} h", s / 3600.0)
    }
}

fn unix_now() -> f64 {
    std::time::SystemTime::now()
        .duration_since(std::time::UNIX_EPOCH)
        .map_or(0.0, |d| d.as_secs_f64())
}

/// The start time of process `pid` (field 22 of `/proc/<pid>/stat`), `None` where there is
/// no `/proc` or no such process.
fn process_start(pid: u32) -> Option<u64> {
    let stat = fs::read_to_string(format!("/proc/{pid}/stat")).ok()?;
    // The command name (field 2) is in parentheses and may hold spaces.
    let rest = &stat[stat.rfind(')')? + 1..];
    rest.split_whitespace().nth(19)?.parse().ok()
}

/// Whether a lease taken on this host is still held by a live process; `None` when this host
/// cannot tell (no `/proc`).
fn holder_alive(lease: &Lease) -> Option<bool> {
    if !Path::new("/proc/self/stat").exists() {
        return None;
    }
    Some(match process_start(lease.pid) {
        None => false,
        Some(start) => lease.process_start.is_none_or(|s| s == start),
    })
}

/// Whether a lease's heartbeat has missed several beats.
fn heartbeat_stopped(lease: &Lease) -> bool {
    unix_now() - lease.heartbeat_unix > 6.0 * HEARTBEAT_S as f64
}

/// This machine's name.
pub(crate) fn host_name() -> String {
    fs::read_to_string("/proc/sys/kernel/hostname")
        .or_else(|_| fs::read_to_string("/etc/hostname"))
        .ok()
        .map(|h| h.trim().to_string())
        .filter(|h| !h.is_empty())
        .or_else(|| std::env::var("HOSTNAME").ok().filter(|h| !h.is_empty()))
        .unwrap_or_else(|| "this host".into())
}

/// The lock on a results directory (a tune, a training run, a study), held while one process
/// writes it and released when dropped. A second process is refused and told who holds it.
#[derive(Debug)]
pub struct DirLock {
    path: PathBuf,
    token: String,
    stop: Option<mpsc::Sender<()>>,
    heartbeat: Option<JoinHandle<()>>,
}

impl DirLock {
    /// Name of the lock file inside the directory.
    pub const FILE: &'static str = ".gadrl.lock";

    /// From now on, this process breaks locks held by others instead of refusing
    /// (`--break-lock`: for a holder on another host that is known to be gone, e.g. a crashed
    /// node); each broken lock's holder is named on stderr.
    pub fn set_breaking(breaking: bool) {
        BREAKING.store(breaking, Ordering::Relaxed);
    }

    /// Takes the lock on `dir` (which must exist), or fails with
    /// [`io::ErrorKind::WouldBlock`] naming the holder.
    pub fn acquire(dir: &Path) -> io::Result<Self> {
        Self::acquire_with(dir, BREAKING.load(Ordering::Relaxed))
    }

    fn acquire_with(dir: &Path, breaking: bool) -> io::Result<Self> {
        let path = dir.join(Self::FILE);
        // Two rounds: a stale lease found in the first is removed, then created anew (a
        // process that wins that race in between holds it).
        for _ in 0..3 {
            let pid = std::process::id();
            let lease = Lease {
                host: host_name(),
                pid,
                process_start: process_start(pid),
                gadrl: crate::VERSION.to_string(),
                token: token(),
                heartbeat_unix: unix_now(),
            };
            match create_lease(&path, &lease) {
                Ok(()) => {
                    // The exclusive create must have excluded: the file holds our lease.
                    if read_lease(&path)?.map(|l| l.token) != Some(lease.token.clone()) {
                        return Err(io::Error::other(format!(
                            "{}: the lock file does not hold what this process wrote: the \
                             filesystem does not make files exclusively, so gadrl cannot lock \
                             it",
                            path.display()
                        )));
                    }
                    return Ok(Self::held(path, lease));
                }
                Err(e) if e.kind() == io::ErrorKind::AlreadyExists => {}
                Err(e) => {
                    return Err(io::Error::new(
                        e.kind(),
                        format!("creating the lock file {}: {e}", path.display()),
                    ))
                }
            }
            let holder = match read_lease(&path) {
                Ok(h) => h,
                // Removed in between: try again.
                Err(e) if e.kind() == io::ErrorKind::NotFound => continue,
                Err(e) => return Err(e),
            };
            match holder {
                // Not a lease (an older gadrl's flock file, or a write cut short).
                None => {}
                // A holder on this host that is gone; where this host cannot tell (no
                // `/proc`), one whose heartbeat stopped.
                Some(h)
                    if h.host == host_name()
                        && !holder_alive(&h).unwrap_or_else(|| !heartbeat_stopped(&h)) => {}
                Some(h) if breaking => {
                    eprintln!(
                        "--break-lock: breaking the lock on {} held by {}",
                        dir.display(),
                        h.describe()
                    );
                }
                Some(h) => {
                    let hint = if h.host == host_name() {
                        "wait for it to end".to_string()
                    } else {
                        format!(
                            "wait for it to end; if that process is gone (its node crashed), \
                             run again with --break-lock{}",
                            if heartbeat_stopped(&h) {
                                " (its heartbeat has stopped)"
                            } else {
                                ""
                            }
                        )
                    };
                    return Err(io::Error::new(
                        io::ErrorKind::WouldBlock,
                        format!(
                            "{} is in use by another gadrl process ({}); {hint}",
                            dir.display(),
                            h.describe()
                        ),
                    ));
                }
            }
            match fs::remove_file(&path) {
                Ok(()) => {}
                Err(e) if e.kind() == io::ErrorKind::NotFound => {}
                Err(e) => return Err(e),
            }
        }
        Err(io::Error::new(
            io::ErrorKind::WouldBlock,
            format!(
                "{} is in use: its lock changed hands while this process tried to take it",
                dir.display()
            ),
        ))
    }

    fn held(path: PathBuf, lease: Lease) -> Self {
        let (stop, stopped) = mpsc::channel::<()>();
        let beat_path = path.clone();
        let token = lease.token.clone();
        let heartbeat = std::thread::Builder::new()
            .name("gadrl-lock-heartbeat".into())
            .spawn(move || {
                let mut lease = lease;
                while let Err(mpsc::RecvTimeoutError::Timeout) =
                    stopped.recv_timeout(Duration::from_secs(HEARTBEAT_S))
                {
                    // Only while the file is still ours (a --break-lock elsewhere took it).
                    if read_lease(&beat_path).ok().flatten().map(|l| l.token)
                        != Some(lease.token.clone())
                    {
                        return;
                    }
                    lease.heartbeat_unix = unix_now();
                    if let Ok(bytes) = serde_json::to_vec(&lease) {
                        let _ = write_atomic(&beat_path, &bytes);
                    }
                }
            })
            .ok();
        Self {
            path,
            token,
            stop: Some(stop),
            heartbeat,
        }
    }
}

impl Drop for DirLock {
    fn drop(&mut self) {
        drop(self.stop.take());
        if let Some(h) = self.heartbeat.take() {
            let _ = h.join();
        }
        if read_lease(&self.path).ok().flatten().map(|l| l.token) == Some(self.token.clone()) {
            let _ = fs::remove_file(&self.path);
        }
    }
}

/// A token unique to this acquisition: pid, time and a counter.
fn token() -> String {
    use std::sync::atomic::AtomicU64;
    static NEXT: AtomicU64 = AtomicU64::new(0);
    format!(
        "{}-{:.6}-{}",
        std::process::id(),
        unix_now(),
        NEXT.fetch_add(1, Ordering::Relaxed)
    )
}

/// Creates the lease file exclusively (never through a link planted at its name) and syncs it.
fn create_lease(path: &Path, lease: &Lease) -> io::Result<()> {
    let mut file = OpenOptions::new().write(true).create_new(true).open(path)?;
    let bytes = serde_json::to_vec(lease).map_err(io::Error::other)?;
    let written = file.write_all(&bytes).and_then(|()| file.sync_all());
    if written.is_err() {
        let _ = fs::remove_file(path);
    }
    written?;
    crate::recorder::sync_parent(path)
}

/// The lease in `path`; `None` if the file holds none.
fn read_lease(path: &Path) -> io::Result<Option<Lease>> {
    let bytes = fs::read(path)?;
    Ok(serde_json::from_slice(&bytes).ok())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_lock_excludes_and_is_released_on_drop() {
        let dir = tempfile::tempdir().unwrap();
        let lock = DirLock::acquire(dir.path()).unwrap();
        let err = DirLock::acquire(dir.path()).unwrap_err();
        assert_eq!(err.kind(), io::ErrorKind::WouldBlock);
        let text = err.to_string();
        assert!(
            text.contains("in use by another gadrl process")
                && text.contains(&format!("pid {}", std::process::id())),
            "{text}"
        );
        drop(lock);
        assert!(!dir.path().join(DirLock::FILE).exists());
        let _again = DirLock::acquire(dir.path()).unwrap();
    }

    fn plant(dir: &Path, lease: &Lease) {
        fs::write(dir.join(DirLock::FILE), serde_json::to_vec(lease).unwrap()).unwrap();
    }

    fn lease(host: &str, pid: u32, heartbeat_unix: f64) -> Lease {
        Lease {
            host: host.into(),
            pid,
            process_start: None,
            gadrl: "0.0.0".into(),
            token: "t".into(),
            heartbeat_unix,
        }
    }

    /// A dead holder on this host (a SIGKILLed process) is taken over; a live one is not; an
    /// older gadrl's flock file is no lease.
    #[test]
    fn a_dead_holder_on_this_host_is_taken_over() {
        let dir = tempfile::tempdir().unwrap();
        let mut child = std::process::Command::new("true").spawn().unwrap();
        let dead = child.id();
        child.wait().unwrap();
        plant(dir.path(), &lease(&host_name(), dead, unix_now() - 5.0));
        let held = DirLock::acquire(dir.path()).expect("a dead holder's lock is taken over");
        drop(held);

        // A live holder (this test's parent, say: pid 1 is alive everywhere).
        let live = Lease {
            process_start: process_start(1),
            ..lease(&host_name(), 1, unix_now())
        };
        plant(dir.path(), &live);
        let err = DirLock::acquire(dir.path()).unwrap_err();
        assert_eq!(err.kind(), io::ErrorKind::WouldBlock, "{err}");
        // The same pid with another start time is a reused pid: the holder is gone.
        plant(
            dir.path(),
            &Lease {
                process_start: process_start(1).map(|s| s + 1),
                ..live
            },
        );
        drop(DirLock::acquire(dir.path()).unwrap());

        fs::write(
            dir.path().join(DirLock::FILE),
            b"pid 77 on elsewhere, gadrl 0.1.0\n",
        )
        .unwrap();
        drop(DirLock::acquire(dir.path()).unwrap());
    }

    /// A holder on another host is refused with its heartbeat's age, and the hint to break a
    /// stale one; `--break-lock` breaks it.
    #[test]
    fn a_holder_on_another_host_needs_break_lock() {
        let dir = tempfile::tempdir().unwrap();
        plant(dir.path(), &lease("node-17", 4242, unix_now() - 3600.0));
        let err = DirLock::acquire(dir.path()).unwrap_err();
        let text = err.to_string();
        assert_eq!(err.kind(), io::ErrorKind::WouldBlock);
        assert!(
            text.contains("pid 4242 on node-17")
                && text.contains("60 min ago")
                && text.contains("--break-lock")
                && text.contains("heartbeat has stopped"),
            "{text}"
        );
        let held = DirLock::acquire_with(dir.path(), true).unwrap();
        let lease = read_lease(&dir.path().join(DirLock::FILE))
            .unwrap()
            .unwrap();
        assert_eq!(lease.pid, std::process::id());
        drop(held);
    }

    #[test]
    fn a_link_at_the_lock_name_is_never_written_through() {
        let dir = tempfile::tempdir().unwrap();
        let target = dir.path().join("victim");
        fs::write(&target, b"precious").unwrap();
        #[cfg(unix)]
        {
            std::os::unix::fs::symlink(&target, dir.path().join(DirLock::FILE)).unwrap();
            // Not a lease: removed (the link, not its target) and made anew.
            let lock = DirLock::acquire(dir.path()).unwrap();
            assert_eq!(fs::read(&target).unwrap(), b"precious");
            assert!(!dir.path().join(DirLock::FILE).is_symlink());
            drop(lock);
        }
    }
}
