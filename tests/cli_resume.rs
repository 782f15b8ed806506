//! A tune SIGKILLed in the middle of an evaluation and resumed ends exactly where an
//! uninterrupted run does, and no finished evaluation runs twice.

use std::path::Path;
use std::process::{Command, Stdio};
use std::time::{Duration, Instant};

use serde_json::Value;

mod common;

/// The records of the tune in `<out>/tune`.
fn records(out: &Path) -> Vec<Value> {
    common::records(&out.join("tune"))
}

const CONFIG: &str = r#"
[tune]
name = "resume"
seed = 7
optimizer = { type = "ga", population = 10, generations = 8 }
max_epochs = 30
space = "paper6"
threads = 2

[objective]
type = "synthetic_epochs"
epoch_ms = 3
"#;

fn gadrl(dir: &Path, args: &[&str]) -> Command {
    let mut c = Command::new(env!("CARGO_BIN_EXE_gadrl"));
    c.current_dir(dir).args(args).arg("--quiet");
    c
}

/// The asynchronous steady state on one slot (deterministic: one candidate in flight).
const ASYNC_CONFIG: &str = r#"
[tune]
name = "resume-async"
seed = 7
optimizer = { type = "ga", scheme = "steady_state_async", population = 10, generations = 8 }
max_epochs = 30
space = "paper6"
threads = 1

[objective]
type = "synthetic_epochs"
epoch_ms = 3
"#;

#[test]
fn killed_and_resumed_tune_matches_an_uninterrupted_one() {
    kill_and_resume(CONFIG);
}

#[test]
fn killed_and_resumed_asynchronous_tune_matches_an_uninterrupted_one() {
    kill_and_resume(ASYNC_CONFIG);
}

/// SIGKILLs the tune `config` after 35 of its 90 records, resumes it, and compares with an
/// uninterrupted run.
/// Whether `pid` has exited and waits to be reaped (`Z` in `/proc/<pid>/stat`).
fn is_zombie(pid: u32) -> bool {
    std::fs::read_to_string(format!("/proc/{pid}/stat"))
        .ok()
        .and_then(|s| {
            s.rfind(')')
                .and_then(|i| s[i + 1..].split_whitespace().next().map(|st| st == "Z"))
        })
        .unwrap_or(false)
}

fn kill_and_resume(config: &str) {
    let dir = tempfile::tempdir().unwrap();
    std::fs::write(dir.path().join("t.toml"), config).unwrap();

    let status = gadrl(dir.path(), &["tune", "t.toml", "--out", "full"])
        .stdout(Stdio::null())
        .status()
        .unwrap();
    assert!(status.success());

    let log = dir.path().join("killed/tune/evaluations.jsonl");
    let mut child = gadrl(dir.path(), &["tune", "t.toml", "--out", "killed"])
        .stdout(Stdio::null())
        .spawn()
        .unwrap();
    let start = Instant::now();
    loop {
        let lines = std::fs::read_to_string(&log).map_or(0, |t| t.lines().count());
        if lines >= 35 {
            break;
        }
        assert!(
            child.try_wait().unwrap().is_none(),
            "the tune finished before the kill"
        );
        assert!(start.elapsed() < Duration::from_secs(60), "no progress");
        std::thread::sleep(Duration::from_millis(5));
    }
    child.kill().unwrap(); // SIGKILL
                           // Not reaped before the resume: a killed holder stays a zombie until its parent waits
                           // (under a slow or absent init, for long), and the resume must follow it at once.
    let pid = child.id();
    let start = Instant::now();
    while !is_zombie(pid) {
        assert!(start.elapsed() < Duration::from_secs(60), "never a zombie");
        std::thread::sleep(Duration::from_millis(5));
    }
    let before = records(&dir.path().join("killed"));
    assert!(
        before.len() < 90,
        "killed too late: {} records",
        before.len()
    );

    let resume = gadrl(
        dir.path(),
        &["tune", "t.toml", "--out", "killed", "--resume"],
    )
    .stdout(Stdio::null())
    .output()
    .unwrap();
    child.wait().unwrap();
    assert!(
        resume.status.success(),
        "{}",
        String::from_utf8_lossy(&resume.stderr)
    );

    let (full, resumed) = (
        records(&dir.path().join("full")),
        records(&dir.path().join("killed")),
    );
    let indices: Vec<u64> = resumed
        .iter()
        .map(|r| r["index"].as_u64().unwrap())
        .collect();
    let mut unique = indices.clone();
    unique.dedup();
    assert_eq!(indices, unique, "an evaluation ran twice");
    assert_eq!(resumed.len(), full.len());
    assert_eq!(resumed, full);
    for r in &before {
        assert!(resumed.contains(r), "a finished record changed: {r}");
    }
    let best =
        |d: &str| std::fs::read_to_string(dir.path().join(d).join("tune/best.json")).unwrap();
    assert_eq!(best("full"), best("killed"));
}

