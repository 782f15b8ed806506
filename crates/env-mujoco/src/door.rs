//! `mujoco.door_reach` (the paper's DoorOpening): an MJCF model of this repository
//! (`models/door.xml`) stepped with the `mujoco` package by `src/door.py`; reward and
//! success from the shared goal rule (within 0.09 m of the target point fixed at reset).

use std::ffi::CString;

use gadrl_core::{ConfigError, Env, EnvConfig, EnvError, EnvSpec, Obs, RewardKind, Step};
use gadrl_tasks::{door as spec, Episode, GoalRule};
use pyo3::prelude::*;
use pyo3::types::PyModule;
use serde::{Deserialize, Serialize};

use crate::fetch::read_array;
use crate::python::{ensure_ready, interpreter};

/// The door model.
pub const DOOR_XML: &str = include_str!("../models/door.xml");
const DOOR_PY: &str = include_str!("door.py");
use gadrl_tasks::door::{ACTION_DIM, OBS_DIM as DOOR_OBS_DIM};

fn backend(e: impl std::fmt::Display) -> EnvError {
    EnvError::Backend(e.to_string())
}

/// The door task on MuJoCo.
pub struct DoorEnv {
    spec: EnvSpec,
    rule: GoalRule,
    door: Py<PyAny>,
    /// Step count and truncation at T (the door's own RNG lives in Python).
    episode: Episode,
}

fn read(obj: &Bound<'_, PyAny>, key: &str, n: usize) -> Result<Vec<f32>, EnvError> {
    let item = obj.get_item(key).map_err(backend)?;
    let mut out = Vec::with_capacity(n);
    read_array(&item, n, key, &mut out)?;
    Ok(out)
}

fn to_obs(obj: &Bound<'_, PyAny>) -> Result<Obs, EnvError> {
    Ok(Obs {
        observation: read(obj, "observation", DOOR_OBS_DIM)?,
        achieved_goal: read(obj, "achieved_goal", 3)?,
        desired_goal: read(obj, "desired_goal", 3)?,
    })
}

impl DoorEnv {
    /// The door task in the interpreter `python`.
    pub fn new(reward: RewardKind, python: &str) -> Result<Self, EnvError> {
        ensure_ready(python).map_err(EnvError::Backend)?;
        let door = Python::attach(|py| -> PyResult<Py<PyAny>> {
            let code = CString::new(DOOR_PY)
                .map_err(|e| pyo3::exceptions::PyValueError::new_err(e.to_string()))?;
            let module = PyModule::from_code(py, &code, c"door.py", c"gadrl_door")?;
            Ok(module.getattr("Door")?.call1((DOOR_XML,))?.unbind())
        })
        .map_err(backend)?;
        Ok(Self {
            spec: EnvSpec {
                name: "mujoco.door_reach".into(),
                obs_dim: DOOR_OBS_DIM,
                goal_dim: 3,
                action_dim: ACTION_DIM,
                action_low: vec![-1.0; ACTION_DIM],
                action_high: vec![1.0; ACTION_DIM],
                max_episode_steps: 50,
                dt: 0.04,
                epoch_episodes: 20,
            },
            rule: spec::reach_rule(reward),
            door,
            episode: Episode::new(0),
        })
    }

    /// The hinge angle in radians.
    pub fn hinge_angle(&self) -> Result<f32, EnvError> {
        Python::attach(|py| -> PyResult<f64> {
            self.door.bind(py).call_method0("hinge_angle")?.extract()
        })
        .map(|a| a as f32)
        .map_err(backend)
    }
}

impl Env for DoorEnv {
    fn spec(&self) -> &EnvSpec {
        &self.spec
    }

    fn reset(&mut self, seed: Option<u64>) -> Result<Obs, EnvError> {
        let obs = Python::attach(|py| -> Result<Obs, EnvError> {
            let out = self
                .door
                .bind(py)
                .call_method1("reset", (seed,))
                .map_err(backend)?;
            to_obs(&out)
        })?;
        self.episode.begin(None);
        Ok(obs)
    }

    fn step(&mut self, action: &[f32]) -> Result<Step, EnvError> {
        let action = self.episode.action(&self.spec, action)?;
        let a: Vec<f64> = action.iter().map(|&x| f64::from(x)).collect();
        let obs = Python::attach(|py| -> Result<Obs, EnvError> {
            let out = self
                .door
                .bind(py)
                .call_method1("step", (a,))
                .map_err(backend)?;
            to_obs(&out)
        })?;
        let truncated = self.episode.advance(&self.spec);
        Ok(self.rule.step(obs, false, truncated))
    }

    fn compute_reward(&self, achieved: &[f32], desired: &[f32]) -> f32 {
        self.rule.reward(achieved, desired)
    }
}

/// `mujoco.door_reach`: reach the target point near the door handle.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct MujocoDoorReachConfig {
    /// Sparse (default) or dense reward.
    pub reward: RewardKind,
    /// The Python interpreter whose packages to use (default `$GADRL_PYTHON`, else `python3`).
    pub python: Option<String>,
}

#[typetag::serde(name = "mujoco.door_reach")]
impl EnvConfig for MujocoDoorReachConfig {
    fn build(&self, seed: u64) -> Result<Box<dyn Env>, EnvError> {
        let mut env = DoorEnv::new(self.reward, &interpreter(self.python.as_deref()))?;
        env.reset(Some(seed))?;
        Ok(Box::new(env))
    }

    fn validate(&self) -> Result<(), ConfigError> {
        ensure_ready(&interpreter(self.python.as_deref()))
            .map_err(|e| ConfigError::new("python", e))
    }
}
