//! Helpers the CLI tests share.
#![allow(dead_code)]

use std::path::Path;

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