#[test]
fn a_fresh_tune_refuses_a_directory_holding_one() {
    let dir = tempfile::tempdir().unwrap();
    std::fs::write(
        dir.path().join("t.toml"),
        CONFIG.replace("epoch_ms = 3", "epoch_ms = 0"),
    )
    .unwrap();
    assert!(gadrl(dir.path(), &["tune", "t.toml", "--out", "o"])
        .stdout(Stdio::null())
        .status()
        .unwrap()
        .success());
    let out = gadrl(dir.path(), &["tune", "t.toml", "--out", "o"])
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(2));
    // A finished tune resumes to the same end without evaluating anything.
    let before = std::fs::read(dir.path().join("o/tune/evaluations.jsonl")).unwrap();
    assert!(
        gadrl(dir.path(), &["tune", "t.toml", "--out", "o", "--resume"])
            .stdout(Stdio::null())
            .status()
            .unwrap()
            .success()
    );
    let after = std::fs::read(dir.path().join("o/tune/evaluations.jsonl")).unwrap();
    assert_eq!(before, after);
}

/// Runs `gadrl tune FILE --out o [--resume]` in `dir` and returns its output.
fn tune_out(dir: &Path, file: &str, resume: bool) -> std::process::Output {
    let mut args = vec!["tune", file, "--out", "o"];
    if resume {
        args.push("--resume");
    }
    gadrl(dir, &args).output().unwrap()
}

#[test]
fn resuming_a_finished_tune_leaves_every_file_byte_identical() {
    let dir = tempfile::tempdir().unwrap();
    std::fs::write(
        dir.path().join("t.toml"),
        CONFIG.replace("epoch_ms = 3", "epoch_ms = 0"),
    )
    .unwrap();
    assert!(tune_out(dir.path(), "t.toml", false).status.success());
    let files = ["best.json", "state.json", "evaluations.jsonl"];
    let read = |f: &str| std::fs::read(dir.path().join("o/tune").join(f)).unwrap();
    let before: Vec<Vec<u8>> = files.iter().map(|f| read(f)).collect();
    // Fitnesses such as 1/11 must survive the JSON round trip exactly.
    assert!(String::from_utf8_lossy(&before[0]).contains("\"fitness\""));
    assert!(tune_out(dir.path(), "t.toml", true).status.success());
    for (f, b) in files.iter().zip(&before) {
        assert_eq!(&read(f), b, "{f} changed on resume");
    }
}

