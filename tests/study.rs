//! `gadrl run` end to end on a tiny study (two tasks, the GA, random search at the same
//! budget and a fixed baseline, two seeds): the tables agree with the runs' own files, a
//! SIGKILL and `--resume` change nothing, and bad input stops it before any unit runs.

use std::path::{Path, PathBuf};
use std::process::{Command, Output, Stdio};
use std::time::{Duration, Instant};

use serde_json::Value;

mod common;
use common::{assert_ok, records, tiny_study as config};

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
    // Both sessions are on record: the killed one without an end, the resume finished; the
    // report lists them with the commit and machine.
    let sessions: Vec<Value> = std::fs::read_to_string(killed.join("sessions.jsonl"))
        .unwrap()
        .lines()
        .map(|l| serde_json::from_str(l).unwrap())
        .collect();
    let events: Vec<&str> = sessions
        .iter()
        .map(|s| s["event"].as_str().unwrap())
        .collect();
    assert_eq!(events, ["start", "start", "end"], "{sessions:?}");
    assert_eq!(sessions[0]["resume"], false);
    assert_eq!(sessions[1]["resume"], true);
    assert_eq!(sessions[2]["outcome"], "finished");
    assert!(sessions[1]["command"]
        .as_array()
        .unwrap()
        .iter()
        .any(|a| a == "--resume"));
    assert!(sessions[1]["machine"]["logical_cores"].as_u64().unwrap() >= 1);
    let text = std::fs::read_to_string(killed.join("report/report.md")).unwrap();
    assert!(
        text.contains("Produced by 2 `gadrl run` sessions"),
        "{text}"
    );
    assert!(text.contains("no end recorded (killed"), "{text}");
    assert!(text.contains("finished after"), "{text}");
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
    let sessions = std::fs::read_to_string(out.join("sessions.jsonl")).unwrap();
    let last: Value = serde_json::from_str(sessions.lines().last().unwrap()).unwrap();
    assert_eq!(last["event"], "end", "{sessions}");
    assert_eq!(last["outcome"], "cancelled", "{sessions}");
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
        // Names are directories: too long for one, or one directory on a case-insensitive
        // filesystem (checked before any unit runs, not when its files are written).
        (
            base.replace(
                "name = \"RS+DDPG+HER\"",
                &format!("name = \"{}\"", "m".repeat(300)),
            ),
            "at most 100 characters",
        ),
        (
            base.replace("name = \"RS+DDPG+HER\"", "name = \"ga+ddpg+her\""),
            "compared without case",
        ),
        // Errors inside a method's tune name the method and the key where it was written.
        (
            base.replace(
                "population = 4, generations = 1",
                "population = 0, generations = 1",
            ),
            "method[1].tune.optimizer.population",
        ),
        (
            base.replacen(
                "key = \"gamma\", low = 0.9",
                "key = \"gamma\", low = nan",
                1,
            ),
            "method[1].tune.space[0].low",
        ),
        // More candidates to re-evaluate than the tune asks (GA: 4 + 1 generation of 2).
        (
            base.replace("reevaluate_top = 2", "reevaluate_top = 40"),
            "method[1].tune.reevaluate_top",
        ),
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

/// `--out` naming a directory of someone else's files (one of them `report/report.md`, which
/// a study writes) is refused before anything is written: before, the study ran and
/// replaced that file.
#[test]
fn a_new_study_refuses_a_non_empty_directory_that_is_not_a_study() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("mine");
    std::fs::create_dir_all(out.join("report")).unwrap();
    std::fs::write(out.join("report/report.md"), "my notes\n").unwrap();
    let o = run(&out, &[]);
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(2), "{err}");
    assert!(err.contains("not empty"), "{err}");
    assert_eq!(
        std::fs::read_to_string(out.join("report/report.md")).unwrap(),
        "my notes\n"
    );
    assert_eq!(std::fs::read_dir(&out).unwrap().count(), 1, "nothing added");
}

/// A tiny study of a fast baseline (A2C) with an env-step budget beside the same agent
/// without one. An epoch is 20 episodes × 50 steps on point_reach, 20 × 200 on
/// aubo_reach_random (A2C: one worker, one env, so exactly that many env steps).
const BUDGET_STUDY: &str = r#"
[experiment]
name = "budget"
seeds = 1
max_epochs = 2
n_test_episodes = 1
stop = { rule = "first_reach", threshold = 0.3 }

[[task]]
env = { type = "point_reach" }

[[task]]
env = { type = "aubo_reach_random" }

[[method]]
name = "A2C"
agent = { type = "a2c", hidden = [16] }
max_env_steps = 4_500
max_env_steps_per_task = { aubo_reach_random = 8_001 }

[[method]]
name = "capped"
agent = { type = "a2c", hidden = [16] }
"#;

