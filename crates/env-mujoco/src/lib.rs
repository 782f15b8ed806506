//! gadrl's MuJoCo backend: the Gymnasium-Robotics v4 Fetch tasks (`mujoco.fetch_reach`,
//! `mujoco.fetch_push`, `mujoco.fetch_slide`, `mujoco.fetch_pick_and_place`) and the paper's
//! tasks on MJCF models of this repository (`mujoco.door_reach`, `mujoco.door_open`,
//! `mujoco.aubo_reach_dynamic`) stepped in real MuJoCo.
//!
//! Each task is one env type ([`FetchEnv`], [`DoorEnv`], [`AuboDynamicEnv`]) and one config
//! per task name; the config's `bridge` ([`Bridge`]) picks where it steps, and the two backends
//! have the same shape (a Fetch env, a door and an Aubo simulation each):
//! - [`native`] (`bridge = "native"`, the default, in every build): MuJoCo's C library stepped
//!   from Rust, with no interpreter embedded;
//! - [`python`] (`bridge = "python"`, the reference: the Gymnasium env for Fetch): the
//!   embedded interpreter through pyo3, with the cargo feature `python` (on by default). A
//!   build without it runs natively only, and a config asking for the Python bridge is a
//!   config error that names the feature.
//!
//! Both find MuJoCo through the Python packages pinned in `python/requirements-mujoco.txt`
//! (the native bridge runs the interpreter to find the wheel's library and Gymnasium's
//! models); the interpreter is `python3` unless `$GADRL_PYTHON` or a task's `python` field
//! names another.
#![warn(missing_docs)]

#[macro_use]
mod config;
pub mod aubo;
mod bridge;
pub mod door;
pub mod fetch;
pub mod native;
mod plugins;
pub mod python;

pub use aubo::{AuboDynamicEnv, MujocoAuboReachDynamicConfig};
pub use bridge::Bridge;
pub use door::{DoorEnv, MujocoDoorOpenConfig, MujocoDoorReachConfig};
pub use fetch::{
    FetchEnv, MujocoFetchPickAndPlaceConfig, MujocoFetchPushConfig, MujocoFetchReachConfig,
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
