use std::cell::RefCell;

use super::*;

thread_local! {
    /// What runs in `acquire` between judging a lease stale and moving it aside.
    static BEFORE_TAKEOVER: RefCell<Option<Box<dyn FnOnce()>>> = RefCell::new(None);
    /// A lock taken by [`BEFORE_TAKEOVER`], kept for the test to look at.
    static TAKEN_MEANWHILE: RefCell<Option<io::Result<DirLock>>> = const { RefCell::new(None) };
}

/// Runs (once) the hook a test set.
pub(super) fn before_takeover() {
    if let Some(hook) = BEFORE_TAKEOVER.with(|h| h.borrow_mut().take()) {
        hook();
    }
}

fn plant(dir: &Path, lease: &Lease) {
    fs::write(dir.join(DirLock::FILE), serde_json::to_vec(lease).unwrap()).unwrap();
}

fn on_disk(dir: &Path) -> Option<Lease> {
    read_lease(&dir.join(DirLock::FILE)).unwrap()
}

/// A lease on this host, in this process's PID namespace.
fn lease(pid: u32, heartbeat_unix: f64) -> Lease {
    let here = PidSpace::current();
    Lease {
        host: here.host,
        pid,
        process_start: None,
        boot_id: here.boot_id,
        pid_namespace: here.pid_namespace,
        gadrl: "0.0.0".into(),
        token: "t".into(),
        heartbeat_unix,
    }
}

fn elsewhere(host: &str, pid: u32, heartbeat_unix: f64) -> Lease {
    Lease {
        host: host.into(),
        ..lease(pid, heartbeat_unix)
    }
}

fn dead_pid() -> u32 {
    let mut child = std::process::Command::new("true").spawn().unwrap();
    let pid = child.id();
    child.wait().unwrap();
    pid
}

fn backdate(path: &Path, seconds: u64) {
    let file = fs::File::options().write(true).open(path).unwrap();
    file.set_modified(SystemTime::now() - Duration::from_secs(seconds))
        .unwrap();
}

fn refused(dir: &Path) -> String {
    let err = DirLock::acquire(dir).expect_err("the lock is held");
    assert_eq!(err.kind(), io::ErrorKind::WouldBlock, "{err}");
    err.to_string()
}

#[test]
fn a_lock_excludes_and_is_released_on_drop() {
    let dir = tempfile::tempdir().unwrap();
    let lock = DirLock::acquire(dir.path()).unwrap();
    let text = refused(dir.path());
    assert!(
        text.contains("in use by another gadrl process")
            && text.contains(&format!("pid {}", std::process::id())),
        "{text}"
    );
    lock.check_held().unwrap();
    drop(lock);
    assert!(!dir.path().join(DirLock::FILE).exists());
    let _again = DirLock::acquire(dir.path()).unwrap();
}

/// A dead holder on this host (a SIGKILLed process) is taken over; a live one is not; a
/// reused pid is not its holder; an older gadrl's flock file, once it is not fresh, is no
/// lease.
#[test]
fn a_dead_holder_on_this_host_is_taken_over() {
    let dir = tempfile::tempdir().unwrap();
    plant(dir.path(), &lease(dead_pid(), unix_now() - 5.0));
    let held = DirLock::acquire(dir.path()).expect("a dead holder's lock is taken over");
    drop(held);

    // A live holder (pid 1 is alive everywhere).
    let start = match see_process(1) {
        Seen::Running(s) => Some(s),
        other => panic!("pid 1: {other:?}"),
    };
    let live = Lease {
        process_start: start,
        ..lease(1, unix_now())
    };
    plant(dir.path(), &live);
    refused(dir.path());
    // The same pid with another start time is a reused pid: the holder is gone.
    plant(
        dir.path(),
        &Lease {
            process_start: start.map(|s| s + 1),
            ..live
        },
    );
    drop(DirLock::acquire(dir.path()).unwrap());

    let flock_file = dir.path().join(DirLock::FILE);
    fs::write(&flock_file, b"pid 77 on elsewhere, gadrl 0.1.0\n").unwrap();
    backdate(&flock_file, 3600);
    drop(DirLock::acquire(dir.path()).unwrap());
}