/// Writes `text` as an experiment file in `dir` and runs it into `dir/out`.
fn run_text(dir: &Path, text: &str) -> (Output, PathBuf) {
    let file = dir.join("study.toml");
    std::fs::write(&file, text).unwrap();
    let out = dir.join("out");
    let o = gadrl(&[
        "run",
        file.to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
    ])
    .output()
    .unwrap();
    (o, out)
}

#[test]
fn a_method_with_an_env_step_budget_runs_its_final_runs_to_the_budgets_epochs() {
    let dir = tempfile::tempdir().unwrap();
    let (o, out) = run_text(dir.path(), BUDGET_STUDY);
    assert_ok(&o);
    let manifest: Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("experiment.json")).unwrap())
            .unwrap();
    // (method, task, epochs, budget, steps per epoch): ceil(4,500 / 1,000) = 5,
    // ceil(8,001 / 4,000) = 3; without a budget the experiment's 2.
    let expected = [
        (0, "point_reach", 5, Some(4_500), Some(1_000)),
        (0, "aubo_reach_random", 3, Some(8_001), Some(4_000)),
        (1, "point_reach", 2, None, None),
        (1, "aubo_reach_random", 2, None, None),
    ];
    for (m, task, epochs, budget, steps) in expected {
        let t = if task == "point_reach" { 0 } else { 1 };
        let method = &manifest["methods"][m];
        let cap = &method["final_caps"][t];
        assert_eq!(cap["max_epochs"], epochs, "{cap}");
        assert_eq!(cap["max_env_steps"].as_u64(), budget, "{cap}");
        assert_eq!(cap["steps_per_epoch"].as_u64(), steps, "{cap}");

        let run_dir = out
            .join(method["name"].as_str().unwrap())
            .join(task)
            .join("seed-0");
        let rows = csv(&run_dir.join("progress.csv"));
        assert_eq!(rows.len(), epochs as usize, "{run_dir:?}");
        let last = rows.last().unwrap();
        assert_eq!(cell(last, "epoch"), epochs.to_string());
        let env_steps: u64 = cell(last, "env_steps").parse().unwrap();
        let per_epoch = if t == 0 { 1_000 } else { 4_000 };
        assert_eq!(env_steps, epochs * per_epoch, "{run_dir:?}");
        if let Some(budget) = budget {
            assert!(
                env_steps >= budget && env_steps < budget + per_epoch,
                "{env_steps} steps for a budget of {budget}"
            );
        }
        let record: Value =
            serde_json::from_str(&std::fs::read_to_string(run_dir.join("run.json")).unwrap())
                .unwrap();
        assert_eq!(record["config"]["trainer"]["max_epochs"], epochs);
        assert_eq!(record["outcome"]["epochs_run"], epochs);
    }
}

#[test]
fn a_bad_env_step_budget_exits_2_naming_the_key() {
    let budget = "max_env_steps = 4_500\nmax_env_steps_per_task = { aubo_reach_random = 8_001 }";
    assert!(BUDGET_STUDY.contains(budget));
    let cases = [
        ("max_env_steps = 0", "`method[0].max_env_steps`"),
        ("max_env_steps = -5", "method[0].max_env_steps"),
        // Beyond any budget, and a budget of more epochs than any cap.
        (
            "max_env_steps = 100_000_000_000_000",
            "`method[0].max_env_steps`",
        ),
        ("max_env_steps = 1_000_000_000", "`method[0].max_env_steps`"),
        (
            "max_env_steps_per_task = { point_reach = 0 }",
            "method[0].max_env_steps_per_task",
        ),
        ("max_env_steps_per_task = { nowhere = 1_000 }", "nowhere"),
        ("max_env_step = 1_000", "max_env_step"),
    ];
    for (lines, needle) in cases {
        let dir = tempfile::tempdir().unwrap();
        let (o, out) = run_text(dir.path(), &BUDGET_STUDY.replace(budget, lines));
        let err = String::from_utf8_lossy(&o.stderr);
        assert_eq!(o.status.code(), Some(2), "{lines}: {err}");
        assert!(err.contains(needle), "{lines}: no `{needle}` in {err}");
        assert!(!out.exists(), "{lines}: nothing may be written");
    }
}

/// Two tasks share the tune on `point_reach`, `aubo_reach` is tuned on itself
/// (`tune_separately`); a second method is untuned with its own agent settings on
/// `aubo_reach` (`agent_on`), and the tuned method has some too.
const SEPARATE_STUDY: &str = r#"
[experiment]
name = "separate"
seeds = 1
max_epochs = 2
n_test_episodes = 2
stop = { rule = "first_reach", threshold = 0.3 }

[[task]]
env = { type = "point_reach" }

[[task]]
env = { type = "point_reach" }
name = "other_reach"

[[task]]
env = { type = "aubo_reach" }

