//! The Fetch tasks through the bridge, against Python's own answers.

use gadrl_core::{Env, EnvConfig, RewardKind};
use gadrl_env_mujoco::python::PythonFetchEnv as FetchEnv;
use gadrl_env_mujoco::python::{ensure_ready, interpreter};
use gadrl_env_mujoco::MujocoFetchReachConfig;
use gadrl_tasks::FetchKind;
use pyo3::prelude::*;

/// Observation, goal and action widths, action low and high, as Python reports them.
type PythonSpaces = (usize, usize, usize, Vec<f64>, Vec<f64>);

fn env(kind: FetchKind, reward: RewardKind) -> FetchEnv {
    FetchEnv::new(kind, reward, &interpreter(None), kind.name())
        .expect("the pinned packages are installed")
}

#[test]
fn dims_and_bounds_match_python() {
    for kind in FetchKind::ALL {
        let e = env(kind, RewardKind::Sparse);
        let (obs, goal, act, low, high) = Python::attach(|py| -> PyResult<PythonSpaces> {
            let gym = py.import("gymnasium")?;
            let env = gym.call_method1("make", (kind.gymnasium_id(),))?;
            let spaces = env.getattr("observation_space")?.getattr("spaces")?;
            let dim = |k: &str| -> PyResult<usize> {
                let shape: Vec<usize> = spaces.get_item(k)?.getattr("shape")?.extract()?;
                Ok(shape.iter().product())
            };
            let a = env.getattr("action_space")?;
            let shape: Vec<usize> = a.getattr("shape")?.extract()?;
            let low: Vec<f64> = a.getattr("low")?.call_method0("tolist")?.extract()?;
            let high: Vec<f64> = a.getattr("high")?.call_method0("tolist")?.extract()?;
            Ok((
                dim("observation")?,
                dim("desired_goal")?,
                shape[0],
                low,
                high,
            ))
        })
        .unwrap();
        let s = e.spec();
        assert_eq!(
            (s.obs_dim, s.goal_dim, s.action_dim),
            (obs, goal, act),
            "{kind:?}"
        );
        assert_eq!(
            s.action_low
                .iter()
                .map(|&v| f64::from(v))
                .collect::<Vec<_>>(),
            low
        );
        assert_eq!(
            s.action_high
                .iter()
                .map(|&v| f64::from(v))
                .collect::<Vec<_>>(),
            high
        );
        let max_steps: usize = Python::attach(|py| -> PyResult<usize> {
            py.import("gymnasium")?
                .call_method1("make", (kind.gymnasium_id(),))?
                .getattr("spec")?
                .getattr("max_episode_steps")?
                .extract()
        })
        .unwrap();
        assert_eq!(s.max_episode_steps, max_steps);
    }
}

#[test]
fn rust_rewards_equal_python_compute_reward() {
    let mut state = 12345u64;
    let mut next = move || {
        state = state
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        ((state >> 40) as f32 / (1u64 << 24) as f32) * 0.2 - 0.1
    };
    for reward in [RewardKind::Sparse, RewardKind::Dense] {
        let e = env(FetchKind::Push, reward);
        let achieved: Vec<f32> = (0..3000).map(|_| 1.0 + next()).collect();
        let desired: Vec<f32> = achieved.iter().map(|a| a + next() * 0.6).collect();
        let python = e.python_rewards(&achieved, &desired).unwrap();
        assert_eq!(python.len(), 1000);
        for (i, p) in python.iter().enumerate() {
            let r = e.compute_reward(&achieved[i * 3..i * 3 + 3], &desired[i * 3..i * 3 + 3]);
            assert!(
                (r - p).abs() < 1e-6,
                "{reward:?} pair {i}: rust {r}, python {p}"
            );
        }
        if reward == RewardKind::Sparse {
            let hits = python.iter().filter(|&&p| p == 0.0).count();
            assert!(hits > 20 && hits < 980, "both outcomes occur: {hits}");
        }
    }
}

#[test]
fn reset_and_steps_replay_exactly_for_a_seed() {
    let run = || {
        let mut e = MujocoFetchReachConfig::default().build(7).unwrap();
        let mut trace = e.reset(Some(3)).unwrap().observation;
        for t in 0..20 {
            let a = [0.5, -0.3, 0.2 * (t as f32 / 20.0), 0.0];
            let s = e.step(&a).unwrap();
            trace.extend(s.obs.observation);
            trace.push(s.reward);
        }
        trace
    };
    let (a, b) = (run(), run());
    assert_eq!(a, b);
    // The gripper starts where the real v4 env puts it (docs/tasks.md).
    assert!(
        (a[0] - 1.3418).abs() < 1e-3 && (a[2] - 0.5347).abs() < 1e-3,
        "{:?}",
        &a[..3]
    );
}

#[test]
fn stepping_from_worker_threads_does_not_deadlock() {
    ensure_ready(&interpreter(None)).unwrap();
    let handles: Vec<_> = (0..3)
        .map(|i| {
            std::thread::spawn(move || {
                let mut e = MujocoFetchReachConfig::default().build(i).unwrap();
                e.reset(None).unwrap();
                let mut steps = 0;
                for _ in 0..50 {
                    let s = e.step(&[0.1, 0.0, -0.1, 0.0]).unwrap();
                    steps += 1;
                    if s.truncated {
                        break;
                    }
                }
                steps
            })
        })
        .collect();
    for h in handles {
        assert_eq!(h.join().unwrap(), 50);
    }
}
