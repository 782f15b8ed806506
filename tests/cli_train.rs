//! `gadrl train`: result files, and bad input rejected before anything is written.

use std::process::Command;

fn gadrl(args: &[&str]) -> std::process::Output {
    Command::new(env!("CARGO_BIN_EXE_gadrl"))
        .args(args)
        .output()
        .unwrap()
}

/// `gadrl train` of a tiny `ddpg_her` (hidden [8]) on point_reach into `out`, quiet, with
/// `extra` arguments.
fn train_point_reach(extra: &[&str], out: &str) -> std::process::Output {
    let mut args = vec![
        "train",
        "--task",
        "point_reach",
        "--agent",
        "ddpg_her",
        "--set",
        "hidden=[8]",
        "--quiet",
        "--out",
        out,
    ];
    args.extend_from_slice(extra);
    gadrl(&args)
}

fn read_json(path: &std::path::Path) -> serde_json::Value {
    serde_json::from_str(&std::fs::read_to_string(path).unwrap()).unwrap()
}

#[test]
fn train_writes_progress_run_and_agent() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().to_str().unwrap();
    let o = train_point_reach(
        &[
            "--set",
            "n_batches=2",
            "--set",
            "batch_size=16",
            "--task-set",
            "reward=dense",
            "--max-epochs",
            "2",
            "--seed",
            "4",
        ],
        out,
    );
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let run_dir = dir.path().join("ddpg_her/point_reach/seed-4");
    let csv = std::fs::read_to_string(run_dir.join("progress.csv")).unwrap();
    let lines: Vec<&str> = csv.lines().collect();
    assert_eq!(
        lines[0],
        "epoch,env_steps,episodes,gradient_steps,wall_s,env_s,test_success_rate,\
         test_mean_return,train_success_100,critic_loss,actor_loss,q_mean"
    );
    assert_eq!(lines.len(), 3, "{csv}");
    assert!(lines[2].starts_with("2,2000,40,40,"), "{csv}");
    // The agent's diagnostics: finite numbers; sparse rewards in [-1, 0] keep Q ≤ 0-ish and
    // the squared TD error non-negative.
    for line in &lines[1..] {
        let cells: Vec<f64> = line.split(',').map(|c| c.parse().unwrap()).collect();
        assert_eq!(cells.len(), 12, "{line}");
        // The last 100 training episodes' success rate: every epoch's 20 episodes ended.
        assert!((0.0..=1.0).contains(&cells[8]), "{line}");
        assert!(
            cells[9] >= 0.0 && cells[9..].iter().all(|v| v.is_finite()),
            "{line}"
        );
        // The envs' seconds are part of the run's.
        assert!((0.0..=cells[4] + 1e-3).contains(&cells[5]), "{line}");
    }
    let run: serde_json::Value = read_json(&run_dir.join("run.json"));
    assert_eq!(run["schema"], 2);
    assert_eq!(run["seed"], 4);
    assert_eq!(run["config"]["agent"]["hidden"], serde_json::json!([8]));
    assert_eq!(run["config"]["task"]["reward"], "dense");
    assert_eq!(run["hyperparams"]["n_batches"], 2);
    assert_eq!(run["outcome"]["epochs_run"], 2);
    assert!(run_dir.join("agent.json").exists());
}

#[test]
fn train_reports_the_papers_measures_at_the_target_epoch() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().to_str().unwrap();
    // Threshold 0: the first epoch reaches it.
    let o = train_point_reach(
        &[
            "--set",
            "n_batches=1",
            "--stop",
            "first_reach:0",
            "--max-epochs",
            "3",
        ],
        out,
    );
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let stdout = String::from_utf8_lossy(&o.stdout);
    assert!(
        stdout.contains("at epoch 1 (20 episodes, 1000 env steps, "),
        "{stdout}"
    );
    let run: serde_json::Value = serde_json::from_str(
        &std::fs::read_to_string(dir.path().join("ddpg_her/point_reach/seed-0/run.json")).unwrap(),
    )
    .unwrap();
    let outcome = &run["outcome"];
    assert_eq!(outcome["epochs_to_target"], 1);
    assert_eq!(outcome["episodes_to_target"], 20);
    assert_eq!(outcome["env_steps_to_target"], 1000);
    let (at, setup, all) = (
        outcome["wall_s_to_target"].as_f64().unwrap(),
        outcome["setup_s"].as_f64().unwrap(),
        outcome["wall_s"].as_f64().unwrap(),
    );
    // The running time is training and test only: setup is kept apart.
    assert!(at > 0.0 && setup >= 0.0 && at + setup <= all, "{outcome}");
}

#[test]
fn run_to_cap_records_full_curves_and_the_first_target_epoch() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().to_str().unwrap();
    let o = train_point_reach(
        &[
            "--set",
            "n_batches=1",
            "--stop",
            "consecutive:2:0",
            "--run-to-cap",
            "--max-epochs",
            "4",
        ],
        out,
    );
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let run_dir = dir.path().join("ddpg_her/point_reach/seed-0");
    let csv = std::fs::read_to_string(run_dir.join("progress.csv")).unwrap();
    assert_eq!(
        csv.lines().count(),
        5,
        "4 epochs, not stopped at the target: {csv}"
    );
    let run: serde_json::Value = read_json(&run_dir.join("run.json"));
    assert_eq!(
        run["outcome"]["epochs_to_target"], 2,
        "two epochs in a row ≥ 0"
    );
    assert_eq!(run["outcome"]["epochs_run"], 4);
    assert_eq!(run["config"]["trainer"]["run_to_cap"], true);
    assert_eq!(
        run["config"]["trainer"]["stop"],
        serde_json::json!({ "rule": "consecutive", "n": 2, "threshold": 0.0 })
    );
}

