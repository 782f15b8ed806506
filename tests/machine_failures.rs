//! A failure of the machine (the physics backend or its bridge raising, a model file that
//! cannot be written) is no result of the hyperparameters being evaluated: a tune stops with
//! the evaluation lost (nothing recorded, nothing cached), and a study's final run is not
//! given `failed.json`; a resume runs both again. Before, each became a failed record with
//! fitness −∞, cached by genome and never run again.

use std::path::Path;

use clap::Parser;
use gadrl::cli::{run, Cli};
use gadrl::core::{ConfigError, Env, EnvConfig, EnvError, EnvSpec, Obs, Step};
use gadrl::tasks::PointReachConfig;
use serde::{Deserialize, Serialize};

/// `point_reach` on a backend that fails at its first step (as the Python bridge does when
/// it raises, or MuJoCo's `from_xml_text` when it cannot write its model file: `$TMPDIR`
/// missing or full on a node).
#[derive(Debug, Clone, Serialize, Deserialize)]
struct BrokenBackend {}

struct Broken(Box<dyn Env>);

#[typetag::serde(name = "test_broken_backend")]
impl EnvConfig for BrokenBackend {
    fn build(&self, seed: u64) -> Result<Box<dyn Env>, EnvError> {
        Ok(Box::new(Broken(PointReachConfig::default().build(seed)?)))
    }

    fn validate(&self) -> Result<(), ConfigError> {
        Ok(())
    }
}

impl Env for Broken {
    fn spec(&self) -> &EnvSpec {
        self.0.spec()
    }

    fn reset(&mut self, seed: Option<u64>) -> Result<Obs, EnvError> {
        self.0.reset(seed)
    }

    fn step(&mut self, _action: &[f32]) -> Result<Step, EnvError> {
        Err(EnvError::Backend(
            "writing the model file: No space left on device".into(),
        ))
    }

    fn compute_reward(&self, achieved: &[f32], desired: &[f32]) -> f32 {
        self.0.compute_reward(achieved, desired)
    }
}

fn gadrl(args: &[&str]) -> Result<(), String> {
    let cli = Cli::try_parse_from(std::iter::once("gadrl").chain(args.iter().copied()))
        .map_err(|e| e.to_string())?;
    run(cli).map_err(|e| match e {
        gadrl::cli::CliError::Input(e) => format!("input: {e}"),
        gadrl::cli::CliError::Run(e) => format!("{e:#}"),
        gadrl::cli::CliError::Cancelled(m) => m,
    })
}

fn path(p: &Path) -> &str {
    p.to_str().unwrap()
}

#[test]
fn a_tune_on_a_failing_backend_stops_with_the_evaluation_lost() {
    let dir = tempfile::tempdir().unwrap();
    let file = dir.path().join("t.toml");
    std::fs::write(
        &file,
        r#"
[tune]
name = "broken"
seed = 1
optimizer = { type = "ga", population = 4, generations = 1 }
max_epochs = 3
space = [{ key = "polyak", low = 0.5, high = 0.99, resolution = 0.01 }]

[objective]
type = "train"
task = { type = "test_broken_backend" }
agent = { type = "ddpg_her", hidden = [8] }
"#,
    )
    .unwrap();
    let out = dir.path().join("o");
    let err = gadrl(&["tune", path(&file), "--out", path(&out), "--quiet"])
        .expect_err("a tune whose every evaluation the machine failed did not succeed");
    assert!(err.contains("No space left on device"), "{err}");
    let log = std::fs::read_to_string(out.join("tune/evaluations.jsonl")).unwrap();
    assert_eq!(log, "", "a lost evaluation is not recorded");
}

#[test]
fn a_final_run_on_a_failing_backend_is_lost_not_failed() {
    let dir = tempfile::tempdir().unwrap();
    let file = dir.path().join("s.toml");
    std::fs::write(
        &file,
        r#"
[experiment]
name = "broken"
seeds = 1
max_epochs = 2
n_test_episodes = 1

[[task]]
env = { type = "test_broken_backend" }

[[method]]
name = "PPO"
agent = { type = "ppo", hidden = [8] }
"#,
    )
    .unwrap();
    let out = dir.path().join("o");
    let err = gadrl(&["run", path(&file), "--out", path(&out), "--quiet"])
        .expect_err("the study is unfinished");
    assert!(err.contains("No space left on device"), "{err}");
    let failed: Vec<_> = walk(&out)
        .into_iter()
        .filter(|p| p.ends_with("failed.json") || p.ends_with("run.json"))
        .collect();
    assert!(failed.is_empty(), "{failed:?}");
    assert!(!out.join("report/report.md").exists());
}

fn walk(dir: &Path) -> Vec<std::path::PathBuf> {
    let mut found = Vec::new();
    for entry in std::fs::read_dir(dir).into_iter().flatten().flatten() {
        let p = entry.path();
        if p.is_dir() {
            found.extend(walk(&p));
        } else {
            found.push(p);
        }
    }
    found
}
