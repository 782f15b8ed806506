//! Both bridges (the native library and the embedded Python) replay trajectories recorded by
//! pure Python (python/record_golden.py) to 1e-6, and every task replays the trajectories gadrl recorded of it (`tests/fixtures/gadrl/`,
//! `gadrl golden record`, expert actions where they touch the objects): a change of model,
//! bridge or spec shows up here.

use gadrl_core::golden::{replay, GoldenFile, ReplayReport};
use gadrl_core::{Env, EnvConfig, RewardKind};
use gadrl_env_mujoco::python::interpreter;
use gadrl_env_mujoco::python::PythonFetchEnv as FetchEnv;
use gadrl_tasks::FetchKind;

fn read(path: &std::path::Path) -> GoldenFile {
    let fixture: GoldenFile =
        serde_json::from_str(&std::fs::read_to_string(path).unwrap()).unwrap();
    assert_eq!(fixture.schema, 1);
    fixture
}

/// Replays every run of `fixture` on `env` and checks it is within 1e-6 with every success
/// equal; returns the reports.
fn replays_within_1e6(env: &mut dyn Env, fixture: &GoldenFile) -> Vec<ReplayReport> {
    let reports: Vec<ReplayReport> = fixture
        .runs
        .iter()
        .map(|run| replay(env, run, 1e-6, gadrl_core::golden::Start::Seed).unwrap())
        .collect();
    for r in &reports {
        let what = format!("{} seed {}", fixture.task, r.seed);
        assert!(
            r.reset_obs.max(r.reset_achieved) < 1e-6,
            "{what} reset: {r:?}"
        );
        assert!(r.max_obs.max(r.max_achieved) < 1e-6, "{what} steps: {r:?}");
        assert_eq!(r.first_beyond, None, "{what}");
        assert!(r.max_reward < 1e-6, "{what} reward: {r:?}");
        assert_eq!(r.successes_equal, r.judged, "{what} success: {r:?}");
    }
    reports
}

#[test]
fn every_fetch_task_replays_its_python_fixture() {
    let dir = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/fixtures");
    for kind in FetchKind::ALL {
        let fixture = read(&dir.join(format!("{}.json", kind.name())));
        assert_eq!(fixture.task, kind.name());
        let python = FetchEnv::new(kind, RewardKind::Sparse, &interpreter(None), kind.name());
        let native: Box<dyn EnvConfig> = serde_json::from_value(
            serde_json::json!({ "type": format!("mujoco.{}", kind.name()), "bridge": "native" }),
        )
        .unwrap();
        let envs: [Box<dyn Env>; 2] = [Box::new(python.unwrap()), native.build(0).unwrap()];
        for mut env in envs {
            for r in replays_within_1e6(env.as_mut(), &fixture) {
                assert_eq!(
                    (r.steps, r.judged),
                    (50, 50),
                    "{} seed {}",
                    kind.name(),
                    r.seed
                );
                // Rewards are exactly Python's.
                assert_eq!(r.max_reward, 0.0, "{} seed {} reward", kind.name(), r.seed);
            }
        }
    }
}

#[test]
fn every_task_replays_the_trajectories_gadrl_recorded() {
    let dir = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/fixtures/gadrl");
    let mut tasks = Vec::new();
    for entry in std::fs::read_dir(&dir).unwrap() {
        let fixture = read(&entry.unwrap().path());
        for bridge in ["native", "python"] {
            let json = serde_json::json!({ "type": fixture.task, "bridge": bridge });
            let config: Box<dyn EnvConfig> = serde_json::from_value(json).unwrap();
            let mut env = config.build(0).unwrap();
            replays_within_1e6(env.as_mut(), &fixture);
        }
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
