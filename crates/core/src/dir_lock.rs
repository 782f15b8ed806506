//! The lock on a results directory: a lease file made with an exclusive create, holding who
//! holds it and a heartbeat. Unlike `flock`, it works where results live on clusters: NFS
//! (where `flock` may be per-node under `local_lock`, and a crashed client's lock can outlive
//! it) and Lustre mounted `noflock` (where `flock` fails).
//!
//! Who may take a lease over:
//! - A holder this process can see is checked by its pid: gone (no such process, a zombie, or
//!   the pid reused by a later process) is taken over at once, so a SIGKILL leaves nothing to
//!   clean.
//! - A holder on this host that this process cannot see — in another PID namespace (a
//!   container, `apptainer --containall`), or hidden by `/proc`'s `hidepid` — is judged by its
//!   heartbeat: taken over once it has missed several beats.
//! - A holder on another host is refused, with its last heartbeat, until the user passes
//!   `--break-lock` ([`DirLock::set_breaking`]).
//!
//! A takeover never removes a file that may be another's: the stale lease is renamed to a
//! unique name and checked to be the one judged stale; a fresh lease moved by a racer is put
//! back. A holder that loses its lease all the same (a `--break-lock` elsewhere, a lock file
//! that cannot be read for several beats) is told: [`DirLock::check_held`] fails from then on,
//! and every writer of a locked directory calls it before it writes.

use std::fs::{self, OpenOptions};
use std::io::{self, Write};
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::{mpsc, Arc, Mutex};
use std::thread::JoinHandle;
use std::time::{Duration, Instant, SystemTime};

use serde::{Deserialize, Serialize};

use crate::write_atomic;

/// Seconds between two heartbeats of a held lock.
const HEARTBEAT_S: u64 = 10;
/// Heartbeats missed before others may take the lease of a holder they cannot see.
const STALE_BEATS: u32 = 6;
/// Heartbeats in a row that fail (the lease unreadable or unwritable) before its holder
/// counts it as lost: fewer than [`STALE_BEATS`], so the holder stops before others may
/// take over.
const LOSE_BEATS: u32 = 3;
/// Seconds for which a lock file that holds no lease is taken for one being written.
const FRESH_S: f64 = 30.0;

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
    /// The kernel's boot id: a pid means this host's process only within one boot.
    #[serde(default)]
    boot_id: Option<String>,
    /// The holder's PID namespace (`/proc/self/ns/pid`): a pid means a process of this
    /// namespace only (containers share a host name with the host).
    #[serde(default)]
    pid_namespace: Option<String>,
    gadrl: String,
    /// Unique to this acquisition.
    token: String,
    /// Unix seconds of the last heartbeat.
    heartbeat_unix: f64,
}

impl Lease {
    fn ours() -> Self {
        let pid = std::process::id();
        let here = PidSpace::current();
        Self {
            host: here.host,
            pid,
            process_start: match see_process(pid) {
                Seen::Running(start) => Some(start),
                _ => None,
            },
            boot_id: here.boot_id,
            pid_namespace: here.pid_namespace,
            gadrl: crate::VERSION.to_string(),
            token: token(),
            heartbeat_unix: unix_now(),
        }
    }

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
    unix_seconds(SystemTime::now())
}

fn unix_seconds(t: SystemTime) -> f64 {
    t.duration_since(SystemTime::UNIX_EPOCH)
        .map_or(0.0, |d| d.as_secs_f64())
}

/// Where a pid names a process: a host, within one boot and one PID namespace.
#[derive(Debug, Clone, PartialEq)]
struct PidSpace {
    host: String,
    boot_id: Option<String>,
    pid_namespace: Option<String>,
}

impl PidSpace {
    fn current() -> Self {
        Self {
            host: host_name(),
            boot_id: fs::read_to_string("/proc/sys/kernel/random/boot_id")
                .ok()
                .map(|b| b.trim().to_string())
                .filter(|b| !b.is_empty()),
            pid_namespace: fs::read_link("/proc/self/ns/pid")
                .ok()
                .map(|l| l.to_string_lossy().into_owned()),
        }
    }

    /// Whether `lease`'s pid names a process of this space. A lease that does not say where
    /// its pid lives (an older gadrl's) is not taken to be of this space.
    fn holds(&self, lease: &Lease) -> bool {
        lease.host == self.host
            && lease.boot_id.is_some()
            && lease.boot_id == self.boot_id
            && lease.pid_namespace.is_some()
            && lease.pid_namespace == self.pid_namespace
    }
}

