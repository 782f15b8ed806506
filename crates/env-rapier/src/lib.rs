//! gadrl's default physics backend: the Fetch tasks of Gymnasium-Robotics v4
//! (`rapier.fetch_reach`, `rapier.fetch_push`, `rapier.fetch_slide`,
//! `rapier.fetch_pick_and_place`), the door tasks (`rapier.door_reach`, `rapier.door_open`)
//! and the servo-driven Aubo arm (`rapier.aubo_reach_dynamic`) on rapier3d, in pure Rust.
//! Layouts, sampling, observations, rewards and success come from `gadrl-tasks`, shared with
//! the MuJoCo backend; this crate holds only the physics: a driven gripper that follows
//! displacement targets the way MuJoCo's mocap weld pulls the Fetch arm, whose joints are
//! integrated with MuJoCo's equations and the model's own constants ([`fetch_arm`]),
//! fingers that grasp by friction, the table and the objects ([`fetch_scene`]); the door on
//! its damped hinge and the driven sphere that pushes it ([`door_scene`]); the Aubo's joint
//! chain with its position servos ([`aubo_scene`]).
//!
//! Every task can also start from a recorded observation ([`gadrl_core::Env::reset_to`]),
//! which is how `gadrl golden compare` replays MuJoCo's episodes on rapier.
#![warn(missing_docs)]

#[macro_use]
mod config;
pub mod aubo;
pub mod aubo_scene;
pub mod door;
pub mod door_scene;
pub mod euler;
pub mod fetch;
pub mod fetch_arm;
#[rustfmt::skip]
mod fetch_arm_data;
pub mod fetch_arm_model;
pub mod fetch_scene;
pub mod gripper;
pub mod physics;
mod plugins;
pub mod tracker;

pub use aubo::{RapierAuboReachDynamicConfig, RapierAuboReachDynamicEnv};
pub use aubo_scene::AuboScene;
pub use door::{RapierDoorEnv, RapierDoorOpenConfig, RapierDoorReachConfig};
pub use door_scene::{DoorScene, DoorState};
pub use fetch::{
    RapierFetchEnv, RapierFetchPickAndPlaceConfig, RapierFetchPushConfig, RapierFetchReachConfig,
    RapierFetchSlideConfig,
};
pub use fetch_scene::{FetchScene, FetchStart};
pub use plugins::plugins;
