//! `gadrl tune` with the `train` objective: a diverging candidate becomes a failed
//! evaluation and the tune goes on.

use std::process::{Command, Output};

/// Runs `gadrl tune` on `config` with `extra` flags, results in `<dir>/out`.
fn tune(config: &str, extra: &[&str]) -> (tempfile::TempDir, Output) {
    let dir = tempfile::tempdir().unwrap();
    let file = dir.path().join("tune.toml");
    std::fs::write(&file, config).unwrap();
    let out = Command::new(env!("CARGO_BIN_EXE_gadrl"))
        .arg("tune")
        .arg(&file)
        .args(extra)
        .arg("--out")
        .arg(dir.path().join("out"))
        .output()
        .unwrap();
    (dir, out)
}

/// Asserts the command succeeded, showing its stderr if not.
fn assert_ok(out: &Output) {
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
}

fn read_json(path: &std::path::Path) -> serde_json::Value {
    serde_json::from_str(&std::fs::read_to_string(path).unwrap()).unwrap()
}

/// The records of the tune in `<dir>/out/tune`, in file order.
fn records(dir: &std::path::Path) -> Vec<serde_json::Value> {
    std::fs::read_to_string(dir.join("out/tune/evaluations.jsonl"))
        .unwrap()
        .lines()
        .map(|l| serde_json::from_str(l).unwrap())
        .collect()
}

#[test]
fn a_diverging_candidate_is_a_failed_evaluation_and_the_tune_goes_on() {
    let (dir, out) = tune(
        r#"
[tune]
name = "diverge"
optimizer = { type = "grid", points = 2 }
max_epochs = 2
space = [{ key = "critic_lr", low = 1e-3, high = 1e30, scale = "log" }]

[objective]
type = "train"
n_test_episodes = 2
task = { type = "point_reach" }
agent = { type = "ddpg_her", hidden = [8], batch_size = 16, n_batches = 2 }
"#,
        &["--quiet"],
    );
    assert_ok(&out);
    let records = records(dir.path());
    assert_eq!(records.len(), 2);
    let status = |lr_high: bool| {
        records
            .iter()
            .find(|r| (r["hyperparams"]["critic_lr"].as_f64().unwrap() > 1.0) == lr_high)
            .map(|r| r["status"]["kind"].as_str().unwrap().to_string())
            .unwrap()
    };
    assert_eq!(status(true), "failed");
    assert_eq!(status(false), "ok");
    let failed = records
        .iter()
        .find(|r| r["status"]["kind"] == "failed")
        .unwrap();
    let reason = failed["status"]["reason"].as_str().unwrap();
    assert!(reason.contains("diverged"), "{reason}");
    assert!(failed["fitness"].is_null());
    // The ok one trained its epochs and has a per-epoch curve.
    let ok = records
        .iter()
        .find(|r| r["status"]["kind"] == "ok")
        .unwrap();
    assert_eq!(ok["runs"][0]["success"].as_array().unwrap().len(), 2);
}

/// Every key of the space must name a field of the agent, and both ends of every range must
/// be values the agent accepts: refused with the key path, before anything is written.
#[test]
fn a_space_the_agent_cannot_take_exits_2_naming_it() {
    for (space, names) in [
        (
            r#"[{ key = "polyakk", low = 0.5, high = 1.0 }]"#,
            ["space[0].key", "polyakk"],
        ),
        (
            r#"[{ key = "gamma", low = 0.9, high = 1.5 }]"#,
            ["space[0].high", "gamma"],
        ),
        (
            r#"[{ key = "polyak", low = -0.5, high = 0.9 }]"#,
            ["space[0].low", "polyak"],
        ),
    ] {
        let config = format!(
            "[tune]\noptimizer = {{ type = \"random_search\", evaluations = 2 }}\nspace = {space}\n\n\
             [objective]\ntype = \"train\"\ntask = {{ type = \"point_reach\" }}\n\
             agent = {{ type = \"ddpg_her\" }}\n"
        );
        let (dir, out) = tune(&config, &[]);
        assert_eq!(out.status.code(), Some(2), "{space}");
        let err = String::from_utf8_lossy(&out.stderr);
        assert!(names.iter().all(|n| err.contains(n)), "{space}: {err}");
        assert!(!dir.path().join("out").exists());
    }
}

/// The paper's own space holds learning rates of 0 (they train nothing): a `paper6` tune of
/// the real agent must run to its end, each evaluation ok or a failed one with its reason.
#[test]
fn a_paper6_tune_of_ddpg_her_runs_to_the_end() {
    let (dir, out) = tune(
        r#"
[tune]
name = "paper6"
seed = 3
optimizer = { type = "ga", population = 4, generations = 1, children_per_generation = 2 }
max_epochs = 2
space = "paper6"
threads = 1

[objective]
type = "train"
n_test_episodes = 2
task = { type = "point_reach" }
agent = { type = "ddpg_her", hidden = [8], batch_size = 16, n_batches = 2 }
"#,
        &["--quiet"],
    );
    assert_ok(&out);
    assert_eq!(records(dir.path()).len(), 6, "4 + 2 evaluations");
    let best = read_json(&dir.path().join("out/tune/best.json"));
    assert_eq!(best["finished"], true);
    assert_eq!(best["seeds"].as_array().map(Vec::len), Some(1));
}