/// What this process can see of a pid.
#[derive(Debug, Clone, Copy, PartialEq)]
enum Seen {
    /// A running (or sleeping, or stopped) process, with its start time.
    Running(u64),
    /// No such process, or one that has exited (a zombie not yet reaped).
    Gone,
    /// A process exists but this process may not see it (`/proc` mounted `hidepid`).
    Hidden,
    /// This host cannot tell (no `/proc`).
    Unknown,
}

/// What `/proc/<pid>/stat` (fields 3, the state, and 22, the start time) and, where it is
/// hidden, `kill(pid, 0)` say of `pid`.
fn see_process(pid: u32) -> Seen {
    if !Path::new("/proc/self/stat").exists() {
        return Seen::Unknown;
    }
    match fs::read_to_string(format!("/proc/{pid}/stat")) {
        Ok(stat) => parse_stat(&stat).unwrap_or(Seen::Unknown),
        Err(e) if e.kind() == io::ErrorKind::PermissionDenied => Seen::Hidden,
        Err(_) => signal_probe(pid),
    }
}

/// The state and start time in a `/proc/<pid>/stat` line.
fn parse_stat(stat: &str) -> Option<Seen> {
    // The command name (field 2) is in parentheses and may hold spaces.
    let mut rest = stat[stat.rfind(')')? + 1..].split_whitespace();
    let state = rest.next()?;
    // Z: a zombie (killed, not yet reaped: under a slow or absent init it stays for long);
    // X (x on old kernels): dead.
    if matches!(state, "Z" | "X" | "x") {
        return Some(Seen::Gone);
    }
    Some(Seen::Running(rest.nth(18)?.parse().ok()?))
}

/// Whether `pid` exists where `/proc` does not show it: `kill(pid, 0)` fails with `ESRCH` for
/// no such process and `EPERM` for another user's.
#[cfg(unix)]
fn signal_probe(pid: u32) -> Seen {
    // 0 and negative pids name process groups, not a process.
    let Ok(pid) = i32::try_from(pid) else {
        return Seen::Gone;
    };
    if pid <= 0 {
        return Seen::Gone;
    }
    // SAFETY: signal 0 sends nothing; it only checks that the process exists.
    if unsafe { libc::kill(pid, 0) } == 0 {
        return Seen::Hidden;
    }
    match io::Error::last_os_error().raw_os_error() {
        Some(libc::ESRCH) => Seen::Gone,
        _ => Seen::Hidden,
    }
}

#[cfg(not(unix))]
fn signal_probe(_pid: u32) -> Seen {
    Seen::Gone
}

/// Whether a lease's heartbeat has missed several beats.
fn heartbeat_stopped(lease: &Lease) -> bool {
    unix_now() - lease.heartbeat_unix > DirLock::STALE_AFTER_S
}

/// Whether a holder on this host is gone: by its pid where this process can see it, else by
/// its heartbeat. Holders on other hosts are never judged gone (only `--break-lock` breaks
/// them).
fn holder_gone(lease: &Lease, here: &PidSpace) -> bool {
    judge(lease, here, || see_process(lease.pid))
}

