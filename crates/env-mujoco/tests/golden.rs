//! The bridge replays trajectories recorded by pure Python (python/record_golden.py) to 1e-6,
//! and every task replays the trajectories gadrl recorded of it (`tests/fixtures/gadrl/`,
//! `gadrl golden record`, expert actions where they touch the objects): a change of model,
//! bridge or spec shows up here.

use gadrl_core::{Env, EnvConfig, Obs, RewardKind};
use gadrl_env_mujoco::python::interpreter;
use gadrl_env_mujoco::FetchEnv;
use gadrl_tasks::FetchKind;
use serde::Deserialize;

#[derive(Deserialize)]
struct Recorded {
    observation: Vec<f64>,
    achieved_goal: Vec<f64>,
    desired_goal: Vec<f64>,
    #[serde(default)]
    reward: f64,
    #[serde(default)]
    is_success: bool,
}

#[derive(Deserialize)]
struct Run {
    seed: u64,
    actions: Vec<Vec<f32>>,
    reset: Recorded,
    steps: Vec<Recorded>,
}

#[derive(Deserialize)]
struct Fixture {
    schema: u32,
    task: String,
    runs: Vec<Run>,
}

fn close(what: &str, got: &[f32], want: &[f64]) {
    assert_eq!(got.len(), want.len(), "{what}: width");
    for (i, (g, w)) in got.iter().zip(want).enumerate() {
        assert!((f64::from(*g) - w).abs() < 1e-6, "{what}[{i}]: {g} vs {w}");
    }
}

fn same_obs(what: &str, got: &Obs, want: &Recorded) {
    close(
        &format!("{what} observation"),
        &got.observation,
        &want.observation,
    );
    close(
        &format!("{what} achieved_goal"),
        &got.achieved_goal,
        &want.achieved_goal,
    );
    close(
        &format!("{what} desired_goal"),
        &got.desired_goal,
        &want.desired_goal,
    );
}

#[test]
fn every_fetch_task_replays_its_python_fixture() {
    let dir = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/fixtures");
    for kind in FetchKind::ALL {
        let text = std::fs::read_to_string(dir.join(format!("{}.json", kind.name()))).unwrap();
        let fixture: Fixture = serde_json::from_str(&text).unwrap();
        assert_eq!((fixture.schema, fixture.task.as_str()), (1, kind.name()));
        let mut env =
            FetchEnv::new(kind, RewardKind::Sparse, &interpreter(None), kind.name()).unwrap();
        for run in &fixture.runs {
            let obs = env.reset(Some(run.seed)).unwrap();
            same_obs(
                &format!("{} seed {} reset", kind.name(), run.seed),
                &obs,
                &run.reset,
            );
            assert_eq!(run.steps.len(), 50);
            for (t, (a, want)) in run.actions.iter().zip(&run.steps).enumerate() {
                let step = env.step(a).unwrap();
                let what = format!("{} seed {} step {t}", kind.name(), run.seed);
                same_obs(&what, &step.obs, want);
                assert_eq!(f64::from(step.reward), want.reward, "{what} reward");
                assert_eq!(step.is_success, want.is_success, "{what} success");
            }
        }
    }
}

/// Replays every run of `fixture` on `env`: reset, then the recorded actions.
fn replay(env: &mut dyn Env, fixture: &Fixture) {
    for run in &fixture.runs {
        let name = format!("{} seed {}", fixture.task, run.seed);
        let obs = env.reset(Some(run.seed)).unwrap();
        same_obs(&format!("{name} reset"), &obs, &run.reset);
        for (t, (a, want)) in run.actions.iter().zip(&run.steps).enumerate() {
            let step = env.step(a).unwrap();
            let what = format!("{name} step {t}");
            same_obs(&what, &step.obs, want);
            assert!(
                (f64::from(step.reward) - want.reward).abs() < 1e-6,
                "{what} reward"
            );
            assert_eq!(step.is_success, want.is_success, "{what} success");
        }
    }
}

#[test]
fn every_task_replays_the_trajectories_gadrl_recorded() {
    let dir = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/fixtures/gadrl");
    let mut tasks = Vec::new();
    for entry in std::fs::read_dir(&dir).unwrap() {
        let path = entry.unwrap().path();
        let fixture: Fixture =
            serde_json::from_str(&std::fs::read_to_string(&path).unwrap()).unwrap();
        assert_eq!(fixture.schema, 1);
        let config: Box<dyn EnvConfig> =
            serde_json::from_value(serde_json::json!({ "type": fixture.task })).unwrap();
        let mut env = config.build(0).unwrap();
        replay(env.as_mut(), &fixture);
        tasks.push(fixture.task);
    }
    tasks.sort();
    tasks.dedup();
    // Every MuJoCo task has recorded trajectories.
    let mut want: Vec<String> = gadrl_env_mujoco::plugin_names()
        .iter()
        .map(|s| s.to_string())
        .collect();
    want.sort();
    assert_eq!(tasks, want);
}
