//! Bad input gives exit 2 and one message naming the key, before anything is written; the
//! registry lists every plugin typetag knows.

use std::path::Path;
use std::process::{Command, Output};

fn gadrl(dir: &Path, args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_gadrl"))
        .current_dir(dir)
        .args(args)
        .output()
        .expect("gadrl runs")
}

fn stderr(o: &Output) -> String {
    String::from_utf8_lossy(&o.stderr).into_owned()
}

const OBJECTIVE: &str = "[objective]\ntype = \"synthetic_epochs\"\n";

#[test]
fn bad_input_exits_2_naming_the_key_and_writes_nothing() {
    let cases: [(&str, &str); 18] = [
        ("[tune]\nnmae = \"x\"\n", "tune.nmae"),
        (
            "[tune]\noptimizer = { type = \"ga\", popsize = 3 }\n",
            "popsize",
        ),
        ("[tune]\nmax_epochs = \"ten\"\n", "tune.max_epochs"),
        (
            "[tune]\noptimizer = { type = \"ga\", mutation_rate = 1.5 }\n",
            "tune.optimizer.mutation_rate",
        ),
        ("[tune]\noptimizer = { type = \"hyperband\" }\n", "hyperband"),
        (
            "[tune]\nstop = { rule = \"first_reach\", threshold = 2.0 }\n",
            "tune.stop.threshold",
        ),
        ("[tune]\nspace = \"paper7\"\n", "paper7"),
        (
            "[tune]\noptimizer = { type = \"ga\", population = 1099511627776 }\n",
            "tune.optimizer.population",
        ),
        (
            "[tune]\noptimizer = { type = \"random_search\", evaluations = 100000000000 }\n",
            "tune.optimizer.evaluations",
        ),
        ("[tune]\nname = \"..\"\n", "tune.name"),
        ("[tune]\nname = \"a/b\"\n", "tune.name"),
        (
            "[tune]\nseeds_per_evaluation = 1000000000\n",
            "tune.seeds_per_evaluation",
        ),
        (
            "[tune]\nspace = \"paper4\"\nencoding = \"paper\"\n",
            "tune.encoding",
        ),
        // 4,096² = 16.7 M candidates: refused before one is built.
        (
            "[tune]\noptimizer = { type = \"grid\", points = 4096 }\nspace = [{ key = \"polyak\", low = 0.0, high = 1.0 }, { key = \"gamma\", low = 0.5, high = 0.99 }]\n",
            "more than a grid may have",
        ),
        (
            &"[tune]\nname = \"NAME\"\n".replace("NAME", "n".repeat(101).as_str()),
            "at most 100 characters",
        ),
        // NaN as `low` is `low`'s error (it was reported at `high`).
        (
            "[tune]\nspace = [{ key = \"polyak\", low = nan, high = 0.9 }]\n",
            "tune.space[0].low",
        ),
        // A number beyond f64 is named by where it is and what it is, not only its line.
        (
            "[tune]\nspace = [{ key = \"polyak\", low = 1e309, high = 0.9 }]\n",
            "at `1e309`",
        ),
        // ...and by its key.
        (
            "[tune]\nspace = [{ key = \"polyak\", low = 1e309, high = 0.9 }]\n",
            "`tune.space.low`",
        ),
    ];
    for (tune, key) in cases {
        let dir = tempfile::tempdir().unwrap();
        std::fs::write(dir.path().join("bad.toml"), format!("{tune}{OBJECTIVE}")).unwrap();
        let out = gadrl(dir.path(), &["tune", "bad.toml"]);
        let err = stderr(&out);
        assert_eq!(out.status.code(), Some(2), "{tune}: {err}");
        assert!(
            err.contains(key),
            "{tune}: message does not name `{key}`: {err}"
        );
        assert_eq!(err.trim().lines().count(), 1, "one message: {err}");
        assert!(
            !dir.path().join("results").exists(),
            "{tune}: results were created"
        );
    }
}

#[test]
fn unknown_objective_field_and_missing_file_exit_2() {
    let dir = tempfile::tempdir().unwrap();
    std::fs::write(
        dir.path().join("bad.toml"),
        "[tune]\n[objective]\ntype = \"synthetic_epochs\"\nbase = 3\n",
    )
    .unwrap();
    let out = gadrl(dir.path(), &["tune", "bad.toml"]);
    assert_eq!(out.status.code(), Some(2));
    assert!(stderr(&out).contains("objective.base"), "{}", stderr(&out));
    let out = gadrl(dir.path(), &["tune", "missing.toml"]);
    assert_eq!(out.status.code(), Some(2));
    assert!(stderr(&out).contains("missing.toml"));
    assert!(!dir.path().join("results").exists());
}

#[test]
fn unwritable_out_exits_2_and_creates_nothing() {
    let dir = tempfile::tempdir().unwrap();
    std::fs::write(dir.path().join("ok.toml"), format!("[tune]\n{OBJECTIVE}")).unwrap();
    // A regular file where a directory must go: unwritable even for root.
    std::fs::write(dir.path().join("file"), "").unwrap();
    let out = gadrl(dir.path(), &["tune", "ok.toml", "--out", "file/results"]);
    assert_eq!(out.status.code(), Some(2), "{}", stderr(&out));
    assert!(stderr(&out).contains("--out"), "{}", stderr(&out));
    assert!(!dir.path().join("results").exists());
}