/// [`holder_gone`] with what this process sees of the holder's pid given.
fn judge(lease: &Lease, here: &PidSpace, seen: impl FnOnce() -> Seen) -> bool {
    if lease.host != here.host {
        return false;
    }
    if !here.holds(lease) {
        return heartbeat_stopped(lease);
    }
    match seen() {
        Seen::Gone => true,
        Seen::Running(start) => lease.process_start.is_some_and(|s| s != start),
        Seen::Hidden | Seen::Unknown => heartbeat_stopped(lease),
    }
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

/// What a holder shares with its heartbeat thread.
#[derive(Debug)]
struct Holding {
    path: PathBuf,
    token: String,
    state: Mutex<HoldState>,
    interval: Duration,
}

/// What the holder and its heartbeat know of the lease.
#[derive(Debug)]
struct HoldState {
    /// Why the lease was lost, once it was.
    lost: Option<String>,
    /// When the lease was last read back as ours.
    confirmed: Instant,
    /// Heartbeats in a row that failed.
    failures: u32,
}

/// What one heartbeat found.
#[derive(Debug, Clone, PartialEq)]
enum Beat {
    /// The lease is ours and its heartbeat was renewed.
    Renewed,
    /// The lease could not be read or renewed this time.
    Failed,
    /// The lease is lost (another holds it, or it failed too often).
    Lost,
}

impl Holding {
    /// The state (a panic elsewhere while it was held leaves it usable: it is plain data).
    fn state(&self) -> std::sync::MutexGuard<'_, HoldState> {
        self.state
            .lock()
            .unwrap_or_else(std::sync::PoisonError::into_inner)
    }

    fn lose(&self, why: String) {
        self.state().lost.get_or_insert(why);
    }

    fn lost(&self) -> Option<String> {
        self.state().lost.clone()
    }

    fn confirm(&self) {
        self.state().confirmed = Instant::now();
    }

    /// What reading the lease says: `Ok(true)` ours, `Ok(false)` lost (and recorded).
    fn read_back(&self) -> io::Result<bool> {
        match read_lease(&self.path) {
            Ok(Some(l)) if l.token == self.token => {
                self.confirm();
                Ok(true)
            }
            Ok(Some(l)) => {
                self.lose(format!("another process took it over ({})", l.describe()));
                Ok(false)
            }
            Ok(None) => {
                self.lose("its lock file was overwritten".into());
                Ok(false)
            }
            Err(e) if e.kind() == io::ErrorKind::NotFound => {
                self.lose("its lock file was removed".into());
                Ok(false)
            }
            Err(e) => Err(e),
        }
    }

    /// One heartbeat: the lease read back and, while it is ours, renewed. A read or write
    /// error (an NFS `EIO` or `ESTALE`) is retried at the next beat; [`LOSE_BEATS`] in a row
    /// lose the lease.
    fn beat(&self, lease: &mut Lease) -> Beat {
        if self.lost().is_some() {
            return Beat::Lost;
        }
        let renewed = match self.read_back() {
            Ok(false) => return Beat::Lost,
            Ok(true) => {
                lease.heartbeat_unix = unix_now();
                serde_json::to_vec(lease)
                    .map_err(io::Error::other)
                    .and_then(|bytes| write_atomic(&self.path, &bytes))
            }
            Err(e) => Err(e),
        };
        let mut state = self.state();
        match renewed {
            Ok(()) => {
                state.failures = 0;
                Beat::Renewed
            }
            Err(e) => {
                state.failures += 1;
                if state.failures >= LOSE_BEATS {
                    let why = format!(
                        "its lock file could not be read or renewed for {} heartbeats in a row \
                         ({e}), so another process may take it over",
                        state.failures
                    );
                    state.lost.get_or_insert(why);
                    Beat::Lost
                } else {
                    Beat::Failed
                }
            }
        }
    }
}

/// The lock on a results directory (a tune, a training run, a study), held while one process
/// writes it and released when dropped. A second process is refused and told who holds it.
#[derive(Debug)]
pub struct DirLock {
    holding: Arc<Holding>,
    stop: Option<mpsc::Sender<()>>,
    heartbeat: Option<JoinHandle<()>>,
}

impl DirLock {
    /// Name of the lock file inside the directory.
    pub const FILE: &'static str = ".gadrl.lock";

    /// Seconds without a heartbeat after which a holder counts as gone.
    pub const STALE_AFTER_S: f64 = (STALE_BEATS as u64 * HEARTBEAT_S) as f64;

    /// Seconds since the last heartbeat of the lease on `dir`, read without taking the lock
    /// (for a watcher such as `gadrl serve`; a holder is live while this is under
    /// [`DirLock::STALE_AFTER_S`]); `None` without a readable lease.
    pub fn heartbeat_age(dir: &Path) -> Option<f64> {
        read_lease(&dir.join(Self::FILE))
            .ok()
            .flatten()
            .map(|lease| (unix_now() - lease.heartbeat_unix).max(0.0))
    }

    /// From now on, this process breaks locks held by others instead of refusing
    /// (`--break-lock`: for a holder on another host that is known to be gone, e.g. a crashed
    /// node); each broken lock's holder is named on stderr.
    pub fn set_breaking(breaking: bool) {
        BREAKING.store(breaking, Ordering::Relaxed);
    }

    /// Takes the lock on `dir` (which must exist), or fails with
    /// [`io::ErrorKind::WouldBlock`] naming the holder.
    pub fn acquire(dir: &Path) -> io::Result<Self> {
        Self::acquire_with(
            dir,
            BREAKING.load(Ordering::Relaxed),
            Duration::from_secs(HEARTBEAT_S),
        )
    }