[[method]]
name = "tuned"
agent = { type = "ddpg_her", hidden = [16], n_cycles = 2 }
agent_on = { "aubo_reach" = { polyak = 0.9, gamma = 0.5 } }
tune = { optimizer = { type = "random_search", evaluations = 3 }, space = [{ key = "gamma", low = 0.9, high = 0.99, resolution = 0.001 }], max_epochs = 2, tune_on = "point_reach", tune_separately = ["aubo_reach"] }

[[method]]
name = "paper"
agent = { type = "ddpg_her", hidden = [16], n_cycles = 2 }
agent_on = { "aubo_reach" = { gamma = 0.949, polyak = 0.924 } }
paper_row = "GA+DDPG+HER"
"#;

fn json_file(path: &Path) -> Value {
    let text = std::fs::read_to_string(path).unwrap_or_else(|e| panic!("{path:?}: {e}"));
    serde_json::from_str(&text).unwrap()
}

#[test]
fn a_task_tuned_separately_gets_its_own_tune_and_agent_on_reaches_only_its_task() {
    let dir = tempfile::tempdir().unwrap();
    let (o, out) = run_text(dir.path(), SEPARATE_STUDY);
    assert_ok(&o);

    // Two tunes of `tuned`: the tune_on task's and aubo_reach's own; none on other_reach.
    let tune = |task: &str| out.join("tuned").join(task).join("tune");
    assert!(tune("point_reach").join("chosen.json").exists());
    assert!(tune("aubo_reach").join("chosen.json").exists());
    assert!(
        !tune("other_reach").exists(),
        "other_reach uses point_reach's tune"
    );
    assert!(
        !out.join("paper/aubo_reach/tune").exists(),
        "paper is not tuned"
    );
    assert_eq!(records(&tune("point_reach")).len(), 3);
    assert_eq!(records(&tune("aubo_reach")).len(), 3, "the same budget");
    // The same evaluation seeds on both (one tune seed drives every tune).
    assert_eq!(
        records(&tune("point_reach"))[0]["seeds"],
        records(&tune("aubo_reach"))[0]["seeds"]
    );
    // The separate tune's base agent is the method's agent on its task.
    let base = |task: &str| {
        json_file(&tune(task).join("state.json"))["config"]["objective"]["agent"].clone()
    };
    assert_eq!(base("aubo_reach")["polyak"].as_f64(), Some(0.9));
    assert_eq!(base("point_reach")["polyak"].as_f64(), Some(0.95));

    let chosen = |task: &str| json_file(&tune(task).join("chosen.json"))["hyperparams"].clone();
    let run =
        |method: &str, task: &str| json_file(&out.join(method).join(task).join("seed-0/run.json"));
    for (task, tuned_on) in [
        ("point_reach", "point_reach"),
        ("other_reach", "point_reach"),
        ("aubo_reach", "aubo_reach"),
    ] {
        let r = run("tuned", task);
        assert_eq!(r["hyperparams"], chosen(tuned_on), "tuned on {task}");
        assert_eq!(
            r["config"]["agent"]["gamma"],
            chosen(tuned_on)["gamma"],
            "{task}"
        );
    }
    // agent_on on the tuned method: its polyak there, its gamma overridden by the tune.
    assert_eq!(
        run("tuned", "aubo_reach")["config"]["agent"]["polyak"].as_f64(),
        Some(0.9)
    );
    assert_eq!(
        run("tuned", "other_reach")["config"]["agent"]["polyak"].as_f64(),
        Some(0.95)
    );
    // agent_on on the untuned method: on aubo_reach only.
    let paper = run("paper", "aubo_reach");
    assert_eq!(paper["config"]["agent"]["gamma"].as_f64(), Some(0.949));
    assert_eq!(paper["config"]["agent"]["polyak"].as_f64(), Some(0.924));
    assert_eq!(paper["hyperparams"], serde_json::json!({}));
    for task in ["point_reach", "other_reach"] {
        let agent = &run("paper", task)["config"]["agent"];
        assert_eq!(agent["gamma"].as_f64(), Some(0.98), "{task}");
        assert_eq!(agent["polyak"].as_f64(), Some(0.95), "{task}");
    }

    // The manifest records both.
    let manifest = json_file(&out.join("experiment.json"));
    assert_eq!(
        manifest["methods"][0]["tune"]["separately"],
        serde_json::json!(["aubo_reach"])
    );
    assert_eq!(
        manifest["methods"][1]["agent_on"]["aubo_reach"],
        serde_json::json!({ "gamma": 0.949, "polyak": 0.924 })
    );
    assert_eq!(manifest["methods"][1]["paper_row"], "GA+DDPG+HER");

    // The report loads both tunes, in task order.
    let study = gadrl::report::Study::load(&out).unwrap();
    let tunes: Vec<(&str, &str)> = study
        .tunes
        .iter()
        .map(|t| (t.method.as_str(), t.task.as_str()))
        .collect();
    assert_eq!(tunes, [("tuned", "point_reach"), ("tuned", "aubo_reach")]);
    assert!(study.tunes.iter().all(|t| t.chosen.is_some()));
    let tuned_on: Vec<String> = csv(&out.join("report/hyperparams.csv"))
        .iter()
        .map(|r| cell(r, "tuned_on").to_string())
        .collect();
    assert!(tuned_on.contains(&"aubo_reach".to_string()), "{tuned_on:?}");
    assert!(
        tuned_on.contains(&"point_reach".to_string()),
        "{tuned_on:?}"
    );

    // A final run cut short uses whatever its own tune chose: give aubo_reach's tune another
    // choice and run the two final runs again on --resume.
    let mut other = json_file(&tune("aubo_reach").join("chosen.json"));
    other["hyperparams"]["gamma"] = serde_json::json!(0.912345);
    std::fs::write(
        tune("aubo_reach").join("chosen.json"),
        serde_json::to_string(&other).unwrap(),
    )
    .unwrap();
    for task in ["aubo_reach", "other_reach"] {
        std::fs::remove_file(out.join("tuned").join(task).join("seed-0/run.json")).unwrap();
    }
    let file = dir.path().join("study.toml");
    let o = gadrl(&[
        "run",
        file.to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
        "--resume",
    ])
    .output()
    .unwrap();
    assert_ok(&o);
    let aubo = run("tuned", "aubo_reach");
    assert_eq!(aubo["hyperparams"]["gamma"].as_f64(), Some(0.912345));
    assert_eq!(aubo["config"]["agent"]["gamma"].as_f64(), Some(0.912345));
    assert_eq!(
        run("tuned", "other_reach")["hyperparams"],
        chosen("point_reach")
    );
}

