//! Helpers the CLI tests share.
#![allow(dead_code)]

use std::path::{Path, PathBuf};
use std::process::Output;

use serde_json::Value;

/// A tune directory's evaluation records by index, wall times removed (what two runs of the
/// same tune must agree on).
pub fn records(tune: &Path) -> Vec<Value> {
    let text = std::fs::read_to_string(tune.join("evaluations.jsonl")).unwrap();
    let mut records: Vec<Value> = text
        .lines()
        .map(|l| {
            let mut v: Value = serde_json::from_str(l).unwrap();
            v.as_object_mut().unwrap().remove("wall_s");
            v
        })
        .collect();
    records.sort_by_key(|r| r["index"].as_u64());
    records
}

/// `tests/fixtures/tiny-study.toml`: the study the CLI tests run (seconds).
pub fn tiny_study() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/fixtures/tiny-study.toml")
}

/// Asserts a command succeeded, printing its output when it did not.
pub fn assert_ok(o: &Output) {
    assert!(
        o.status.success(),
        "{}\n{}",
        String::from_utf8_lossy(&o.stdout),
        String::from_utf8_lossy(&o.stderr)
    );
}

/// A final run's `run.json` as a study writes it, for progress rows `records` whose run
/// reached the target at epoch `target` (counted from 1) if at all: the outcome's counters
/// are those of the target epoch's row, its curve ends at the last row's test success, and
/// the run took `wall_s` in all. A test that needs a record that disagrees with its curve
/// changes the returned record's fields.
pub fn run_record(
    seed: u64,
    config: gadrl_core::RunConfig,
    records: &[gadrl_core::EpochRecord],
    target: Option<usize>,
    wall_s: f64,
) -> gadrl_core::RunRecord {
    let at = target.map(|e| &records[e - 1]);
    gadrl_core::RunRecord {
        schema: gadrl_core::RUN_SCHEMA,
        gadrl_version: "0.1.0".into(),
        git_revision: None,
        seed,
        config,
        hyperparams: gadrl_core::Hyperparams::new(),
        task_set: gadrl_core::Hyperparams::new(),
        host: gadrl_core::Host::current(),
        outcome: gadrl_core::RunOutcome {
            epochs_to_target: target.map(|e| e as u32),
            epochs_run: records.len(),
            final_success_rate: records.last().map(|r| r.test_success_rate),
            episodes_to_target: at.map(|r| r.episodes),
            env_steps_to_target: at.map(|r| r.env_steps),
            wall_s_to_target: at.map(|r| r.wall_s),
            setup_s: 0.5,
            train_wall_s: records.last().map_or(0.0, |r| r.wall_s),
            train_env_s: 0.25,
            wall_s,
        },
        agent_file: None,
    }
}

/// Copies a directory tree.
pub fn copy_dir(from: &Path, to: &Path) {
    std::fs::create_dir_all(to).unwrap();
    for entry in std::fs::read_dir(from).unwrap() {
        let entry = entry.unwrap();
        let target = to.join(entry.file_name());
        if entry.file_type().unwrap().is_dir() {
            copy_dir(&entry.path(), &target);
        } else {
            std::fs::copy(entry.path(), &target).unwrap();
        }
    }
}
