//! The Fetch tasks of Gymnasium-Robotics v4 as the Gymnasium envs themselves, stepped in the
//! embedded Python (the reference the native envs are checked against); reward and success
//! computed in Rust from the shared task spec.

use gadrl_core::{check_action, Env, EnvError, EnvSpec, Obs, RewardKind, Step};
use gadrl_tasks::{FetchKind, GoalRule};
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyTuple};

use super::convert::{backend, read_array};
use super::ensure_ready;

/// A Fetch task as the Gymnasium-Robotics env in the embedded Python.
pub struct PythonFetchEnv {
    kind: FetchKind,
    spec: EnvSpec,
    rule: GoalRule,
    env: Py<PyAny>,
    running: bool,
}

impl PythonFetchEnv {
    /// Creates the task in the interpreter `python` (see [`super::interpreter()`]).
    pub fn new(
        kind: FetchKind,
        reward: RewardKind,
        python: &str,
        name: &str,
    ) -> Result<Self, EnvError> {
        ensure_ready(python).map_err(EnvError::Backend)?;
        let reward_type = match reward {
            RewardKind::Sparse => "sparse",
            RewardKind::Dense => "dense",
        };
        let env = Python::attach(|py| -> PyResult<Py<PyAny>> {
            let gym = py.import("gymnasium")?;
            let kwargs = PyDict::new(py);
            kwargs.set_item("reward_type", reward_type)?;
            Ok(gym
                .call_method("make", (kind.gymnasium_id(),), Some(&kwargs))?
                .unbind())
        })
        .map_err(backend)?;
        Ok(Self {
            kind,
            spec: kind.spec(name.to_string()),
            rule: kind.goal_rule(reward),
            env,
            running: false,
        })
    }

    fn read_obs(&self, dict: &Bound<'_, PyAny>) -> Result<Obs, EnvError> {
        let mut obs = Obs::default();
        let get = |k: &str| {
            dict.get_item(k)
                .map_err(|e| backend(format!("observation has no `{k}`: {e}")))
        };
        read_array(
            &get("observation")?,
            self.kind.obs_dim(),
            "observation",
            &mut obs.observation,
        )?;
        read_array(
            &get("achieved_goal")?,
            3,
            "achieved_goal",
            &mut obs.achieved_goal,
        )?;
        read_array(
            &get("desired_goal")?,
            3,
            "desired_goal",
            &mut obs.desired_goal,
        )?;
        Ok(obs)
    }
}

impl Env for PythonFetchEnv {
    fn spec(&self) -> &EnvSpec {
        &self.spec
    }

    fn reset(&mut self, seed: Option<u64>) -> Result<Obs, EnvError> {
        let obs = Python::attach(|py| -> Result<Obs, EnvError> {
            let env = self.env.bind(py);
            let kwargs = PyDict::new(py);
            if let Some(s) = seed {
                kwargs.set_item("seed", s).map_err(backend)?;
            }
            let out = env
                .call_method("reset", (), Some(&kwargs))
                .map_err(backend)?;
            let out = out.cast::<PyTuple>().map_err(|e| backend(e.to_string()))?;
            self.read_obs(&out.get_item(0).map_err(backend)?)
        })?;
        self.running = true;
        Ok(obs)
    }

    fn step(&mut self, action: &[f32]) -> Result<Step, EnvError> {
        check_action(&self.spec, action)?;
        if !self.running {
            return Err(EnvError::NotRunning);
        }
        let action: Vec<f64> = action.iter().map(|&a| f64::from(a)).collect();
        let (obs, terminated, truncated) =
            Python::attach(|py| -> Result<(Obs, bool, bool), EnvError> {
                let numpy = py.import("numpy").map_err(backend)?;
                let a = numpy.call_method1("asarray", (action,)).map_err(backend)?;
                let out = self
                    .env
                    .bind(py)
                    .call_method1("step", (a,))
                    .map_err(backend)?;
                let out = out.cast::<PyTuple>().map_err(|e| backend(e.to_string()))?;
                let obs = self.read_obs(&out.get_item(0).map_err(backend)?)?;
                let terminated: bool =
                    out.get_item(2).and_then(|v| v.extract()).map_err(backend)?;
                let truncated: bool = out.get_item(3).and_then(|v| v.extract()).map_err(backend)?;
                Ok((obs, terminated, truncated))
            })?;
        if terminated || truncated {
            self.running = false;
        }
        Ok(self.rule.step(obs, terminated, truncated))
    }

    fn compute_reward(&self, achieved: &[f32], desired: &[f32]) -> f32 {
        self.rule.reward(achieved, desired)
    }
}

impl PythonFetchEnv {
    /// Python's own `compute_reward` (float64) for goal pairs, to check the Rust one against.
    pub fn python_rewards(&self, achieved: &[f32], desired: &[f32]) -> Result<Vec<f32>, EnvError> {
        Python::attach(|py| -> Result<Vec<f32>, EnvError> {
            let numpy = py.import("numpy").map_err(backend)?;
            let shape = (achieved.len() / 3, 3);
            let to = |v: &[f32]| -> Result<Bound<'_, PyAny>, EnvError> {
                let list: Vec<f64> = v.iter().map(|&x| f64::from(x)).collect();
                numpy
                    .call_method1("asarray", (list,))
                    .and_then(|a| a.call_method1("reshape", shape))
                    .map_err(backend)
            };
            let unwrapped = self.env.bind(py).getattr("unwrapped").map_err(backend)?;
            let r = unwrapped
                .call_method1(
                    "compute_reward",
                    (to(achieved)?, to(desired)?, PyDict::new(py)),
                )
                .map_err(backend)?;
            let r: Vec<f64> = r
                .call_method0("tolist")
                .and_then(|l| l.extract())
                .map_err(backend)?;
            Ok(r.into_iter().map(|x| x as f32).collect())
        })
    }
}