#[test]
fn a_second_writer_of_a_tune_directory_exits_2_naming_the_holder() {
    let dir = tempfile::tempdir().unwrap();
    std::fs::write(
        dir.path().join("t.toml"),
        CONFIG.replace("epoch_ms = 3", "epoch_ms = 40"),
    )
    .unwrap();
    let mut first = gadrl(dir.path(), &["tune", "t.toml", "--out", "o"])
        .stdout(Stdio::null())
        .spawn()
        .unwrap();
    let log = dir.path().join("o/tune/evaluations.jsonl");
    let start = Instant::now();
    while std::fs::read_to_string(&log).map_or(0, |t| t.lines().count()) < 2 {
        assert!(start.elapsed() < Duration::from_secs(60), "no progress");
        std::thread::sleep(Duration::from_millis(5));
    }
    let second = tune_out(dir.path(), "t.toml", true);
    let fresh = tune_out(dir.path(), "t.toml", false);
    let still_running = first.try_wait().unwrap().is_none();
    first.kill().unwrap();
    first.wait().unwrap();
    assert!(
        still_running,
        "the first tune ended before the second tried"
    );
    let err = String::from_utf8_lossy(&second.stderr);
    assert_eq!(second.status.code(), Some(2), "{err}");
    assert!(
        err.contains("in use by another gadrl process")
            && err.contains(&format!("pid {}", first.id())),
        "{err}"
    );
    assert_eq!(fresh.status.code(), Some(2));
    // Nothing was appended twice.
    let indices: Vec<u64> = records(&dir.path().join("o"))
        .iter()
        .map(|r| r["index"].as_u64().unwrap())
        .collect();
    let mut unique = indices.clone();
    unique.dedup();
    assert_eq!(indices, unique);
}

#[test]
fn resume_checks_the_records_without_a_state_and_the_log_against_the_state() {
    let dir = tempfile::tempdir().unwrap();
    let fast = CONFIG.replace("epoch_ms = 3", "epoch_ms = 0");
    std::fs::write(dir.path().join("a.toml"), &fast).unwrap();
    std::fs::write(
        dir.path().join("b.toml"),
        fast.replace("seed = 7", "seed = 8"),
    )
    .unwrap();
    std::fs::write(
        dir.path().join("c.toml"),
        fast.replace("population = 10", "population = 12"),
    )
    .unwrap();
    assert!(tune_out(dir.path(), "a.toml", false).status.success());
    let tune = dir.path().join("o/tune");

    // A different config names the first key that differs.
    for (file, key) in [
        ("c.toml", "tune.optimizer.population"),
        ("b.toml", "tune.seed"),
    ] {
        let out = tune_out(dir.path(), file, true);
        let err = String::from_utf8_lossy(&out.stderr);
        assert_eq!(out.status.code(), Some(2), "{err}");
        assert!(err.contains(key), "{file}: {err}");
    }

    // Without state.json the records are checked against what the config asks for.
    let state = std::fs::read(tune.join("state.json")).unwrap();
    std::fs::remove_file(tune.join("state.json")).unwrap();
    let log = std::fs::read(tune.join("evaluations.jsonl")).unwrap();
    let out = tune_out(dir.path(), "b.toml", true);
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(2), "{err}");
    assert!(err.contains("evaluation #"), "{err}");
    assert_eq!(std::fs::read(tune.join("evaluations.jsonl")).unwrap(), log);
    // With the right config it resumes from the records alone.
    assert!(tune_out(dir.path(), "a.toml", true).status.success());

    // A log that lost its last records (a crash before they reached the disk) beside a
    // newer state: replayed from the first batch, ending with the same records.
    let whole = records(&dir.path().join("o"));
    let text = std::fs::read_to_string(tune.join("evaluations.jsonl")).unwrap();
    let kept: Vec<&str> = text.lines().take(whole.len() - 3).collect();
    std::fs::write(tune.join("evaluations.jsonl"), kept.join("\n") + "\n").unwrap();
    let out = tune_out(dir.path(), "a.toml", true);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    assert_eq!(records(&dir.path().join("o")), whole);

    // A state that counts records beside a missing log is refused.
    std::fs::write(tune.join("state.json"), &state).unwrap();
    std::fs::remove_file(tune.join("evaluations.jsonl")).unwrap();
    let out = tune_out(dir.path(), "a.toml", true);
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(2), "{err}");
    assert!(err.contains("evaluations.jsonl"), "{err}");
}

