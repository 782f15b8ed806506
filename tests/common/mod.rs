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
