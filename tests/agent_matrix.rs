//! Every registered agent type (and DDPG's `sb3` preset) × every registered task runs one
//! short epoch with small settings: the env steps equal the epoch's budget of episodes × T,
//! it makes gradient steps, its weights change, and it reports its diagnostics under its
//! names. The MuJoCo tasks join when the `mujoco` feature is on (as in the README's test
//! command). Then `gadrl train` of each agent writes the same leading progress.csv columns.

use gadrl::core::{AgentConfig, EnvConfig, EpochPlan, VecEnv};
use gadrl::registry::{plugins, PluginKind};
use serde_json::{json, Value};

/// Small settings of each agent type (a new agent type must be added here).
fn small_agents() -> Vec<(String, Value)> {
    let registered: Vec<String> = plugins()
        .into_iter()
        .filter(|p| p.kind == PluginKind::Agent)
        .map(|p| p.name)
        .collect();
    let mut out = Vec::new();
    for name in &registered {
        let settings = match name.as_str() {
            "ddpg_her" | "ddpg" => {
                json!({ "type": name, "hidden": [8], "batch_size": 16, "n_batches": 2 })
            }
            "ppo" => json!({ "type": "ppo", "hidden": [8], "n_steps": 32, "batch_size": 16,
                             "n_epochs": 1 }),
            "a2c" => json!({ "type": "a2c", "hidden": [8] }),
            other => panic!("agent type {other} has no small settings in this test"),
        };
        out.push((name.clone(), settings));
    }
    out.push((
        "ddpg (preset sb3)".into(),
        json!({ "type": "ddpg", "preset": "sb3", "hidden": [8], "batch_size": 16,
                "learning_starts": 10 }),
    ));
    out
}

/// Every `params` array in a saved agent (the networks' weights, not the normalisers).
fn weights(v: &Value, out: &mut Vec<f64>) {
    match v {
        Value::Object(map) => {
            for (k, x) in map {
                if k == "params" {
                    out.extend(
                        x.as_array()
                            .into_iter()
                            .flatten()
                            .flat_map(|b| b.as_array().cloned().unwrap_or_default())
                            .filter_map(|w| w.as_f64()),
                    );
                } else {
                    weights(x, out);
                }
            }
        }
        Value::Array(items) => items.iter().for_each(|x| weights(x, out)),
        _ => {}
    }
}

fn saved_weights(agent: &dyn gadrl::core::Agent, path: &std::path::Path) -> Vec<f64> {
    agent.save(path).expect("save");
    let v: Value = serde_json::from_str(&std::fs::read_to_string(path).unwrap()).unwrap();
    let mut w = Vec::new();
    weights(&v, &mut w);
    w
}

#[test]
fn every_agent_trains_one_epoch_on_every_task() {
    let dir = tempfile::tempdir().unwrap();
    let tasks: Vec<String> = plugins()
        .into_iter()
        .filter(|p| p.kind == PluginKind::Task)
        .map(|p| p.name)
        .collect();
    assert!(tasks.len() >= 3, "{tasks:?}");
    for task_name in &tasks {
        let task: Box<dyn EnvConfig> =
            serde_json::from_value(json!({ "type": task_name })).expect("task with defaults");
        let spec = task.build(1).expect("task builds").spec().clone();
        for (label, settings) in small_agents() {
            let what = format!("{label} on {task_name}");
            let config: Box<dyn AgentConfig> =
                serde_json::from_value(settings).unwrap_or_else(|e| panic!("{what}: {e}"));
            gadrl::core::check_agent_for_task(task.as_ref(), config.as_ref())
                .unwrap_or_else(|e| panic!("{what}: {e}"));
            let mut envs = VecEnv::from_config(task.as_ref(), config.n_envs(), 2).unwrap();
            let mut agent = config.build(&spec, 3).unwrap();
            let before = saved_weights(agent.as_ref(), &dir.path().join("before.json"));
            let plan = EpochPlan {
                epoch: 1,
                episodes: 2,
            };
            let stats = agent
                .train_epoch(&mut envs, &plan)
                .unwrap_or_else(|e| panic!("{what}: {e}"));
            let budget = (2 * spec.max_episode_steps) as u64;
            assert_eq!(stats.env_steps, budget, "{what}: env steps");
            assert!(stats.gradient_steps > 0, "{what}: no gradient step");
            let names: Vec<&str> = stats.diagnostics.iter().map(|(n, _)| n.as_str()).collect();
            assert_eq!(names, config.diagnostic_names(), "{what}: diagnostics");
            let after = saved_weights(agent.as_ref(), &dir.path().join("after.json"));
            assert_eq!(before.len(), after.len(), "{what}");
            assert!(
                !before.is_empty() && before != after,
                "{what}: weights unchanged"
            );
        }
    }
}