#[test]
fn bad_tune_separately_agent_on_and_paper_row_exit_2_naming_the_key() {
    let separately = "tune_separately = [\"aubo_reach\"]";
    let agent_on = "agent_on = { \"aubo_reach\" = { gamma = 0.949, polyak = 0.924 } }";
    let row = "paper_row = \"GA+DDPG+HER\"";
    for needle in [separately, agent_on, row] {
        assert!(SEPARATE_STUDY.contains(needle), "{needle}");
    }
    let cases = [
        (
            SEPARATE_STUDY.replace(", tune_on = \"point_reach\"", ""),
            "`method[0].tune.tune_separately`",
        ),
        (
            SEPARATE_STUDY.replace(separately, "tune_separately = [\"nowhere\"]"),
            "`method[0].tune.tune_separately[0]`: `nowhere`",
        ),
        (
            SEPARATE_STUDY.replace(
                separately,
                "tune_separately = [\"aubo_reach\", \"aubo_reach\"]",
            ),
            "`method[0].tune.tune_separately[1]`",
        ),
        (
            SEPARATE_STUDY.replace(separately, "tune_separately = [\"point_reach\"]"),
            "`method[0].tune.tune_separately[0]`",
        ),
        (
            SEPARATE_STUDY.replace(agent_on, "agent_on = { \"nowhere\" = { gamma = 0.9 } }"),
            "`method[1].agent_on.\"nowhere\"`",
        ),
        (
            SEPARATE_STUDY.replace(agent_on, "agent_on = { \"aubo_reach\" = { gama = 0.9 } }"),
            "`method[1].agent_on.\"aubo_reach\".gama`",
        ),
        (
            SEPARATE_STUDY.replace(
                agent_on,
                "agent_on = { \"aubo_reach\" = { gamma = \"high\" } }",
            ),
            "`method[1].agent_on.\"aubo_reach\".gamma`",
        ),
        (
            SEPARATE_STUDY.replace(agent_on, "agent_on = { \"aubo_reach\" = { gamma = 1.5 } }"),
            "`method[1].agent_on.\"aubo_reach\".gamma`",
        ),
        (
            SEPARATE_STUDY.replace(agent_on, "agent_on = { \"aubo_reach\" = { hidden = [0] } }"),
            "`method[1].agent_on.\"aubo_reach\".hidden`",
        ),
        (
            SEPARATE_STUDY.replace(agent_on, "agent_on = { \"aubo_reach\" = { workers = 2 } }"),
            "`method[1].agent_on.\"aubo_reach\".workers`",
        ),
        (
            SEPARATE_STUDY.replace(row, "paper_row = \"GA\""),
            "`method[1].paper_row`",
        ),
    ];
    for (text, needle) in cases {
        assert_ne!(
            text, SEPARATE_STUDY,
            "the case must change the config ({needle})"
        );
        let dir = tempfile::tempdir().unwrap();
        let (o, out) = run_text(dir.path(), &text);
        let err = String::from_utf8_lossy(&o.stderr);
        assert_eq!(o.status.code(), Some(2), "{needle}: {err}");
        assert!(err.contains(needle), "no {needle} in {err}");
        assert!(!out.exists(), "{needle}: nothing may be written");
    }
    // The paper_row message lists the paper's rows.
    let dir = tempfile::tempdir().unwrap();
    let (o, _) = run_text(
        dir.path(),
        &SEPARATE_STUDY.replace(row, "paper_row = \"GA\""),
    );
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(
        err.contains("DDPG+HER, GA+DDPG+HER, PPO, A2C, DDPG"),
        "{err}"
    );
}