/// A tiny space (3 bits: 8 genomes) makes the GA breed the same genomes again and again: a
/// cache hit keeps the status of the record it copies, and a pruned bound is never the best.
#[test]
fn cache_hits_keep_the_pruned_status_and_the_best_is_measured() {
    let dir = tempfile::tempdir().unwrap();
    let config = r#"
[tune]
name = "cache"
seed = 1
optimizer = { type = "ga", population = 6, generations = 12, children_per_generation = 4 }
max_epochs = 30
space = [{ key = "polyak", low = 0.0, high = 0.999, bits = 3 }, { key = "gamma", low = 0.0, high = 0.999, bits = 3 }]

[objective]
type = "synthetic_epochs"
"#;
    std::fs::write(dir.path().join("t.toml"), config).unwrap();
    let out = tune_out(dir.path(), "t.toml", false);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let all = records(&dir.path().join("o"));
    let by_index = |i: u64| all.iter().find(|r| r["index"] == i).unwrap();
    let (mut hits, mut pruned_hits) = (0, 0);
    for r in &all {
        if let Some(of) = r.get("cached_of").and_then(Value::as_u64) {
            hits += 1;
            let source = by_index(of);
            assert_eq!(
                r["status"], source["status"],
                "#{} copies #{of}",
                r["index"]
            );
            assert_eq!(r["fitness"], source["fitness"]);
            pruned_hits += usize::from(r["status"]["kind"] == "pruned");
        }
    }
    assert!(hits > 0, "no cache hits in {} records", all.len());
    assert!(pruned_hits > 0, "no pruned record was copied");
    let best: Value = serde_json::from_str(
        &std::fs::read_to_string(dir.path().join("o/tune/best.json")).unwrap(),
    )
    .unwrap();
    let chosen = by_index(best["index"].as_u64().unwrap());
    assert_eq!(chosen["status"]["kind"], "ok");
    assert_eq!(best["fitness"], chosen["fitness"]);
    assert_eq!(best["seeds"], chosen["seeds"]);
}

#[test]
fn the_synthetic_ga_prints_the_best_hyperparameters() {
    let dir = tempfile::tempdir().unwrap();
    let config = Path::new(env!("CARGO_MANIFEST_DIR")).join("configs/synthetic-ga.toml");
    let out = Command::new(env!("CARGO_BIN_EXE_gadrl"))
        .current_dir(dir.path())
        .args(["tune", config.to_str().unwrap(), "--quiet"])
        .output()
        .unwrap();
    assert!(out.status.success());
    let text = String::from_utf8_lossy(&out.stdout);
    for key in [
        "polyak",
        "gamma",
        "critic_lr",
        "actor_lr",
        "random_eps",
        "noise_eps",
    ] {
        assert!(text.contains(&format!("  {key} = ")), "{text}");
    }
    assert!(text.contains("330 evaluations"), "{text}");
    assert!(dir
        .path()
        .join("results/synthetic-ga/tune/best.json")
        .exists());
}

