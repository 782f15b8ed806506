//! The Fetch tasks of Gymnasium-Robotics v4 (`mujoco.fetch_reach`, `mujoco.fetch_push`,
//! `mujoco.fetch_slide`, `mujoco.fetch_pick_and_place`) on either bridge: the envs rewritten on
//! MuJoCo's C library ([`NativeFetchEnv`], the default) or the Gymnasium envs in the embedded
//! Python (`PythonFetchEnv`, feature `python`); reward and success computed in Rust from the
//! shared task spec either way.

use gadrl_core::{Env, EnvError, EnvSpec, Obs, RewardKind, Step};
use gadrl_tasks::FetchKind;

use crate::native::{fetch_assets, Library, NativeFetchEnv};
#[cfg(feature = "python")]
use crate::python::PythonFetchEnv;
use crate::Bridge;

/// Where a Fetch task runs: each bridge's env.
// The native env, the default, is kept inline (no indirection in its step): a config boxes the
// whole env anyway.
#[allow(clippy::large_enum_variant)]
enum FetchSim {
    Native(NativeFetchEnv),
    #[cfg(feature = "python")]
    Python(PythonFetchEnv),
}

/// A Fetch task on MuJoCo, on either bridge.
pub struct FetchEnv {
    sim: FetchSim,
}

impl FetchEnv {
    /// The task `kind` (registered as `name`) on `bridge` (the native library, or the
    /// interpreter `python`). There is no `FetchEnv::new`: that name made the Python env
    /// (now [`crate::python`]'s `PythonFetchEnv::new`), and would change bridge unseen.
    pub fn on(
        bridge: Bridge,
        kind: FetchKind,
        reward: RewardKind,
        python: &str,
        name: &str,
    ) -> Result<Self, EnvError> {
        let sim = match bridge {
            Bridge::Native => {
                let library = Library::for_env(python)?;
                let assets = fetch_assets(python).map_err(|e| EnvError::Backend(e.to_string()))?;
                FetchSim::Native(NativeFetchEnv::new(library, &assets, kind, reward, name)?)
            }
            #[cfg(feature = "python")]
            Bridge::Python => FetchSim::Python(PythonFetchEnv::new(kind, reward, python, name)?),
            #[cfg(not(feature = "python"))]
            Bridge::Python => return Err(crate::bridge::python_missing().into()),
        };
        Ok(Self { sim })
    }

    /// The bridge its steps run on.
    pub fn bridge(&self) -> Bridge {
        match self.sim {
            FetchSim::Native(_) => Bridge::Native,
            #[cfg(feature = "python")]
            FetchSim::Python(_) => Bridge::Python,
        }
    }

    /// The bridge's env.
    fn env(&self) -> &dyn Env {
        match &self.sim {
            FetchSim::Native(env) => env,
            #[cfg(feature = "python")]
            FetchSim::Python(env) => env,
        }
    }

    /// The bridge's env, to step.
    fn env_mut(&mut self) -> &mut dyn Env {
        match &mut self.sim {
            FetchSim::Native(env) => env,
            #[cfg(feature = "python")]
            FetchSim::Python(env) => env,
        }
    }
}

impl Env for FetchEnv {
    fn spec(&self) -> &EnvSpec {
        self.env().spec()
    }

    fn reset(&mut self, seed: Option<u64>) -> Result<Obs, EnvError> {
        self.env_mut().reset(seed)
    }

    fn step(&mut self, action: &[f32]) -> Result<Step, EnvError> {
        self.env_mut().step(action)
    }

    fn compute_reward(&self, achieved: &[f32], desired: &[f32]) -> f32 {
        self.env().compute_reward(achieved, desired)
    }
}

mujoco_task!(
    MujocoFetchReachConfig,
    "mujoco.fetch_reach",
    RewardKind::Sparse,
    |reward, python: &str, c: &MujocoFetchReachConfig| FetchEnv::on(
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
    |reward, python: &str, c: &MujocoFetchPushConfig| FetchEnv::on(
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
    |reward, python: &str, c: &MujocoFetchSlideConfig| FetchEnv::on(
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
    |reward, python: &str, c: &MujocoFetchPickAndPlaceConfig| FetchEnv::on(
        c.bridge,
        FetchKind::PickAndPlace,
        reward,
        python,
        "mujoco.fetch_pick_and_place"
    ),
    "`mujoco.fetch_pick_and_place`: FetchPickAndPlace-v4 in MuJoCo (reward sparse by default)."
);
