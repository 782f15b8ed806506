//! The Fetch tasks of Gymnasium-Robotics v4, stepped in real MuJoCo through the embedded
//! Python; reward and success computed in Rust from the shared task spec.

use gadrl_core::{check_action, Env, EnvError, EnvSpec, Obs, RewardKind, Step};
use gadrl_tasks::{FetchKind, GoalRule};
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyTuple};

use crate::convert::{backend, read_array};
use crate::python::ensure_ready;

/// A Fetch task on MuJoCo.
pub struct FetchEnv {
    kind: FetchKind,
    spec: EnvSpec,
    rule: GoalRule,
    env: Py<PyAny>,
    running: bool,
}

impl FetchEnv {
    /// Creates the task in the interpreter `python` (see [`crate::python::interpreter`]).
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

impl Env for FetchEnv {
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

impl FetchEnv {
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

/// Where a MuJoCo task's step runs.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Bridge {
    /// MuJoCo's C library stepped from Rust (the default): no interpreter in the step.
    #[default]
    Native,
    /// The Gymnasium-Robotics env in the embedded Python: the reference.
    Python,
}

/// The Fetch task `kind` on `bridge`.
fn fetch_on(
    bridge: Bridge,
    kind: FetchKind,
    reward: RewardKind,
    python: &str,
    name: &str,
) -> Result<Box<dyn Env>, EnvError> {
    match bridge {
        Bridge::Python => Ok(Box::new(FetchEnv::new(kind, reward, python, name)?)),
        Bridge::Native => {
            ensure_ready(python).map_err(EnvError::Backend)?;
            let library = crate::native::Library::get(python)
                .map_err(|e| EnvError::Backend(e.to_string()))?;
            let assets = crate::native::fetch_assets(python)
                .map_err(|e| EnvError::Backend(e.to_string()))?;
            Ok(Box::new(crate::native::NativeFetchEnv::new(
                library, &assets, kind, reward, name,
            )?))
        }
    }
}

mujoco_task!(
    MujocoFetchReachConfig,
    "mujoco.fetch_reach",
    RewardKind::Sparse,
    |reward, python: &str, c: &MujocoFetchReachConfig| fetch_on(
        c.bridge,
        FetchKind::Reach,
        reward,
        python,
        "mujoco.fetch_reach"
    ),
    "`mujoco.fetch_reach`: FetchReach-v4 in MuJoCo (reward sparse by default)."
);
mujoco_task!(
    MujocoFetchPushConfig,
    "mujoco.fetch_push",
    RewardKind::Sparse,
    |reward, python: &str, c: &MujocoFetchPushConfig| fetch_on(
        c.bridge,
        FetchKind::Push,
        reward,
        python,
        "mujoco.fetch_push"
    ),
    "`mujoco.fetch_push`: FetchPush-v4 in MuJoCo (reward sparse by default)."
);
mujoco_task!(
    MujocoFetchSlideConfig,
    "mujoco.fetch_slide",
    RewardKind::Sparse,
    |reward, python: &str, c: &MujocoFetchSlideConfig| fetch_on(
        c.bridge,
        FetchKind::Slide,
        reward,
        python,
        "mujoco.fetch_slide"
    ),
    "`mujoco.fetch_slide`: FetchSlide-v4 in MuJoCo (reward sparse by default)."
);
mujoco_task!(
    MujocoFetchPickAndPlaceConfig,
    "mujoco.fetch_pick_and_place",
    RewardKind::Sparse,
    |reward, python: &str, c: &MujocoFetchPickAndPlaceConfig| fetch_on(
        c.bridge,
        FetchKind::PickAndPlace,
        reward,
        python,
        "mujoco.fetch_pick_and_place"
    ),
    "`mujoco.fetch_pick_and_place`: FetchPickAndPlace-v4 in MuJoCo (reward sparse by default)."
);