/// Records before the checkpoint are checked like those after it: an edited hyperparameter
/// or seed list, or an index the config never asks, is refused (exit 2, naming the record)
/// and every file is left as it was — never resumed over as if it were this tune's. A record
/// of a late batch edited is refused before the replay of the batches before it writes a
/// checkpoint (it rewrote `state.json` and `best.json` first).
#[test]
fn records_inside_the_checkpoint_are_checked_against_their_candidates() {
    for (config, name) in [(CONFIG, "sync"), (ASYNC_CONFIG, "async")] {
        let dir = tempfile::tempdir().unwrap();
        let fast = config.replace("epoch_ms = 3", "epoch_ms = 0");
        std::fs::write(dir.path().join("a.toml"), &fast).unwrap();
        assert!(tune_out(dir.path(), "a.toml", false).status.success());
        let tune = dir.path().join("o/tune");
        let log_path = tune.join("evaluations.jsonl");
        let original = std::fs::read_to_string(&log_path).unwrap();
        let state: Value =
            serde_json::from_str(&std::fs::read_to_string(tune.join("state.json")).unwrap())
                .unwrap();
        assert!(state["evaluations"].as_u64().unwrap() >= 4, "{name}");
        let last = original
            .lines()
            .map(|l| serde_json::from_str::<Value>(l).unwrap())
            .filter(|r| r["cached_of"].is_null())
            .map(|r| r["index"].as_u64().unwrap())
            .max()
            .unwrap();
        assert!(
            last >= 10,
            "{name}: the last record is past the first batch"
        );
        let others = ["state.json", "best.json"].map(|f| (f, std::fs::read(tune.join(f)).unwrap()));
        type Edit = fn(&mut Value);
        let polyak: Edit = |r| r["hyperparams"]["polyak"] = Value::from(0.123);
        let edits: Vec<(&str, u64, Edit, &str)> = vec![
            ("polyak", 2, polyak, "hyperparams"),
            ("late polyak", last, polyak, "hyperparams"),
            (
                "seeds",
                2,
                |r| r["seeds"] = serde_json::json!([1, 2]),
                "seeds",
            ),
            ("index", 2, |r| r["index"] = Value::from(999), "#999"),
        ];
        for (what, index, edit, expect) in edits {
            if name == "async" && what.contains("polyak") {
                // The asynchronous scheme's asks follow the arrival order only its checkpoint
                // knows: its records before the checkpoint are checked for seeds and index.
                continue;
            }
            let mut lines: Vec<Value> = original
                .lines()
                .map(|l| serde_json::from_str(l).unwrap())
                .collect();
            let target = lines
                .iter_mut()
                .find(|r| r["index"] == index && r["cached_of"].is_null())
                .unwrap_or_else(|| panic!("{name}: record #{index}"));
            edit(target);
            let edited: String = lines.iter().map(|l| format!("{l}\n")).collect();
            std::fs::write(&log_path, &edited).unwrap();
            let out = tune_out(dir.path(), "a.toml", true);
            let err = String::from_utf8_lossy(&out.stderr);
            assert_eq!(out.status.code(), Some(2), "{name} {what}: {err}");
            assert!(err.contains(expect), "{name} {what}: {err}");
            assert_eq!(
                std::fs::read_to_string(&log_path).unwrap(),
                edited,
                "{name} {what}: a refused resume changed the log"
            );
            for (f, bytes) in &others {
                assert!(
                    std::fs::read(tune.join(f)).unwrap() == *bytes,
                    "{name} {what}: a refused resume rewrote {f}"
                );
            }
        }
        std::fs::write(&log_path, &original).unwrap();
        assert!(
            tune_out(dir.path(), "a.toml", true).status.success(),
            "{name}"
        );
    }
}

/// A tune started by another gadrl version is not resumed (its records would mix two
/// versions' results): exit 2 naming both, nothing changed.
#[test]
fn a_tune_of_another_gadrl_version_is_not_resumed() {
    let dir = tempfile::tempdir().unwrap();
    let fast = CONFIG.replace("epoch_ms = 3", "epoch_ms = 0");
    std::fs::write(dir.path().join("a.toml"), &fast).unwrap();
    assert!(tune_out(dir.path(), "a.toml", false).status.success());
    let state_path = dir.path().join("o/tune/state.json");
    let mut state: Value =
        serde_json::from_str(&std::fs::read_to_string(&state_path).unwrap()).unwrap();
    state["gadrl_version"] = Value::from("0.0.9");
    let text = serde_json::to_string_pretty(&state).unwrap();
    std::fs::write(&state_path, &text).unwrap();
    let out = tune_out(dir.path(), "a.toml", true);
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(2), "{err}");
    assert!(
        err.contains("gadrl 0.0.9") && err.contains(env!("CARGO_PKG_VERSION")),
        "{err}"
    );
    assert_eq!(std::fs::read_to_string(&state_path).unwrap(), text);
}

