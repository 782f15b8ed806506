//! A tune SIGKILLed in the middle of an evaluation and resumed ends exactly where an
//! uninterrupted run does, and no finished evaluation runs twice.

use std::path::Path;
use std::process::{Command, Stdio};
use std::time::{Duration, Instant};

use serde_json::Value;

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

/// The records by index, wall times removed.
fn records(out: &Path) -> Vec<Value> {
    let text = std::fs::read_to_string(out.join("tune/evaluations.jsonl")).unwrap();
    let mut records: Vec<Value> = text
        .lines()
        .map(|l| {
            let mut v: Value = serde_json::from_str(l).unwrap();
            v.as_object_mut().unwrap().remove("wall_s");
            v
        })
        .collect();
    records.sort_by_key(|r| r["index"].as_u64().unwrap());
    records
}

#[test]
fn killed_and_resumed_tune_matches_an_uninterrupted_one() {
    let dir = tempfile::tempdir().unwrap();
    std::fs::write(dir.path().join("t.toml"), CONFIG).unwrap();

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
    child.wait().unwrap();
    let before = records(&dir.path().join("killed"));
    assert!(
        before.len() < 90,
        "killed too late: {} records",
        before.len()
    );

    let status = gadrl(
        dir.path(),
        &["tune", "t.toml", "--out", "killed", "--resume"],
    )
    .stdout(Stdio::null())
    .status()
    .unwrap();
    assert!(status.success());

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

#[test]
fn resume_with_another_config_exits_2() {
    let dir = tempfile::tempdir().unwrap();
    let fast = CONFIG.replace("epoch_ms = 3", "epoch_ms = 0");
    std::fs::write(dir.path().join("a.toml"), &fast).unwrap();
    std::fs::write(
        dir.path().join("b.toml"),
        fast.replace("seed = 7", "seed = 8"),
    )
    .unwrap();
    assert!(gadrl(dir.path(), &["tune", "a.toml", "--out", "o"])
        .stdout(Stdio::null())
        .status()
        .unwrap()
        .success());
    let out = gadrl(dir.path(), &["tune", "b.toml", "--out", "o", "--resume"])
        .output()
        .unwrap();
    assert_eq!(
        out.status.code(),
        Some(2),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
}

#[test]
fn the_quickstart_prints_the_best_hyperparameters() {
    let dir = tempfile::tempdir().unwrap();
    let config = Path::new(env!("CARGO_MANIFEST_DIR")).join("configs/quickstart.toml");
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
        .join("results/quickstart/tune/best.json")
        .exists());
}