const SMALL_STUDY: &str = r#"
[experiment]
name = "small"
seeds = 2
max_epochs = 2
n_test_episodes = 1
stop = { rule = "first_reach", threshold = 0.3 }

[[task]]
env = { type = "point_reach" }

[[method]]
name = "A2C"
agent = { type = "a2c", hidden = [16] }
"#;

fn resume_small(dir: &Path, extra: &[&str]) -> Output {
    let file = dir.join("study.toml");
    let out = dir.join("out");
    let mut args = vec![
        "run",
        file.to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
        "--resume",
    ];
    args.extend_from_slice(extra);
    gadrl(&args).output().unwrap()
}

/// The final runs' directories of a study, sorted.
fn final_dirs(out: &Path) -> Vec<PathBuf> {
    let mut dirs: Vec<PathBuf> = walk(out)
        .into_iter()
        .filter(|p| {
            p.file_name()
                .and_then(|n| n.to_str())
                .is_some_and(|n| n.starts_with("seed-"))
        })
        .collect();
    dirs.sort();
    dirs
}

fn walk(dir: &Path) -> Vec<PathBuf> {
    let mut found = Vec::new();
    for entry in std::fs::read_dir(dir).unwrap().flatten() {
        let path = entry.path();
        if path.is_dir() {
            found.extend(walk(&path));
            found.push(path);
        }
    }
    found
}

/// An I/O error is not a result: a final run whose directory cannot be made writes no
/// `failed.json`, the study exits 1 saying so, and a resume runs it. `--retry-failed` runs a
/// failed unit again; a plain resume keeps it.
#[test]
fn an_io_error_is_not_a_failed_run_and_retry_failed_runs_failures_again() {
    let dir = tempfile::tempdir().unwrap();
    let (o, out) = run_text(dir.path(), SMALL_STUDY);
    assert_ok(&o);
    let finals = final_dirs(&out);
    assert_eq!(finals.len(), 2, "{finals:?}");
    let victim = &finals[0];
    std::fs::remove_dir_all(victim).unwrap();
    // A file where the run's directory must go: creating it fails (an I/O error).
    std::fs::write(victim, b"in the way").unwrap();
    let o = resume_small(dir.path(), &[]);
    assert_eq!(
        o.status.code(),
        Some(1),
        "{}",
        String::from_utf8_lossy(&o.stderr)
    );
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(
        err.contains("did not finish") && err.contains("resume"),
        "{err}"
    );
    assert!(victim.is_file(), "nothing replaced the file");
    assert!(walk(&out).iter().all(|d| !d.join("failed.json").exists()));
    std::fs::remove_file(victim).unwrap();
    assert_ok(&resume_small(dir.path(), &[]));
    assert!(victim.join("run.json").exists());

    // A failed run stays failed on a plain resume and runs again with --retry-failed.
    std::fs::remove_file(victim.join("run.json")).unwrap();
    std::fs::write(
        victim.join("failed.json"),
        br#"{"schema": 1, "reason": "diverged"}"#,
    )
    .unwrap();
    let o = resume_small(dir.path(), &[]);
    assert_ok(&o);
    assert!(
        String::from_utf8_lossy(&o.stdout).contains("1 final runs finished, 1 failed"),
        "{}",
        String::from_utf8_lossy(&o.stdout)
    );
    let o = resume_small(dir.path(), &["--retry-failed"]);
    assert_ok(&o);
    assert!(
        String::from_utf8_lossy(&o.stdout).contains("2 final runs finished, 0 failed"),
        "{}",
        String::from_utf8_lossy(&o.stdout)
    );
    assert!(victim.join("run.json").exists() && !victim.join("failed.json").exists());
    // It needs --resume.
    let file = dir.path().join("study.toml");
    let o = gadrl(&["run", file.to_str().unwrap(), "--retry-failed"])
        .output()
        .unwrap();
    assert_eq!(o.status.code(), Some(2));
}

/// Three tuned methods on one task, each optimizer at the same tiny budget.
const OPTIMIZERS_STUDY: &str = r#"
[experiment]
name = "optimizers"
seeds = 3
max_epochs = 3
n_test_episodes = 1
stop = { rule = "first_reach", threshold = 0.3 }

[[task]]
env = { type = "point_reach" }