/// Finding: a SIGKILLed holder stays in `/proc` as a zombie until its parent reaps it (under
/// a slow or absent init, for long); it was taken for a live holder.
#[test]
fn a_zombie_holder_is_gone() {
    let dir = tempfile::tempdir().unwrap();
    let mut child = std::process::Command::new("sleep")
        .arg("600")
        .spawn()
        .unwrap();
    let pid = child.id();
    let Seen::Running(start) = see_process(pid) else {
        panic!("the child runs");
    };
    child.kill().unwrap();
    // Not reaped: it is a zombie until `wait` below. The kill lands asynchronously.
    let deadline = Instant::now() + Duration::from_secs(60);
    while see_process(pid) != Seen::Gone {
        assert!(
            Instant::now() < deadline,
            "the killed child never showed as a zombie"
        );
        std::thread::sleep(Duration::from_millis(10));
    }
    assert!(Path::new(&format!("/proc/{pid}/stat")).exists(), "a zombie");
    plant(
        dir.path(),
        &Lease {
            process_start: Some(start),
            ..lease(pid, unix_now())
        },
    );
    let held = DirLock::acquire(dir.path());
    child.wait().unwrap();
    held.expect("a zombie holder's lock is taken over");
}

#[test]
fn proc_stat_lines_are_read_for_state_and_start() {
    let line = |state: &str| {
        format!("42 (a (b) c) {state} 1 42 42 0 -1 4194560 1 0 0 0 0 0 0 0 20 0 1 0 8675309 1 2")
    };
    assert_eq!(parse_stat(&line("S")), Some(Seen::Running(8675309)));
    assert_eq!(parse_stat(&line("R")), Some(Seen::Running(8675309)));
    assert_eq!(parse_stat(&line("Z")), Some(Seen::Gone));
    assert_eq!(parse_stat(&line("X")), Some(Seen::Gone));
    assert_eq!(parse_stat("garbage"), None);
}

/// Finding: two processes could both take over a dead holder's lease (the second removed
/// the first's fresh lease and made its own). Made deterministic: process A's whole takeover
/// runs inside B's, after B judged the lease stale and before B moves it.
#[test]
fn two_racing_takeovers_leave_one_holder() {
    let dir = tempfile::tempdir().unwrap();
    plant(dir.path(), &lease(dead_pid(), unix_now() - 5.0));
    let racer_dir = dir.path().to_path_buf();
    BEFORE_TAKEOVER.with(|h| {
        *h.borrow_mut() = Some(Box::new(move || {
            let a = DirLock::acquire(&racer_dir);
            TAKEN_MEANWHILE.with(|t| *t.borrow_mut() = Some(a));
        }))
    });
    let b = DirLock::acquire(dir.path());
    let a = TAKEN_MEANWHILE
        .with(|t| t.borrow_mut().take())
        .expect("the hook ran")
        .expect("A took the stale lease over");
    let err = b.expect_err("B must not hold the lock A holds");
    assert_eq!(err.kind(), io::ErrorKind::WouldBlock, "{err}");
    assert_eq!(
        on_disk(dir.path()).map(|l| l.token),
        Some(a.holding.token.clone()),
        "A's lease is the one on disk"
    );
    a.check_held().expect("A still holds it");
    // Nothing left aside.
    let names: Vec<String> = fs::read_dir(dir.path())
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    assert_eq!(names, vec![DirLock::FILE.to_string()]);
}