/// best.json records the seeds of its evaluation: `gadrl train` with those seeds and its
/// hyperparameters reproduces the evaluation's curve exactly.
#[test]
fn gadrl_train_reproduces_the_best_evaluation_from_best_json() {
    let (dir, out) = tune(
        r#"
[tune]
name = "reproduce"
seed = 5
optimizer = { type = "random_search", evaluations = 2 }
max_epochs = 3
space = [{ key = "polyak", low = 0.5, high = 0.9 }, { key = "gamma", low = 0.9, high = 0.99 }]
threads = 1

[objective]
type = "train"
task = { type = "point_reach" }
agent = { type = "ddpg_her", hidden = [16], batch_size = 32, n_batches = 4 }
"#,
        &["--quiet"],
    );
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let tune_dir = dir.path().join("out/tune");
    let best: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(tune_dir.join("best.json")).unwrap())
            .unwrap();
    let index = best["index"].as_u64().unwrap();
    let text = std::fs::read_to_string(tune_dir.join("evaluations.jsonl")).unwrap();
    let record: serde_json::Value = text
        .lines()
        .map(|l| serde_json::from_str::<serde_json::Value>(l).unwrap())
        .find(|r| r["index"] == index)
        .unwrap();
    let seed = best["seeds"][0].as_u64().unwrap().to_string();
    let mut args: Vec<String> = [
        "train",
        "--task",
        "point_reach",
        "--agent",
        "ddpg_her",
        "--max-epochs",
        "3",
        "--quiet",
        "--seed",
        &seed,
        "--set",
        "hidden=[16]",
        "--set",
        "batch_size=32",
        "--set",
        "n_batches=4",
    ]
    .map(String::from)
    .to_vec();
    for (k, v) in best["hyperparams"].as_object().unwrap() {
        args.extend(["--set".to_string(), format!("{k}={v}")]);
    }
    args.extend([
        "--out".to_string(),
        dir.path().join("train").display().to_string(),
    ]);
    let o = Command::new(env!("CARGO_BIN_EXE_gadrl"))
        .args(&args)
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let csv = std::fs::read_to_string(dir.path().join(format!(
        "train/ddpg_her/point_reach/seed-{seed}/progress.csv"
    )))
    .unwrap();
    // progress.csv's success and return columns against the record's per-epoch curves.
    for (column, curve) in [(6, "success"), (7, "return")] {
        let trained: Vec<f64> = csv
            .lines()
            .skip(1)
            .map(|l| l.split(',').nth(column).unwrap().parse().unwrap())
            .collect();
        let recorded: Vec<f64> = record["runs"][0][curve]
            .as_array()
            .unwrap()
            .iter()
            .map(|v| v.as_f64().unwrap())
            .collect();
        assert_eq!(trained, recorded, "{curve}");
    }
}

/// The GA tunes PPO too: a space over `learning_rate` and `clip_range` on dense point_reach
/// runs to its end, every evaluation measured, and the records hold values inside the space.
#[test]
fn a_tune_of_ppo_over_learning_rate_and_clip_range_runs_to_the_end() {
    let (dir, out) = tune(
        r#"
[tune]
name = "ppo"
seed = 2
optimizer = { type = "ga", population = 4, generations = 1, children_per_generation = 2 }
max_epochs = 2
space = [
  { key = "learning_rate", low = 1e-4, high = 3e-3, bits = 6, scale = "log" },
  { key = "clip_range", low = 0.1, high = 0.3, bits = 5 },
]
threads = 1

[objective]
type = "train"
n_test_episodes = 2
task = { type = "point_reach", reward = "dense" }
agent = { type = "ppo", hidden = [8], n_steps = 64, batch_size = 32, n_epochs = 2 }
"#,
        &["--quiet"],
    );
    assert_ok(&out);
    let records = records(dir.path());
    assert_eq!(records.len(), 6, "4 + 2 evaluations");
    for r in &records {
        assert_eq!(r["status"]["kind"], "ok", "{r}");
        let lr = r["hyperparams"]["learning_rate"].as_f64().unwrap();
        let clip = r["hyperparams"]["clip_range"].as_f64().unwrap();
        assert!((1e-4..=3e-3 + 1e-12).contains(&lr), "{lr}");
        assert!((0.1..=0.3 + 1e-12).contains(&clip), "{clip}");
    }
    let best = read_json(&dir.path().join("out/tune/best.json"));
    assert_eq!(best["finished"], true);
}