[[method]]
name = "GA"
agent = { type = "a2c", hidden = [16] }
tune = { optimizer = { type = "ga", population = 2, generations = 1, children_per_generation = 2 }, space = [{ key = "gamma", low = 0.9, high = 0.99, resolution = 0.001 }], max_epochs = 2 }

[[method]]
name = "TPE"
agent = { type = "a2c", hidden = [16] }
tune = { optimizer = { type = "tpe", evaluations = 4, batch = 2, startup_trials = 2 }, space = [{ key = "gamma", low = 0.9, high = 0.99, resolution = 0.001 }], max_epochs = 2 }

[[method]]
name = "CMA-ES"
agent = { type = "a2c", hidden = [16] }
tune = { optimizer = { type = "cmaes", evaluations = 4, population = 2 }, space = [{ key = "gamma", low = 0.9, high = 0.99, resolution = 0.001 }], max_epochs = 2 }
"#;

#[test]
fn tpe_and_cmaes_rows_tune_and_the_report_sets_each_pair_of_optimizers_side_by_side() {
    let dir = tempfile::tempdir().unwrap();
    let (o, out) = run_text(dir.path(), OPTIMIZERS_STUDY);
    assert_ok(&o);
    for method in ["GA", "TPE", "CMA-ES"] {
        let tune = out.join(method).join("point_reach/tune");
        assert_eq!(records(&tune).len(), 4, "{method}");
        assert!(tune.join("chosen.json").exists(), "{method}");
    }
    let rows = csv(&out.join("report/improvement.csv"));
    let pairs: Vec<(String, String)> = rows
        .iter()
        .map(|r| (cell(r, "x").to_string(), cell(r, "y").to_string()))
        .collect();
    let want = [("GA", "TPE"), ("GA", "CMA-ES"), ("TPE", "CMA-ES")];
    assert_eq!(
        pairs,
        want.map(|(x, y)| (x.to_string(), y.to_string())).to_vec()
    );
    for r in &rows {
        let p: f64 = cell(r, "p").parse().unwrap();
        let (lo, hi): (f64, f64) = (
            cell(r, "p_lo").parse().unwrap(),
            cell(r, "p_hi").parse().unwrap(),
        );
        assert!((0.0..=1.0).contains(&p) && lo <= p && p <= hi, "{r:?}");
        assert_eq!(cell(r, "tasks"), "1");
    }
    let md = std::fs::read_to_string(out.join("report/report.md")).unwrap();
    assert!(md.contains("probability of improvement"), "{md}");
}

/// A study of three seeds on one task whose runs reach the target early; `{stop}` is
/// replaced by the `stop_at_target` line (or nothing).
const STOP_STUDY: &str = r#"
[experiment]
name = "stop"
seeds = 3
max_epochs = 8
n_test_episodes = 5
stop = { rule = "first_reach", threshold = 0.3 }
{stop}

[[task]]
env = { type = "point_reach" }

[[method]]
name = "DDPG+HER"
agent = { type = "ddpg_her", hidden = [64, 64], polyak = 0.8, n_cycles = 5 }
"#;

#[test]
fn final_runs_stopped_at_the_target_are_the_full_runs_cut_there() {
    let full_dir = tempfile::tempdir().unwrap();
    let (o, full) = run_text(full_dir.path(), &STOP_STUDY.replace("{stop}", ""));
    assert_ok(&o);
    let stop_dir = tempfile::tempdir().unwrap();
    let (o, stopped) = run_text(
        stop_dir.path(),
        &STOP_STUDY.replace("{stop}", "stop_at_target = true"),
    );
    assert_ok(&o);
    let mut cut_short = 0;
    let mut shortest = 8;
    for seed in 0..3 {
        let run = |out: &Path| {
            out.join("DDPG+HER/point_reach")
                .join(format!("seed-{seed}"))
        };
        let record = |out: &Path| json_file(&run(out).join("run.json"));
        let (full_record, stopped_record) = (record(&full), record(&stopped));
        assert_eq!(full_record["config"]["trainer"]["run_to_cap"], true);
        assert_eq!(stopped_record["config"]["trainer"]["run_to_cap"], false);
        let whole = progress(&run(&full));
        assert_eq!(whole.len(), 8, "seed {seed} ran to the cap");
        // The same seed trains the same epochs until the target: the stopped run is the
        // full run's rows up to its first epoch at 0.3 (all of them if it never got there).
        let reach = whole.iter().position(|r| r.4 >= 0.3).map_or(8, |i| i + 1);
        let cut = progress(&run(&stopped));
        assert_eq!(cut.len(), reach, "seed {seed}");
        for (a, b) in cut.iter().zip(&whole) {
            assert_eq!((a.0, a.1, a.2, a.4), (b.0, b.1, b.2, b.4), "seed {seed}");
        }
        assert_eq!(
            full_record["outcome"]["epochs_to_target"],
            stopped_record["outcome"]["epochs_to_target"]
        );
        if reach < 8 {
            cut_short += 1;
        }
        shortest = shortest.min(reach);
    }
    assert!(cut_short > 0, "no run reached the target before the cap");
    // The measures to the target are those of the full runs.
    let epochs = |out: &Path| {
        csv(&out.join("report/measure-epochs.csv"))
            .iter()
            .map(|r| (cell(r, "reached").to_string(), cell(r, "iqm").to_string()))
            .collect::<Vec<_>>()
    };
    assert_eq!(epochs(&full), epochs(&stopped));
    // The figures of what the runs reached, budgets included, are those of the full runs.
    for figure in [
        "summary-env_steps.svg",
        "intervals-env_steps.svg",
        "profile-point_reach.svg",
    ] {
        let read = |out: &Path| std::fs::read_to_string(out.join("report").join(figure)).unwrap();
        assert!(read(&full) == read(&stopped), "{figure} differs");
    }
    // The success curve (one series: one method) ends where the first run stopped.
    let vertices = |out: &Path| {
        let svg = std::fs::read_to_string(out.join("report/success-point_reach.svg")).unwrap();
        series_vertices(&svg)
    };
    assert_eq!(vertices(&full), vec![8]);
    assert_eq!(vertices(&stopped), vec![shortest]);
    let md = std::fs::read_to_string(stopped.join("report/report.md")).unwrap();
    assert!(
        md.contains("stopped at the target (stop_at_target)"),
        "the curves' caption says they end early"
    );
    assert!(
        md.contains("each run stopped at the target"),
        "the setup says so"
    );
}