/// Finding: an exclusive create is empty until its maker writes it, and a racer took the
/// empty file for no lease and removed it. A lock file without a lease is held while fresh.
#[test]
fn a_fresh_lock_file_without_a_lease_is_held() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join(DirLock::FILE);
    fs::write(&path, b"").unwrap();
    let text = refused(dir.path());
    assert!(text.contains("being locked by another process"), "{text}");
    assert!(path.exists(), "the fresh file is left alone");
    backdate(&path, 120);
    drop(DirLock::acquire(dir.path()).expect("an old empty file is no lease"));
}

/// Finding: a holder in another PID namespace under the same host name (containers with
/// host networking, `apptainer --containall`), whose pid means nothing here, was taken over
/// when that pid did not run here. It is judged by its heartbeat; so is a lease that does not
/// say where its pid lives.
#[test]
fn a_holder_in_another_pid_namespace_is_judged_by_its_heartbeat() {
    let dir = tempfile::tempdir().unwrap();
    let foreign = |heartbeat_unix| Lease {
        pid_namespace: Some("pid:[1]".into()),
        ..lease(dead_pid(), heartbeat_unix)
    };
    plant(dir.path(), &foreign(unix_now()));
    let text = refused(dir.path());
    assert!(text.contains("another PID namespace"), "{text}");
    plant(dir.path(), &foreign(unix_now() - 600.0));
    drop(DirLock::acquire(dir.path()).expect("a stopped heartbeat frees it"));

    let older_gadrl = Lease {
        boot_id: None,
        pid_namespace: None,
        ..lease(dead_pid(), unix_now())
    };
    plant(dir.path(), &older_gadrl);
    refused(dir.path());
}

/// Finding: with `/proc` mounted `hidepid=2`, another user's holder has no `/proc/<pid>` and
/// was taken for a dead one. `kill(pid, 0)` tells it exists; its heartbeat then decides.
#[test]
fn a_hidden_holder_is_judged_by_its_heartbeat() {
    let here = PidSpace::current();
    assert_eq!(signal_probe(std::process::id()), Seen::Hidden);
    assert_eq!(signal_probe(dead_pid()), Seen::Gone);
    assert_eq!(signal_probe(0), Seen::Gone, "0 is a process group");
    let fresh = lease(4242, unix_now());
    let stale = lease(4242, unix_now() - 600.0);
    assert!(!judge(&fresh, &here, || Seen::Hidden));
    assert!(judge(&stale, &here, || Seen::Hidden));
    assert!(!judge(&fresh, &here, || Seen::Unknown));
    assert!(judge(&fresh, &here, || Seen::Gone));
    // Another host is never judged gone here, however old its heartbeat.
    assert!(!judge(&elsewhere("node-17", 4242, 0.0), &here, || {
        Seen::Gone
    }));
}

/// A holder on another host is refused with its heartbeat's age, and the hint to break a
/// stale one; `--break-lock` breaks it, and the broken holder learns it lost the lock.
#[test]
fn a_holder_on_another_host_needs_break_lock() {
    let dir = tempfile::tempdir().unwrap();
    plant(dir.path(), &elsewhere("node-17", 4242, unix_now() - 3600.0));
    let text = refused(dir.path());
    assert!(
        text.contains("pid 4242 on node-17")
            && text.contains("60 min ago")
            && text.contains("--break-lock")
            && text.contains("heartbeat has stopped"),
        "{text}"
    );
    let held = DirLock::acquire_with(dir.path(), true, Duration::from_secs(3600)).unwrap();
    assert_eq!(on_disk(dir.path()).unwrap().pid, std::process::id());
    let breaker = DirLock::acquire_with(dir.path(), true, Duration::from_secs(3600)).unwrap();
    let err = held.check_held().expect_err("its lock was broken");
    assert!(
        err.to_string().contains("lost its lock") && err.to_string().contains("took it over"),
        "{err}"
    );
    drop(held);
    assert_eq!(
        on_disk(dir.path()).map(|l| l.token),
        Some(breaker.holding.token.clone()),
        "a holder that lost the lock leaves the new holder's lease"
    );
}