#[test]
fn resume_without_a_tune_exits_2() {
    let dir = tempfile::tempdir().unwrap();
    std::fs::write(dir.path().join("ok.toml"), format!("[tune]\n{OBJECTIVE}")).unwrap();
    let out = gadrl(
        dir.path(),
        &["tune", "ok.toml", "--out", "nothing", "--resume"],
    );
    assert_eq!(out.status.code(), Some(2));
    assert!(!dir.path().join("nothing").exists());
}

/// Every `type` typetag accepts for `T`, read from its unknown-variant message.
fn registered<T: serde::de::DeserializeOwned + std::fmt::Debug>() -> Vec<String> {
    let err = serde_json::from_str::<T>(r#"{"type": "__none__"}"#)
        .unwrap_err()
        .to_string();
    // serde words it "expected `a`", "expected `a` or `b`" or "expected one of `a`, `b`, …".
    let list = err
        .split_once("expected ")
        .unwrap_or_else(|| panic!("no variant list in: {err}"))
        .1;
    list.split('`')
        .skip(1)
        .step_by(2)
        .map(str::to_string)
        .collect()
}

#[test]
fn list_shows_every_registered_plugin() {
    use gadrl::core::{AgentConfig, EnvConfig, Fitness, ObjectiveConfig, OptimizerConfig};
    let dir = tempfile::tempdir().unwrap();
    let out = gadrl(dir.path(), &["list"]);
    assert!(out.status.success());
    let listing = String::from_utf8_lossy(&out.stdout).into_owned();
    let mut names = registered::<Box<dyn EnvConfig>>();
    names.extend(registered::<Box<dyn AgentConfig>>());
    names.extend(registered::<Box<dyn OptimizerConfig>>());
    names.extend(registered::<Box<dyn Fitness>>());
    names.extend(registered::<Box<dyn ObjectiveConfig>>());
    assert!(names.len() >= 14, "{names:?}");
    for agent in ["ddpg_her", "ddpg", "ppo", "a2c"] {
        assert!(names.iter().any(|n| n == agent), "{agent} not registered");
    }
    for name in names {
        let line = format!("  {name} ");
        assert!(
            listing.contains(&line),
            "`gadrl list` lacks `{name}`:\n{listing}"
        );
    }
    assert!(
        listing.contains("mutation_rate = 0.1"),
        "defaults shown:\n{listing}"
    );
    // The tune file's own fields, the stop rules, the presets with ranges and decodings.
    for key in gadrl::registry::tune_defaults().keys() {
        assert!(
            listing.contains(&format!("      {key} = ")),
            "[tune] lacks {key}"
        );
    }
    for text in [
        "seeds_per_evaluation = 1",
        "threads = (derived)",
        "encoding = (derived)",
        "  first_reach ",
        "  consecutive ",
        "polyak in [0, 0.999], linear, 11 bits",
        "critic_lr in [0.0001, 0.01], log",
        "  paper   ",
        "task = (required)",
        "max_u = null (the task's action bound)",
    ] {
        assert!(
            listing.contains(text),
            "`gadrl list` lacks {text:?}:\n{listing}"
        );
    }
}

/// `gadrl evaluate` on a directory that holds no tune says so (it named only the missing
/// pending file); `gadrl report` on a study of an unknown schema is bad input (exit 2, not 1).
#[test]
fn evaluate_outside_a_tune_and_report_of_an_unknown_schema_exit_2_saying_why() {
    let dir = tempfile::tempdir().unwrap();
    std::fs::create_dir_all(dir.path().join("empty")).unwrap();
    let o = gadrl(dir.path(), &["evaluate", "empty", "--index", "0"]);
    let err = stderr(&o);
    assert_eq!(o.status.code(), Some(2), "{err}");
    assert!(err.contains("is not a tune directory"), "{err}");

    let study = dir.path().join("study");
    std::fs::create_dir_all(&study).unwrap();
    std::fs::write(
        study.join("experiment.json"),
        r#"{"schema": 999, "gadrl_version": "9.9.9"}"#,
    )
    .unwrap();
    let o = gadrl(dir.path(), &["report", "study"]);
    let err = stderr(&o);
    assert_eq!(o.status.code(), Some(2), "{err}");
    assert!(err.contains("not a study this gadrl reads"), "{err}");
    assert!(!study.join("report").exists(), "nothing written");
}

/// `n_test_episodes` has one limit wherever it is set: a tune's objective refused 100,001
/// (its limit was 1,000,000 there and 100,000 in an experiment).
#[test]
fn n_test_episodes_has_one_limit() {
    let dir = tempfile::tempdir().unwrap();
    let tune = "[tune]\n[objective]\ntype = \"train\"\ntask = { type = \"point_reach\" }\n\
                agent = { type = \"ddpg_her\" }\nn_test_episodes = 100001\n";
    std::fs::write(dir.path().join("t.toml"), tune).unwrap();
    let out = gadrl(dir.path(), &["tune", "t.toml"]);
    let err = stderr(&out);
    assert_eq!(out.status.code(), Some(2), "{err}");
    assert!(
        err.contains("n_test_episodes") && err.contains("100000"),
        "{err}"
    );
}