/// The vertex count of each data series (the 2 px polylines) of a figure's SVG.
fn series_vertices(svg: &str) -> Vec<usize> {
    svg.split("<polyline")
        .skip(1)
        .filter_map(|e| {
            let e = &e[..e.find("/>")?];
            e.contains(r#"stroke-width="2""#).then(|| {
                let points = e.split(r#"points=""#).nth(1).unwrap_or("");
                points[..points.find('"').unwrap_or(0)]
                    .split_whitespace()
                    .count()
            })
        })
        .collect()
}

/// A study whose GA tune starts from the agent's defaults and a named set, or (with
/// `{start}` replaced) from random sets only.
const START_STUDY: &str = r#"
[experiment]
name = "start"
seeds = 1
max_epochs = 2
n_test_episodes = 2
stop = { rule = "first_reach", threshold = 0.3 }

[[task]]
env = { type = "point_reach" }

[[method]]
name = "GA+DDPG+HER"
agent = { type = "ddpg_her", hidden = [16], n_cycles = 2, gamma = 0.947 }
tune = { optimizer = { type = "ga", evaluations = 8 }, space = [{ key = "gamma", low = 0.9, high = 0.99, resolution = 0.01 }, { key = "polyak", low = 0.5, high = 0.99, resolution = 0.01 }], max_epochs = 2{start} }
"#;

#[test]
fn a_tune_starts_from_the_agents_defaults_and_the_named_sets_unless_told_not_to() {
    let values = |start: &str| {
        let dir = tempfile::tempdir().unwrap();
        let (o, out) = run_text(dir.path(), &START_STUDY.replace("{start}", start));
        assert_ok(&o);
        let recs = records(&out.join("GA+DDPG+HER/point_reach/tune"));
        assert_eq!(recs.len(), 8, "the starts count in the budget of 8");
        recs.iter()
            .map(|r| {
                let hp = &r["hyperparams"];
                (
                    hp["gamma"].as_f64().unwrap(),
                    hp["polyak"].as_f64().unwrap(),
                )
            })
            .collect::<Vec<_>>()
    };
    let started = values(", start_from = [{ gamma = 0.913, polyak = 0.7 }]");
    // The agent's gamma 0.947 and polyak 0.95 (baselines' default) on the grid of 0.01, then
    // the named set's 0.913 and 0.7.
    let near = |a: (f64, f64), b: (f64, f64)| (a.0 - b.0).abs() < 1e-9 && (a.1 - b.1).abs() < 1e-9;
    assert!(near(started[0], (0.95, 0.95)), "{:?}", started[0]);
    assert!(near(started[1], (0.91, 0.7)), "{:?}", started[1]);
    let random = values(", start_from_defaults = false");
    assert!(!near(random[0], started[0]), "{random:?}");
}

/// The paper's τ,γ-only GA in miniature: a method on two of three tasks, tuned on each.
const SOME_TASKS_STUDY: &str = r#"
[experiment]
name = "some-tasks"
seeds = 2
max_epochs = 2
n_test_episodes = 2
stop = { rule = "first_reach", threshold = 0.3 }

[[task]]
env = { type = "point_reach" }

[[task]]
env = { type = "point_reach" }
name = "other_reach"

[[task]]
env = { type = "aubo_reach" }