/// Finding: the heartbeat thread ended for good on a token mismatch and the run went on
/// writing. It now records the loss, which `check_held` reports.
#[test]
fn the_heartbeat_finds_a_lost_lease() {
    let dir = tempfile::tempdir().unwrap();
    let lock = DirLock::acquire_with(dir.path(), false, Duration::from_millis(20)).unwrap();
    plant(dir.path(), &elsewhere("node-17", 4242, unix_now()));
    let deadline = Instant::now() + Duration::from_secs(60);
    while lock.holding.lost().is_none() {
        assert!(Instant::now() < deadline, "the heartbeat never noticed");
        std::thread::sleep(Duration::from_millis(10));
    }
    assert!(lock.check_held().is_err());
}

/// Finding: the heartbeat thread ended for good on a read error (an NFS `EIO`), and the run
/// went on writing while others saw its heartbeat stop. A failed beat is retried; several in
/// a row lose the lease, and the holder is told.
#[test]
fn a_heartbeat_read_error_is_retried_then_loses_the_lease() {
    let dir = tempfile::tempdir().unwrap();
    // Beats driven by hand: the thread's first is an hour away.
    let lock = DirLock::acquire_with(dir.path(), false, Duration::from_secs(3600)).unwrap();
    let path = dir.path().join(DirLock::FILE);
    let ours = read_lease(&path).unwrap().unwrap();
    let mut beating = ours.clone();
    // A directory at the lock's name: every read fails (EISDIR), as on a failing mount.
    let unreadable = || {
        fs::remove_file(&path).unwrap();
        fs::create_dir(&path).unwrap();
    };
    let readable = || {
        fs::remove_dir(&path).unwrap();
        fs::write(&path, serde_json::to_vec(&ours).unwrap()).unwrap();
    };
    unreadable();
    assert_eq!(lock.holding.beat(&mut beating), Beat::Failed);
    lock.check_held()
        .expect("one failed read while the lease was just confirmed is no loss");
    readable();
    assert_eq!(lock.holding.beat(&mut beating), Beat::Renewed);
    unreadable();
    for _ in 1..LOSE_BEATS {
        assert_eq!(lock.holding.beat(&mut beating), Beat::Failed);
    }
    assert_eq!(lock.holding.beat(&mut beating), Beat::Lost);
    let err = lock.check_held().expect_err("lost");
    assert!(
        err.to_string().contains("could not be read or renewed"),
        "{err}"
    );
    fs::remove_dir(&path).unwrap();
}

#[test]
fn a_link_at_the_lock_name_is_never_written_through() {
    let dir = tempfile::tempdir().unwrap();
    let target = dir.path().join("victim");
    fs::write(&target, b"precious").unwrap();
    #[cfg(unix)]
    {
        std::os::unix::fs::symlink(&target, dir.path().join(DirLock::FILE)).unwrap();
        // Not a lease: moved aside (the link, not its target) and made anew.
        let lock = DirLock::acquire(dir.path()).unwrap();
        assert_eq!(fs::read(&target).unwrap(), b"precious");
        assert!(!dir.path().join(DirLock::FILE).is_symlink());
        drop(lock);
    }
}

#[test]
fn a_watcher_reads_the_heartbeat_age_without_taking_the_lock() {
    let tmp = tempfile::tempdir().unwrap();
    assert_eq!(DirLock::heartbeat_age(tmp.path()), None);
    plant(tmp.path(), &lease(dead_pid(), unix_now() - 100.0));
    let age = DirLock::heartbeat_age(tmp.path()).unwrap();
    assert!((100.0..200.0).contains(&age), "{age}");
    assert!(age > DirLock::STALE_AFTER_S);
    std::fs::remove_file(tmp.path().join(DirLock::FILE)).unwrap();
    let held = DirLock::acquire(tmp.path()).unwrap();
    assert!(DirLock::heartbeat_age(tmp.path()).unwrap() < DirLock::STALE_AFTER_S);
    // Reading took nothing: the holder still holds it.
    held.check_held().unwrap();
}
