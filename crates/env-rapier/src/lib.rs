//! gadrl's default physics backend: the Fetch tasks of Gymnasium-Robotics v4
//! (`rapier.fetch_reach`, `rapier.fetch_push`, `rapier.fetch_slide`,
//! `rapier.fetch_pick_and_place`), the door tasks (`rapier.door_reach`, `rapier.door_open`)
//! and the servo-driven Aubo arm (`rapier.aubo_reach_dynamic`) on rapier3d, in pure Rust.
//! Layouts, sampling, observations, rewards and success come from `gadrl-tasks`, shared with
//! the MuJoCo backend; this crate holds only the physics: a driven gripper that follows
//! displacement targets the way MuJoCo's mocap weld pulls the Fetch arm, whose joints are
//! integrated with MuJoCo's equations and the model's own constants ([`FetchArm`]),
//! fingers that grasp by friction ([`Gripper`]), the table and the objects
//! ([`FetchScene`]); the door on its damped hinge and the driven sphere that pushes it
//! ([`DoorScene`]); the Aubo's joint chain with its position servos ([`AuboScene`]).
//!
//! Everything public is here at the crate root: the environments and their configs, the
//! scenes and what they are built from (the arm, the gripper, the rapier world
//! [`Physics`]), and the few dimensions callers check against ([`TABLE_TOP`],
//! [`FINGER_HALF`], [`PANEL_HALF`]…).
//!
//! Every task can also start from a recorded observation ([`gadrl_core::Env::reset_to`]),
//! which is how `gadrl golden compare` replays MuJoCo's episodes on rapier.
#![warn(missing_docs)]
// The modules are private and what a user needs is re-exported here: a type in a public
// signature that is not re-exported would be one a user could not name.
#![warn(unnameable_types)]

#[macro_use]
mod config;
mod aubo;
mod aubo_scene;
mod door;
mod door_scene;
mod euler;
mod fetch;
mod fetch_arm;
#[rustfmt::skip]
mod fetch_arm_data;
// Generated (scripts/fetch-arm-model.py) and kept whole: MuJoCo's own `TIMESTEP` and
// `SUBSTEPS` stay beside the constants the arm uses, though it steps at its own [`STEP`].
#[allow(dead_code)]
mod fetch_arm_model;
mod fetch_scene;
mod gripper;
mod physics;
mod plugins;
mod tracker;

pub use aubo::{RapierAuboReachDynamicConfig, RapierAuboReachDynamicEnv};
pub use aubo_scene::AuboScene;
pub use door::{RapierDoorEnv, RapierDoorOpenConfig, RapierDoorReachConfig};
pub use door_scene::{DoorScene, DoorState, HANDLE_HALF, PANEL_HALF, TIP_RADIUS};
pub use fetch::{
    RapierFetchEnv, RapierFetchPickAndPlaceConfig, RapierFetchPushConfig, RapierFetchReachConfig,
    RapierFetchSlideConfig,
};
pub use fetch_arm::{ArmStart, FetchArm, DOF, STEP};
pub use fetch_scene::{FetchScene, FetchStart, TABLE_TOP};
pub use gripper::{Gripper, FINGER_HALF, FINGER_RAISE};
pub use physics::{tag, PairRule, PairRules, Physics};
pub use plugins::plugins;