[[method]]
name = "everywhere"
agent = { type = "ddpg_her", hidden = [16], n_cycles = 2 }

[[method]]
name = "two"
agent = { type = "ddpg_her", hidden = [16], n_cycles = 2 }
tasks = ["other_reach", "aubo_reach"]
tune = { optimizer = { type = "random_search", evaluations = 2 }, space = "paper2", max_epochs = 2 }
"#;

#[test]
fn a_method_with_tasks_runs_tunes_and_reports_on_those_tasks_only() {
    let dir = tempfile::tempdir().unwrap();
    let (o, out) = run_text(dir.path(), SOME_TASKS_STUDY);
    assert_ok(&o);
    let manifest = json_file(&out.join("experiment.json"));
    assert_eq!(
        manifest["methods"][1]["tasks"],
        serde_json::json!(["other_reach", "aubo_reach"])
    );
    assert!(manifest["methods"][0].get("tasks").is_none(), "every task");
    // Its tunes and final runs are on its two tasks; nothing on the third.
    for task in ["other_reach", "aubo_reach"] {
        assert!(out.join("two").join(task).join("tune/chosen.json").exists());
        for seed in 0..2 {
            assert!(out
                .join(format!("two/{task}/seed-{seed}/run.json"))
                .exists());
        }
        let tune = records(&out.join("two").join(task).join("tune"));
        assert_eq!(tune.len(), 2);
        let keys: Vec<&String> = tune[0]["hyperparams"].as_object().unwrap().keys().collect();
        assert_eq!(keys, ["polyak", "gamma", "critic_lr", "actor_lr"], "paper2");
    }
    assert!(!out.join("two/point_reach").exists());
    for task in ["point_reach", "other_reach", "aubo_reach"] {
        assert!(out
            .join(format!("everywhere/{task}/seed-1/run.json"))
            .exists());
    }
    // The report: no cell of `two` on point_reach (not missing: not run), and it says so.
    let rows = csv(&out.join("report/measure-epochs.csv"));
    let cells: Vec<(&str, &str)> = rows
        .iter()
        .map(|r| (cell(r, "task"), cell(r, "method")))
        .collect();
    assert_eq!(
        cells,
        [
            ("point_reach", "everywhere"),
            ("other_reach", "everywhere"),
            ("other_reach", "two"),
            ("aubo_reach", "everywhere"),
            ("aubo_reach", "two"),
        ]
    );
    let report = std::fs::read_to_string(out.join("report/report.md")).unwrap();
    assert!(
        report.contains("two runs on other_reach, aubo_reach only: not run on point_reach"),
        "{report}"
    );
    assert!(report.contains(" 0 missing."), "nothing is missing");
    // `gadrl run --estimate` prices its two tasks only.
    let est = gadrl(&[
        "run",
        dir.path().join("study.toml").to_str().unwrap(),
        "--estimate-json",
        dir.path().join("estimate.json").to_str().unwrap(),
        "--estimate",
    ])
    .output()
    .unwrap();
    assert_ok(&est);
    let rows = json_file(&dir.path().join("estimate.json"))["rows"].clone();
    let two: Vec<&str> = rows
        .as_array()
        .unwrap()
        .iter()
        .filter(|r| r["method"] == "two")
        .map(|r| r["task"].as_str().unwrap())
        .collect();
    assert_eq!(two, ["other_reach", "aubo_reach"]);
}

#[test]
fn a_bad_tasks_list_exits_2_naming_the_key() {
    let dir = tempfile::tempdir().unwrap();
    for (replace, with, says) in [
        (
            r#"tasks = ["other_reach", "aubo_reach"]"#,
            r#"tasks = ["other_reach", "nowhere"]"#,
            "`method[1].tasks[1]`",
        ),
        (
            r#"tasks = ["other_reach", "aubo_reach"]"#,
            r#"tasks = ["other_reach", "other_reach"]"#,
            "listed twice",
        ),
        (
            "max_epochs = 2 }\n",
            "max_epochs = 2, tune_on = \"point_reach\" }\n",
            "`method[1].tune.tune_on`: `point_reach` is not one of the method's `tasks`",
        ),
        (
            r#"tasks = ["other_reach", "aubo_reach"]"#,
            "tasks = [\"other_reach\", \"aubo_reach\"]\nagent_on = { \"point_reach\" = { gamma = 0.9 } }",
            "`method[1].agent_on`: `point_reach` is not one of the method's `tasks`",
        ),
    ] {
        let text = SOME_TASKS_STUDY.replace(replace, with);
        assert_ne!(text, SOME_TASKS_STUDY, "{replace}");
        let (o, out) = run_text(dir.path(), &text);
        assert_eq!(o.status.code(), Some(2), "{with}");
        let err = String::from_utf8_lossy(&o.stderr);
        assert!(err.contains(says), "{with}: {err}");
        assert!(!out.exists(), "nothing written");
    }
}
