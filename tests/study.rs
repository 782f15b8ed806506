//! `gadrl run` end to end on a tiny study (two tasks, the GA, random search at the same
//! budget and a fixed baseline, two seeds): the tables agree with the runs' own files, a
//! SIGKILL and `--resume` change nothing, and bad input stops it before any unit runs.

use std::path::{Path, PathBuf};
use std::process::{Command, Output, Stdio};
use std::time::{Duration, Instant};

use serde_json::Value;

mod common;
use common::records;

fn config() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/fixtures/tiny-study.toml")
}

fn gadrl(args: &[&str]) -> Command {
    let mut c = Command::new(env!("CARGO_BIN_EXE_gadrl"));
    c.args(args).arg("--quiet");
    c
}

fn run(out: &Path, extra: &[&str]) -> Output {
    let config = config();
    let mut args = vec![
        "run",
        config.to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
    ];
    args.extend_from_slice(extra);
    gadrl(&args).output().unwrap()
}

fn assert_ok(o: &Output) {
    assert!(
        o.status.success(),
        "{}\n{}",
        String::from_utf8_lossy(&o.stdout),
        String::from_utf8_lossy(&o.stderr)
    );
}

/// A CSV file as rows of (header → cell).
fn csv(path: &Path) -> Vec<Vec<(String, String)>> {
    let text = std::fs::read_to_string(path).unwrap();
    let mut lines = text.lines();
    let header: Vec<String> = lines.next().unwrap().split(',').map(String::from).collect();
    lines
        .map(|l| {
            header
                .iter()
                .cloned()
                .zip(l.split(',').map(String::from))
                .collect()
        })
        .collect()
}

fn cell<'a>(row: &'a [(String, String)], key: &str) -> &'a str {
    &row.iter().find(|(k, _)| k == key).unwrap().1
}

/// The progress.csv rows of a run: (epoch, episodes, env_steps, wall_s, success).
fn progress(dir: &Path) -> Vec<(u32, u64, u64, f64, f64)> {
    let text = std::fs::read_to_string(dir.join("progress.csv")).unwrap();
    text.lines()
        .skip(1)
        .map(|l| {
            let c: Vec<&str> = l.split(',').collect();
            (
                c[0].parse().unwrap(),
                c[2].parse().unwrap(),
                c[1].parse().unwrap(),
                c[4].parse().unwrap(),
                c[6].parse().unwrap(),
            )
        })
        .collect()
}

#[test]
fn the_tables_are_the_runs_and_a_killed_study_resumes_to_the_same_result() {
    let dir = tempfile::tempdir().unwrap();
    let whole = dir.path().join("whole");
    assert_ok(&run(&whole, &["--jobs", "2"]));
    let report = whole.join("report");

    // Every run's row is what its progress.csv says at the first epoch with success ≥ 0.3.
    let runs = csv(&report.join("runs.csv"));
    assert_eq!(runs.len(), 3 * 2 * 2, "methods × tasks × seeds");
    let mut reached_any = false;
    for row in &runs {
        let run_dir = whole
            .join(cell(row, "method"))
            .join(cell(row, "task"))
            .join(format!("seed-{}", cell(row, "seed")));
        let rows = progress(&run_dir);
        assert_eq!(rows.len(), 5, "final runs go to the cap: {run_dir:?}");
        match rows.iter().find(|r| r.4 >= 0.3) {
            Some(&(epoch, episodes, steps, wall, _)) => {
                reached_any = true;
                assert_eq!(cell(row, "status"), "reached");
                assert_eq!(cell(row, "epochs_to_target"), epoch.to_string());
                assert_eq!(cell(row, "episodes_to_target"), episodes.to_string());
                assert_eq!(cell(row, "env_steps_to_target"), steps.to_string());
                let w: f64 = cell(row, "wall_s_to_target").parse().unwrap();
                assert!((w - wall).abs() < 1e-9, "{w} vs {wall}");
            }
            None => assert_eq!(cell(row, "status"), "never"),
        }
    }
    assert!(
        reached_any,
        "the tiny study should reach its target somewhere"
    );

    // The epochs table's mean and counts are those of the runs.
    for row in csv(&report.join("measure-epochs.csv")) {
        let epochs: Vec<f64> = runs
            .iter()
            .filter(|r| {
                cell(r, "method") == cell(&row, "method") && cell(r, "task") == cell(&row, "task")
            })
            .filter_map(|r| cell(r, "epochs_to_target").parse().ok())
            .collect();
        assert_eq!(cell(&row, "reached"), epochs.len().to_string());
        assert_eq!(cell(&row, "never"), (2 - epochs.len()).to_string());
        if !epochs.is_empty() {
            let mean = epochs.iter().sum::<f64>() / epochs.len() as f64;
            let got: f64 = cell(&row, "mean").parse().unwrap();
            assert!((got - mean).abs() < 1e-12, "{row:?}");
        }
    }
    // Tuned methods record their choice; final seeds are not tuning seeds.
    let manifest: Value =
        serde_json::from_slice(&std::fs::read(whole.join("experiment.json")).unwrap()).unwrap();
    assert_eq!(manifest["final_seeds"], serde_json::json!([0, 1]));
    for m in ["GA+DDPG+HER", "RS+DDPG+HER"] {
        let tune = whole.join(m).join("point_reach/tune");
        let chosen: Value =
            serde_json::from_slice(&std::fs::read(tune.join("chosen.json")).unwrap()).unwrap();
        let gamma = chosen["hyperparams"]["gamma"].as_f64().unwrap();
        for seed in 0..2 {
            let run: Value = serde_json::from_slice(
                &std::fs::read(
                    whole
                        .join(m)
                        .join(format!("aubo_reach_random/seed-{seed}/run.json")),
                )
                .unwrap(),
            )
            .unwrap();
            assert_eq!(
                run["config"]["agent"]["gamma"].as_f64(),
                Some(gamma),
                "tune_on applies everywhere"
            );
        }
        let records = records(&tune);
        assert_eq!(records.len(), 14, "equal budgets");
        for r in &records {
            for s in r["seeds"].as_array().unwrap() {
                assert!(s.as_u64().unwrap() > 1, "a tuning seed is a final seed");
            }
        }
    }
    for task in ["point_reach", "aubo_reach_random"] {
        assert!(report.join(format!("success-{task}.svg")).exists());
    }

    // SIGKILL in the middle of the GA's tune, then --resume: the same tables (running
    // times aside) and the same evaluations.
    let killed = dir.path().join("killed");
    let config = config();
    let mut child = gadrl(&[
        "run",
        config.to_str().unwrap(),
        "--out",
        killed.to_str().unwrap(),
        "--jobs",
        "2",
    ])
    .stdout(Stdio::null())
    .stderr(Stdio::null())
    .spawn()
    .unwrap();
    let log = killed.join("GA+DDPG+HER/point_reach/tune/evaluations.jsonl");
    let start = Instant::now();
    while std::fs::read_to_string(&log).map_or(0, |t| t.lines().count()) < 5 {
        assert!(start.elapsed() < Duration::from_secs(120), "no progress");
        assert!(
            child.try_wait().unwrap().is_none(),
            "the study ended before the kill"
        );
        std::thread::sleep(Duration::from_millis(5));
    }
    child.kill().unwrap();
    child.wait().unwrap();
    assert!(!killed.join("report").exists());
    assert_ok(&run(&killed, &["--resume", "--jobs", "2"]));
    for m in ["GA+DDPG+HER", "RS+DDPG+HER"] {
        let tune = format!("{m}/point_reach/tune");
        assert_eq!(
            records(&whole.join(&tune)),
            records(&killed.join(&tune)),
            "{m}"
        );
    }
    for table in [
        "runs.csv",
        "measure-epochs.csv",
        "measure-episodes.csv",
        "measure-env_steps.csv",
        "hyperparams.csv",
    ] {
        let strip = |p: &Path| -> Vec<Vec<(String, String)>> {
            csv(p)
                .into_iter()
                .map(|r| {
                    r.into_iter()
                        .filter(|(k, _)| k != "wall_s_to_target")
                        .collect()
                })
                .collect()
        };
        assert_eq!(
            strip(&report.join(table)),
            strip(&killed.join("report").join(table)),
            "{table}"
        );
    }
}