/// A tune directory locked by a driver on another host (a login node that crashed, say: its
/// lease is left on the shared filesystem) is refused, naming the holder and the way out;
/// `--break-lock` takes it. Leftover job files of an earlier tune stop a fresh tune.
#[test]
fn a_lock_from_another_host_needs_break_lock_and_leftover_job_files_stop_a_fresh_tune() {
    let dir = tempfile::tempdir().unwrap();
    let fast = CONFIG.replace("epoch_ms = 3", "epoch_ms = 0");
    std::fs::write(dir.path().join("a.toml"), &fast).unwrap();
    assert!(tune_out(dir.path(), "a.toml", false).status.success());
    let tune = dir.path().join("o/tune");
    let lease = serde_json::json!({
        "host": "login-7", "pid": 4242, "process_start": null, "gadrl": "0.1.0",
        "token": "x", "heartbeat_unix": 1.0e9
    });
    std::fs::write(tune.join(".gadrl.lock"), lease.to_string()).unwrap();
    let out = tune_out(dir.path(), "a.toml", true);
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(2), "{err}");
    assert!(
        err.contains("pid 4242 on login-7") && err.contains("--break-lock"),
        "{err}"
    );
    let out = gadrl(
        dir.path(),
        &["tune", "a.toml", "--out", "o", "--resume", "--break-lock"],
    )
    .output()
    .unwrap();
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(out.status.success(), "{err}");
    assert!(
        err.contains("breaking the lock") && err.contains("login-7"),
        "{err}"
    );
    assert!(
        !tune.join(".gadrl.lock").exists(),
        "the lock is released at the end"
    );

    // An earlier tune's job files, its log and state gone: a fresh tune refuses them.
    std::fs::create_dir_all(tune.join("records")).unwrap();
    std::fs::write(tune.join("records/0.json"), b"{}").unwrap();
    for f in ["evaluations.jsonl", "state.json", "best.json"] {
        std::fs::remove_file(tune.join(f)).unwrap();
    }
    let out = tune_out(dir.path(), "a.toml", false);
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(2), "{err}");
    assert!(err.contains("job files of an earlier tune"), "{err}");
    assert!(!tune.join("evaluations.jsonl").exists());
}

/// A tune whose lock is taken from it while it runs (a `--break-lock` on another host, say)
/// stops writing and ends with an error that says so, leaving the new holder's lease; once
/// that holder is gone, a resume continues the tune to its end.
#[test]
fn a_tune_that_loses_its_lock_stops_writing_and_resumes() {
    let dir = tempfile::tempdir().unwrap();
    // Slow enough that it runs when its lease is replaced, short enough to resume to its end.
    let config = CONFIG
        .replace("epoch_ms = 3", "epoch_ms = 40")
        .replace("generations = 8", "generations = 2");
    std::fs::write(dir.path().join("t.toml"), config).unwrap();
    let first = gadrl(dir.path(), &["tune", "t.toml", "--out", "o"])
        .stdout(Stdio::null())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    let tune = dir.path().join("o/tune");
    let log = tune.join("evaluations.jsonl");
    let start = Instant::now();
    while std::fs::read_to_string(&log).map_or(0, |t| t.lines().count()) < 2 {
        assert!(start.elapsed() < Duration::from_secs(120), "no progress");
        std::thread::sleep(Duration::from_millis(5));
    }
    let lease = serde_json::json!({
        "host": "login-7", "pid": 4242, "process_start": null, "gadrl": "0.1.0",
        "token": "taken", "heartbeat_unix": 1.0e9
    })
    .to_string();
    std::fs::write(tune.join(".gadrl.lock"), &lease).unwrap();
    let at_theft = std::fs::read_to_string(&log).unwrap().lines().count();
    let out = first.wait_with_output().unwrap();
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(!out.status.success(), "it ran on without its lock: {err}");
    assert!(
        err.contains("lost its lock") && err.contains("login-7"),
        "{err}"
    );
    // At most the evaluation being written when the lease was replaced got in.
    let after = std::fs::read_to_string(&log).unwrap().lines().count();
    assert!(
        after <= at_theft + 1,
        "{after} records, {at_theft} at the theft"
    );
    assert_eq!(
        std::fs::read_to_string(tune.join(".gadrl.lock")).unwrap(),
        lease,
        "the new holder's lease is left alone"
    );
    std::fs::remove_file(tune.join(".gadrl.lock")).unwrap();
    let out = tune_out(dir.path(), "t.toml", true);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
}
