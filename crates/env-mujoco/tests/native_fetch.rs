//! The native Fetch envs against Gymnasium-Robotics' own (float64, in the same process's
//! interpreter): resets on 50 seeds of each task, and episodes of actions, value by value.

use std::process::Command;

use gadrl_core::{Env, RewardKind};
use gadrl_env_mujoco::native::{fetch_assets, Library, NativeFetchEnv};
use gadrl_env_mujoco::python::interpreter;
use gadrl_tasks::FetchKind;

fn native(kind: FetchKind) -> NativeFetchEnv {
    let python = interpreter(None);
    let library = Library::get(&python).expect("the pinned mujoco wheel is installed");
    let assets = fetch_assets(&python).expect("gymnasium_robotics is installed");
    NativeFetchEnv::new(library, &assets, kind, RewardKind::Sparse, kind.name()).unwrap()
}

/// The actions of step `t`: a slow sweep that moves the arm, fingers too.
fn action(t: usize) -> [f32; 4] {
    let x = (t as f32 * 0.37).sin();
    [x, -0.8 * x, 0.5 * (t as f32 * 0.21).cos(), x]
}

/// Gymnasium's env `id`: for each seed, the reset and then `steps` steps of [`action`], each
/// as its observation ‖ achieved goal ‖ desired goal in float64.
fn python_runs(id: &str, seeds: &[u64], steps: usize) -> Vec<Vec<Vec<f64>>> {
    let actions: Vec<[f32; 4]> = (0..steps).map(action).collect();
    let actions: Vec<Vec<f64>> = actions
        .iter()
        .map(|a| a.iter().map(|&v| f64::from(v)).collect())
        .collect();
    let script = format!(
        r#"
import gymnasium as gym, gymnasium_robotics, numpy as np
gym.register_envs(gymnasium_robotics)
env = gym.make({id:?})
actions = {actions:?}
for seed in {seeds:?}:
    obs, _ = env.reset(seed=seed)
    rows = [obs]
    for a in actions:
        obs, *_ = env.step(np.asarray(a))
        rows.append(obs)
    print(";".join(" ".join(repr(float(v)) for v in np.concatenate([o["observation"], o["achieved_goal"], o["desired_goal"]])) for o in rows))
"#
    );
    let out = Command::new(interpreter(None))
        .args(["-c", &script])
        .output()
        .expect("python runs");
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    String::from_utf8(out.stdout)
        .unwrap()
        .lines()
        .map(|line| {
            line.split(';')
                .map(|row| row.split(' ').map(|v| v.parse().unwrap()).collect())
                .collect()
        })
        .collect()
}

fn native_runs(kind: FetchKind, seeds: &[u64], steps: usize) -> Vec<Vec<Vec<f64>>> {
    let mut env = native(kind);
    seeds
        .iter()
        .map(|&seed| {
            env.reset(Some(seed)).unwrap();
            let row = |env: &NativeFetchEnv| {
                let (mut obs, achieved, desired) = env.observation_f64().unwrap();
                obs.extend(achieved);
                obs.extend(desired);
                obs
            };
            let mut rows = vec![row(&env)];
            for t in 0..steps {
                env.step(&action(t)).unwrap();
                rows.push(row(&env));
            }
            rows
        })
        .collect()
}

/// The largest difference of two runs, and where.
fn worst(a: &[Vec<Vec<f64>>], b: &[Vec<Vec<f64>>]) -> (f64, String) {
    let mut worst = (0.0, String::new());
    for (s, (ra, rb)) in a.iter().zip(b).enumerate() {
        assert_eq!(ra.len(), rb.len());
        for (t, (x, y)) in ra.iter().zip(rb).enumerate() {
            assert_eq!(x.len(), y.len(), "seed #{s} step {t}");
            for (k, (u, v)) in x.iter().zip(y).enumerate() {
                let d = (u - v).abs();
                if d > worst.0 {
                    worst = (d, format!("seed #{s} step {t} value {k}: {u} vs {v}"));
                }
            }
        }
    }
    worst
}

#[test]
fn resets_equal_the_python_envs_on_50_seeds_of_each_task() {
    let seeds: Vec<u64> = (0..50).collect();
    for kind in FetchKind::ALL {
        let python = python_runs(kind.gymnasium_id(), &seeds, 0);
        let native = native_runs(kind, &seeds, 0);
        let (d, at) = worst(&native, &python);
        assert!(d <= 1e-9, "{}: {d:e} at {at}", kind.name());
    }
}

#[test]
fn episodes_equal_the_python_envs() {
    let seeds = [3u64, 11];
    for kind in FetchKind::ALL {
        let python = python_runs(kind.gymnasium_id(), &seeds, 50);
        let native = native_runs(kind, &seeds, 50);
        let (d, at) = worst(&native, &python);
        eprintln!("{}: largest difference {d:e} ({at})", kind.name());
        assert!(d <= 1e-6, "{}: {d:e} at {at}", kind.name());
    }
}