    /// Fails once this process no longer holds the lock (another took it over, or its file
    /// could not be read or renewed for several heartbeats), with an error that says so;
    /// every write into the locked directory checks it first, so a lost lock stops the
    /// writes. It reads the lease back; a read that fails while the last heartbeat confirmed
    /// the lease is not taken for a loss.
    pub fn check_held(&self) -> io::Result<()> {
        let h = &self.holding;
        if h.lost().is_none() {
            match h.read_back() {
                Ok(_) => {}
                Err(e) => {
                    let recent = h.state().confirmed.elapsed() < h.interval * LOSE_BEATS;
                    if !recent {
                        h.lose(format!("its lock file could not be read ({e})"));
                    }
                }
            }
        }
        match h.lost() {
            None => Ok(()),
            Some(why) => Err(io::Error::other(format!(
                "this process lost its lock on {}: {why}; it stopped writing there. If no \
                 other gadrl process writes that directory, resume to continue",
                h.path.parent().unwrap_or(&h.path).display()
            ))),
        }
    }

    fn acquire_with(dir: &Path, breaking: bool, interval: Duration) -> io::Result<Self> {
        let path = dir.join(Self::FILE);
        let here = PidSpace::current();
        // The tokens of the leases this call made: one put back by a racer (below) is still
        // ours.
        let mut made: Vec<String> = Vec::new();
        for _ in 0..4 {
            let lease = Lease::ours();
            match create_lease(&path, &lease) {
                Ok(()) => {
                    made.push(lease.token.clone());
                    // Read back: a racer may have moved it aside meanwhile (and puts it back,
                    // or another lease is there now; the next round tells).
                    match read_lease(&path) {
                        Ok(Some(l)) if made.contains(&l.token) => {
                            return Ok(Self::held(path, l, interval));
                        }
                        Ok(_) => continue,
                        Err(e) if e.kind() == io::ErrorKind::NotFound => continue,
                        Err(e) => return Err(e),
                    }
                }
                Err(e) if e.kind() == io::ErrorKind::AlreadyExists => {}
                Err(e) => {
                    return Err(io::Error::new(
                        e.kind(),
                        format!("creating the lock file {}: {e}", path.display()),
                    ))
                }
            }
            let found = match LockFile::read(&path) {
                Ok(f) => f,
                // Removed in between: try again.
                Err(e) if e.kind() == io::ErrorKind::NotFound => continue,
                Err(e) => return Err(e),
            };
            match found.lease() {
                Some(l) if made.contains(&l.token) => {
                    return Ok(Self::held(path, l, interval));
                }
                // Not a lease: a lease being written (an exclusive create is empty until its
                // maker writes it), a write cut short, or an older gadrl's flock file.
                None if !found.is_link && found.age_s() < FRESH_S && !breaking => {
                    return Err(io::Error::new(
                        io::ErrorKind::WouldBlock,
                        format!(
                            "{} is being locked by another process just now (its lock file \
                             {} is {:.0} s old and not yet written); try again",
                            dir.display(),
                            path.display(),
                            found.age_s()
                        ),
                    ));
                }
                None => {}
                Some(h) if holder_gone(&h, &here) => {}
                Some(h) if breaking => {
                    eprintln!(
                        "--break-lock: breaking the lock on {} held by {}",
                        dir.display(),
                        h.describe()
                    );
                }
                Some(h) => return Err(refusal(dir, &h, &here)),
            }
            #[cfg(test)]
            tests::before_takeover();
            found.take_away(&path)?;
        }
        Err(io::Error::new(
            io::ErrorKind::WouldBlock,
            format!(
                "{} is in use: its lock changed hands while this process tried to take it",
                dir.display()
            ),
        ))
    }

    fn held(path: PathBuf, lease: Lease, interval: Duration) -> Self {
        let holding = Arc::new(Holding {
            path,
            token: lease.token.clone(),
            state: Mutex::new(HoldState {
                lost: None,
                confirmed: Instant::now(),
                failures: 0,
            }),
            interval,
        });
        let (stop, stopped) = mpsc::channel::<()>();
        let beating = Arc::clone(&holding);
        let heartbeat = std::thread::Builder::new()
            .name("gadrl-lock-heartbeat".into())
            .spawn(move || {
                let mut lease = lease;
                while let Err(mpsc::RecvTimeoutError::Timeout) =
                    stopped.recv_timeout(beating.interval)
                {
                    if beating.beat(&mut lease) == Beat::Lost {
                        return;
                    }
                }
            });
        let heartbeat = match heartbeat {
            Ok(h) => Some(h),
            Err(e) => {
                // No heartbeat: others would take the lease for a dead one's.
                holding.lose(format!("its heartbeat thread could not start ({e})"));
                None
            }
        };
        Self {
            holding,
            stop: Some(stop),
            heartbeat,
        }
    }
}

