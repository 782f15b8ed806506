//! `gadrl run FILE --estimate`: it prices the tiny study close to what running it then costs,
//! writes nothing to `--out`, and bad input exits 2 as `gadrl run` does.

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

use serde_json::Value;

mod common;
use common::{assert_ok, tiny_study as config};

fn gadrl(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_gadrl"))
        .args(args)
        .output()
        .unwrap()
}

fn json(path: &Path) -> Value {
    serde_json::from_str(&std::fs::read_to_string(path).unwrap()).unwrap()
}

/// Every `name` file under `dir`, at any depth.
fn files_named(dir: &Path, name: &str, found: &mut Vec<PathBuf>) {
    for entry in std::fs::read_dir(dir).unwrap() {
        let path = entry.unwrap().path();
        if path.is_dir() {
            files_named(&path, name, found);
        } else if path.file_name().is_some_and(|n| n == name) {
            found.push(path);
        }
    }
}

/// The core-seconds a study spent training: its final runs' setup and epochs, its tunes'
/// evaluations and its re-evaluation runs (all run one at a time, with `--jobs 1`).
fn core_seconds_spent(out: &Path) -> (f64, usize) {
    let (mut total, mut runs) = (0.0, 0);
    let mut found = Vec::new();
    files_named(out, "run.json", &mut found);
    for path in &found {
        let o = &json(path)["outcome"];
        total += o["setup_s"].as_f64().unwrap() + o["train_wall_s"].as_f64().unwrap();
        runs += 1;
    }
    for (name, per_line) in [("evaluations.jsonl", false), ("reevaluations.jsonl", true)] {
        let mut found = Vec::new();
        files_named(out, name, &mut found);
        for path in &found {
            for line in std::fs::read_to_string(path).unwrap().lines() {
                let v: Value = serde_json::from_str(line).unwrap();
                total += if per_line {
                    let o = &v["outcome"]["Ok"];
                    let records = o["records"].as_array().unwrap();
                    o["setup_s"].as_f64().unwrap()
                        + records.last().unwrap()["wall_s"].as_f64().unwrap()
                } else {
                    v["wall_s"].as_f64().unwrap()
                };
                runs += 1;
            }
        }
    }
    (total, runs)
}

#[test]
fn the_estimate_is_within_a_factor_of_two_of_what_the_study_then_costs() {
    let tmp = tempfile::tempdir().unwrap();
    let out = tmp.path().join("study");
    let estimate_json = tmp.path().join("estimate.json");
    let config = config();
    let o = gadrl(&[
        "run",
        config.to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
        "--estimate",
        "--jobs",
        "1",
        "--slots",
        "8",
        "--estimate-json",
        estimate_json.to_str().unwrap(),
    ]);
    assert_ok(&o);
    assert!(!out.exists(), "--estimate writes nothing to --out");
    let stdout = String::from_utf8_lossy(&o.stdout);
    for expected in [
        "total core-h",
        "GA+DDPG+HER",
        "aubo_reach_random",
        "wall time at --jobs 1",
        "wall time at 8 Slurm slots",
        "assumptions:",
    ] {
        assert!(stdout.contains(expected), "`{expected}` in\n{stdout}");
    }
    let stderr = String::from_utf8_lossy(&o.stderr);
    assert_eq!(
        stderr.matches("measuring ").count(),
        2,
        "one line per distinct (task, agent) pair: {stderr}"
    );

    let e = json(&estimate_json);
    assert_eq!(e["pairs"].as_array().unwrap().len(), 2);
    assert_eq!(
        e["rows"].as_array().unwrap().len(),
        6,
        "3 methods × 2 tasks"
    );
    let total = &e["total_core_s"];
    let (low, high, mid) = (
        total["low"].as_f64().unwrap(),
        total["high"].as_f64().unwrap(),
        total["mid"].as_f64().unwrap(),
    );
    assert!(0.0 < low && low < high, "{total}");
    let at_slots = e["wall_s_at_slots"]["mid"].as_f64().unwrap();
    assert!((at_slots * 8.0 - mid).abs() < 1e-9 * mid.max(1.0));

    let o = gadrl(&[
        "run",
        config.to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
        "--jobs",
        "1",
        "--quiet",
    ]);
    assert_ok(&o);
    let (spent, runs) = core_seconds_spent(&out);
    // 12 final runs, 28 evaluations, 2 re-evaluation runs.
    assert_eq!(runs, 42);
    let ratio = mid / spent;
    eprintln!(
        "predicted {low:.2}–{high:.2} core-s (midpoint {mid:.2}), spent {spent:.2}: ratio {ratio:.2}"
    );
    assert!(
        (0.5..=2.0).contains(&ratio),
        "predicted {mid} core-s, the study spent {spent}"
    );
}

#[test]
fn a_bad_estimate_exits_2_and_writes_nothing() {
    let tmp = tempfile::tempdir().unwrap();
    let out = tmp.path().join("study");
    let bad = tmp.path().join("bad.toml");
    let text = std::fs::read_to_string(config()).unwrap();
    std::fs::write(&bad, text.replace("seeds = 2", "seeds = 0")).unwrap();
    let config = config();
    let cases: [Vec<&str>; 3] = [
        vec!["run", bad.to_str().unwrap(), "--estimate"],
        vec![
            "run",
            config.to_str().unwrap(),
            "--estimate",
            "--slots",
            "0",
        ],
        vec!["run", config.to_str().unwrap(), "--estimate", "--resume"],
    ];
    for args in cases {
        let mut args = args;
        args.extend(["--out", out.to_str().unwrap()]);
        let o = gadrl(&args);
        assert_eq!(
            o.status.code(),
            Some(2),
            "{args:?}: {}",
            String::from_utf8_lossy(&o.stderr)
        );
        assert!(!out.exists(), "{args:?} wrote to --out");
    }
    let o = gadrl(&["run", config.to_str().unwrap(), "--slots", "4"]);
    assert_eq!(o.status.code(), Some(2), "--slots needs --estimate");
}