#[test]
fn an_earlier_run_is_kept_unless_forced() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().to_str().unwrap();
    let args = ["--set", "n_batches=1", "--max-epochs", "1"];
    assert!(train_point_reach(&args, out).status.success());
    let run_dir = dir.path().join("ddpg_her/point_reach/seed-0");
    let snapshot = |d: &std::path::Path| {
        ["progress.csv", "run.json", "agent.json"].map(|f| std::fs::read(d.join(f)).unwrap())
    };
    let before = snapshot(&run_dir);
    let again = train_point_reach(&["--set", "n_batches=2", "--max-epochs", "1"], out);
    assert_eq!(again.status.code(), Some(2));
    let err = String::from_utf8_lossy(&again.stderr);
    assert!(
        err.contains("--force") && err.contains("already holds a run"),
        "{err}"
    );
    assert_eq!(
        snapshot(&run_dir),
        before,
        "a refused run changed the directory"
    );

    let forced = ["--set", "n_batches=2", "--max-epochs", "1", "--force"];
    let o = train_point_reach(&forced, out);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let run: serde_json::Value = read_json(&run_dir.join("run.json"));
    assert_eq!(run["hyperparams"]["n_batches"], 2);
}

#[test]
fn a_run_directory_in_use_is_refused_naming_its_holder() {
    let dir = tempfile::tempdir().unwrap();
    let run_dir = dir.path().join("ddpg_her/point_reach/seed-0");
    std::fs::create_dir_all(&run_dir).unwrap();
    let _held = gadrl::core::DirLock::acquire(&run_dir).unwrap();
    let o = train_point_reach(&["--max-epochs", "1"], dir.path().to_str().unwrap());
    assert_eq!(o.status.code(), Some(2));
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(
        err.contains("in use by another gadrl process")
            && err.contains(&format!("pid {}", std::process::id())),
        "{err}"
    );
    assert!(!run_dir.join("progress.csv").exists());
}

#[test]
fn bad_train_input_exits_2_naming_it_and_writes_nothing() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("res");
    let cases: [(&[&str], &str); 6] = [
        (
            &[
                "--task",
                "point_reach",
                "--agent",
                "ddpg_her",
                "--set",
                "polyakk=0.5",
            ],
            "polyakk",
        ),
        (
            &[
                "--task",
                "point_reach",
                "--agent",
                "ddpg_her",
                "--set",
                "gamma=1.5",
            ],
            "gamma",
        ),
        (
            &["--task", "point_reach", "--agent", "ppo_nope"],
            "ppo_nope",
        ),
        (
            &[
                "--task",
                "point_reach",
                "--agent",
                "ddpg",
                "--task-set",
                "dim=0",
            ],
            "dim",
        ),
        (
            &[
                "--task",
                "point_reach",
                "--agent",
                "ddpg_her",
                "--stop",
                "consecutive:0:1.0",
            ],
            "stop",
        ),
        (
            &[
                "--task",
                "point_reach",
                "--agent",
                "ddpg_her",
                "--set",
                "workers=0",
            ],
            "workers",
        ),
    ];
    for (args, key) in cases {
        let mut all = vec!["train"];
        all.extend_from_slice(args);
        all.extend_from_slice(&["--out", out.to_str().unwrap()]);
        let o = gadrl(&all);
        let err = String::from_utf8_lossy(&o.stderr);
        assert_eq!(o.status.code(), Some(2), "{args:?}: {err}");
        assert!(err.contains(key), "{args:?}: {err}");
        assert!(!out.exists(), "{args:?} wrote results");
    }
}

/// Runs `gadrl golden record --task point_reach ARGS --out DIR` and reads `DIR/FILE`.
fn golden_point_reach(args: &[&str], dir: &std::path::Path, file: &str) -> serde_json::Value {
    let mut all = vec!["golden", "record", "--task", "point_reach"];
    all.extend_from_slice(args);
    all.extend_from_slice(&["--out", dir.to_str().unwrap()]);
    let o = gadrl(&all);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    serde_json::from_str(&std::fs::read_to_string(dir.join(file)).unwrap()).unwrap()
}

#[test]
fn golden_record_writes_the_trajectory_layout() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().to_str().unwrap();
    let doc = golden_point_reach(
        &["--seeds", "2,5", "--steps", "7"],
        dir.path(),
        "point_reach.json",
    );
    assert_eq!(doc["schema"], 1);
    let runs = doc["runs"].as_array().unwrap();
    assert_eq!(runs.len(), 2);
    assert_eq!(runs[1]["seed"], 5);
    assert_eq!(runs[0]["steps"].as_array().unwrap().len(), 7);
    assert_eq!(runs[0]["actions"].as_array().unwrap().len(), 7);
    assert_eq!(
        runs[0]["reset"]["observation"],
        serde_json::json!([0.0, 0.0, 0.0])
    );
    let bad = gadrl(&["golden", "record", "--task", "nope", "--out", out]);
    assert_eq!(bad.status.code(), Some(2));
}

#[test]
fn golden_record_with_the_expert_follows_it_to_the_goal() {
    let dir = tempfile::tempdir().unwrap();
    let doc = golden_point_reach(
        &["--seeds", "3", "--actions", "expert"],
        dir.path(),
        "point_reach.expert.json",
    );
    assert_eq!(doc["actions"], "expert");
    let steps = doc["runs"][0]["steps"].as_array().unwrap();
    assert_eq!(steps.len(), 50);
    assert_eq!(steps.last().unwrap()["is_success"], true);
    assert!(!dir.path().join("point_reach.json").exists());
}