/// Ctrl-C (SIGINT) in the middle: the study exits 130 with every finished evaluation
/// recorded, and `--resume` ends where an uninterrupted run does.
#[test]
fn ctrl_c_exits_resumable() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("interrupted");
    let config = config();
    let child = gadrl(&[
        "run",
        config.to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
        "--jobs",
        "2",
    ])
    .stdout(Stdio::null())
    .stderr(Stdio::piped())
    .spawn()
    .unwrap();
    let log = out.join("GA+DDPG+HER/point_reach/tune/evaluations.jsonl");
    let start = Instant::now();
    while std::fs::read_to_string(&log).map_or(0, |t| t.lines().count()) < 3 {
        assert!(start.elapsed() < Duration::from_secs(120), "no progress");
        std::thread::sleep(Duration::from_millis(5));
    }
    let kill = Command::new("kill")
        .args(["-INT", &child.id().to_string()])
        .status()
        .unwrap();
    assert!(kill.success());
    let o = child.wait_with_output().unwrap();
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(130), "{err}");
    assert!(err.contains("--resume"), "{err}");
    let text = std::fs::read_to_string(&log).unwrap();
    assert!(text.ends_with('\n'), "a record was cut");
    let before = text.lines().count();
    assert_ok(&run(&out, &["--resume", "--jobs", "2"]));
    let after = records(&out.join("GA+DDPG+HER/point_reach/tune"));
    assert_eq!(after.len(), 14);
    assert!(before <= 14);
    let whole = dir.path().join("whole");
    assert_ok(&run(&whole, &["--jobs", "2"]));
    assert_eq!(records(&whole.join("GA+DDPG+HER/point_reach/tune")), after);
}

#[test]
fn bad_input_exits_2_before_any_unit_starts() {
    let base = std::fs::read_to_string(config()).unwrap();
    let cases = [
        (
            base.replace("type = \"aubo_reach_random\"", "type = \"no_such_task\""),
            "no_such_task",
        ),
        (base.replacen("polyak = 0.8", "polyakk = 0.8", 1), "polyakk"),
        (
            base.replace("tune_on = \"point_reach\"", "tune_on = \"fetch_nowhere\""),
            "fetch_nowhere",
        ),
        (base.replace("key = \"gamma\"", "key = \"gama\""), "gama"),
    ];
    for (text, needle) in cases {
        assert_ne!(text, base, "the case must change the config ({needle})");
        let dir = tempfile::tempdir().unwrap();
        let file = dir.path().join("bad.toml");
        std::fs::write(&file, text).unwrap();
        let out = dir.path().join("out");
        let o = gadrl(&[
            "run",
            file.to_str().unwrap(),
            "--out",
            out.to_str().unwrap(),
        ])
        .output()
        .unwrap();
        let err = String::from_utf8_lossy(&o.stderr);
        assert_eq!(o.status.code(), Some(2), "{needle}: {err}");
        assert!(err.contains(needle), "{needle}: {err}");
        assert!(!out.exists(), "{needle}: nothing may be written");
    }
}