/// The refusal of a holder that is not gone, with what to do.
fn refusal(dir: &Path, h: &Lease, here: &PidSpace) -> io::Error {
    let hint = if h.host != here.host {
        format!(
            "wait for it to end; if that process is gone (its node crashed), run again with \
             --break-lock{}",
            if heartbeat_stopped(h) {
                " (its heartbeat has stopped)"
            } else {
                ""
            }
        )
    } else if here.holds(h) {
        "wait for it to end".to_string()
    } else {
        format!(
            "wait for it to end (it runs where this process cannot see its pid: another PID \
             namespace or boot, or a /proc that hides it; its lock is free {} s after its last \
             heartbeat)",
            u64::from(STALE_BEATS) * HEARTBEAT_S
        )
    };
    io::Error::new(
        io::ErrorKind::WouldBlock,
        format!(
            "{} is in use by another gadrl process ({}); {hint}",
            dir.display(),
            h.describe()
        ),
    )
}

impl Drop for DirLock {
    fn drop(&mut self) {
        drop(self.stop.take());
        if let Some(h) = self.heartbeat.take() {
            let _ = h.join();
        }
        let h = &self.holding;
        if h.lost().is_none()
            && read_lease(&h.path).ok().flatten().map(|l| l.token) == Some(h.token.clone())
        {
            let _ = fs::remove_file(&h.path);
        }
    }
}

/// A lock file as read, with what identifies that very file.
#[derive(Debug, PartialEq)]
struct LockFile {
    bytes: Vec<u8>,
    /// A link planted at the lock's name: no lease, never read through.
    is_link: bool,
    modified: Option<SystemTime>,
    #[cfg(unix)]
    inode: (u64, u64),
}

impl LockFile {
    fn read(path: &Path) -> io::Result<Self> {
        let meta = fs::symlink_metadata(path)?;
        let is_link = meta.file_type().is_symlink();
        let bytes = if is_link { Vec::new() } else { fs::read(path)? };
        Ok(Self {
            bytes,
            is_link,
            modified: meta.modified().ok(),
            #[cfg(unix)]
            inode: {
                use std::os::unix::fs::MetadataExt;
                (meta.dev(), meta.ino())
            },
        })
    }

    fn lease(&self) -> Option<Lease> {
        serde_json::from_slice(&self.bytes).ok()
    }

    /// Seconds since it was last written (0 where the filesystem does not say).
    fn age_s(&self) -> f64 {
        self.modified
            .map_or(0.0, |m| (unix_now() - unix_seconds(m)).max(0.0))
    }

    /// Moves this (stale) lock file out of the way: renamed to a name of this process's own,
    /// then checked to be the very file judged stale. If a racer's fresh lease was moved
    /// instead, it is put back (never over a third process's lease: that racer then finds its
    /// lease lost at its next check).
    fn take_away(&self, path: &Path) -> io::Result<()> {
        let aside = path.with_file_name(format!("{}.stale-{}", DirLock::FILE, token()));
        match fs::rename(path, &aside) {
            Ok(()) => {}
            // Another process took it first.
            Err(e) if e.kind() == io::ErrorKind::NotFound => return Ok(()),
            Err(e) => {
                return Err(io::Error::new(
                    e.kind(),
                    format!("moving the stale lock file {} aside: {e}", path.display()),
                ))
            }
        }
        let moved = Self::read(&aside);
        if moved.as_ref().is_ok_and(|m| m == self) {
            return remove_quietly(&aside);
        }
        // Not the file judged stale: a racer's fresh lease. A hard link puts it back only
        // where nothing is; where links are not supported, a rename does so unless a lease
        // is there by now.
        match fs::hard_link(&aside, path) {
            Ok(()) => {}
            Err(e) if e.kind() == io::ErrorKind::AlreadyExists => {}
            Err(_) if !path.exists() => {
                return fs::rename(&aside, path).or_else(|_| remove_quietly(&aside));
            }
            Err(_) => {}
        }
        remove_quietly(&aside)
    }
}

fn remove_quietly(path: &Path) -> io::Result<()> {
    match fs::remove_file(path) {
        Err(e) if e.kind() != io::ErrorKind::NotFound => Err(e),
        _ => Ok(()),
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
mod tests;