#[test]
fn gadrl_train_writes_the_same_leading_columns_for_every_agent() {
    let dir = tempfile::tempdir().unwrap();
    let common = "epoch,env_steps,episodes,gradient_steps,wall_s,env_s,test_success_rate,\
                  test_mean_return,train_success_100";
    for (label, settings) in small_agents() {
        let config: Box<dyn AgentConfig> = serde_json::from_value(settings.clone()).unwrap();
        let Value::Object(map) = settings else {
            unreachable!()
        };
        let mut args = vec![
            "train".to_string(),
            "--task".into(),
            "point_reach".into(),
            "--max-epochs".into(),
            "1".into(),
            "--quiet".into(),
            "--force".into(),
            "--out".into(),
            dir.path().display().to_string(),
        ];
        for (k, v) in &map {
            if k == "type" {
                args.extend(["--agent".into(), v.as_str().unwrap().to_string()]);
            } else {
                let v = v.as_str().map_or_else(|| v.to_string(), str::to_string);
                args.extend(["--set".into(), format!("{k}={v}")]);
            }
        }
        let out = std::process::Command::new(env!("CARGO_BIN_EXE_gadrl"))
            .args(&args)
            .output()
            .unwrap();
        assert!(
            out.status.success(),
            "{label}: {}",
            String::from_utf8_lossy(&out.stderr)
        );
        let agent = map["type"].as_str().unwrap();
        let csv = dir
            .path()
            .join(agent)
            .join("point_reach/seed-0/progress.csv");
        let text = std::fs::read_to_string(csv).unwrap();
        let header = text.lines().next().unwrap();
        let want = std::iter::once(common.to_string())
            .chain(config.diagnostic_names().iter().map(|s| s.to_string()))
            .collect::<Vec<_>>()
            .join(",");
        assert_eq!(header, want, "{label}");
        assert_eq!(text.lines().count(), 2, "{label}: one epoch");
    }
}

/// Every agent saved after an epoch and loaded into a fresh one of its type acts exactly as
/// the saved one; a file of another agent type is refused with a reason, not a panic.
#[test]
fn every_agent_saves_and_loads_to_identical_greedy_actions() {
    use gadrl::core::{ActMode, AgentError, Obs};
    let dir = tempfile::tempdir().unwrap();
    let task: Box<dyn EnvConfig> =
        serde_json::from_value(json!({ "type": "point_reach" })).unwrap();
    let spec = task.build(1).unwrap().spec().clone();
    let agents = small_agents();
    let path = |label: &str| dir.path().join(format!("{}.json", label.replace(' ', "_")));
    for (label, settings) in &agents {
        let config: Box<dyn AgentConfig> = serde_json::from_value(settings.clone()).unwrap();
        let mut envs = VecEnv::from_config(task.as_ref(), config.n_envs(), 2).unwrap();
        let mut trained = config.build(&spec, 3).unwrap();
        let plan = EpochPlan {
            epoch: 1,
            episodes: 2,
        };
        trained.train_epoch(&mut envs, &plan).unwrap();
        trained.save(&path(label)).unwrap();
        let mut loaded = config.build(&spec, 99).unwrap();
        loaded.load(&path(label)).unwrap();
        for k in 0..5 {
            let obs = Obs {
                observation: vec![0.1 * k as f32, -0.2, 0.3],
                achieved_goal: vec![0.1 * k as f32, -0.2, 0.3],
                desired_goal: vec![0.25, 0.1 * k as f32, -0.4],
            };
            let (mut a, mut b) = (vec![0.0; 3], vec![0.0; 3]);
            trained.act(&obs, ActMode::Greedy, &mut a).unwrap();
            loaded.act(&obs, ActMode::Greedy, &mut b).unwrap();
            assert_eq!(a, b, "{label}");
        }
    }
    // Another type's file: PPO's into DDPG+HER and the other way round.
    let ddpg: Box<dyn AgentConfig> = serde_json::from_value(agents[0].1.clone()).unwrap();
    let ppo_label = &agents.iter().find(|(l, _)| l == "ppo").unwrap().0;
    let err = ddpg
        .build(&spec, 0)
        .unwrap()
        .load(&path(ppo_label))
        .unwrap_err();
    assert!(matches!(err, AgentError::SavedAgent { .. }), "{err}");
    let ppo: Box<dyn AgentConfig> = serde_json::from_value(json!({ "type": "ppo" })).unwrap();
    let err = ppo
        .build(&spec, 0)
        .unwrap()
        .load(&path(&agents[0].0))
        .unwrap_err();
    assert!(matches!(err, AgentError::SavedAgent { .. }), "{err}");
}
