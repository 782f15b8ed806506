//! gadrl's MuJoCo backend: the Gymnasium-Robotics v4 Fetch tasks (`mujoco.fetch_reach`,
//! `mujoco.fetch_push`, `mujoco.fetch_slide`, `mujoco.fetch_pick_and_place`) and the paper's
//! tasks on MJCF models of this repository (`mujoco.door_reach`, `mujoco.door_open`,
//! `mujoco.aubo_reach_dynamic`) stepped in real MuJoCo. Every task steps MuJoCo's C library
//! from Rust by default ([`native`], `bridge = "native"`), or runs through an embedded Python
//! interpreter (pyo3, `bridge = "python"`, the reference: the Gymnasium env for Fetch). The
//! Python side is pinned in
//! `python/requirements-mujoco.txt`; the interpreter is `python3` unless `$GADRL_PYTHON` or
//! a task's `python` field names another. The GIL is held only inside a reset or step, so
//! envs stepped from several worker threads take turns in Python and run Rust in parallel.
#![warn(missing_docs)]

#[macro_use]
mod config;
pub mod aubo;
mod convert;
pub mod door;
pub mod fetch;
mod mjcf;
pub mod native;
mod plugins;
pub mod python;

pub use aubo::{AuboDynamicEnv, MujocoAuboReachDynamicConfig};
pub use door::{DoorEnv, MujocoDoorOpenConfig, MujocoDoorReachConfig};
pub use fetch::{
    Bridge, FetchEnv, MujocoFetchPickAndPlaceConfig, MujocoFetchPushConfig, MujocoFetchReachConfig,
    MujocoFetchSlideConfig,
};
pub use plugins::plugins;

/// The task types this crate registers.
pub fn plugin_names() -> &'static [&'static str] {
    &[
        "mujoco.fetch_reach",
        "mujoco.fetch_push",
        "mujoco.fetch_slide",
        "mujoco.fetch_pick_and_place",
        "mujoco.door_reach",
        "mujoco.door_open",
        "mujoco.aubo_reach_dynamic",
    ]
}
