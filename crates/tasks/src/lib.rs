//! gadrl-tasks: what a task is, independent of physics, and the physics-free tasks.
//!
//! - [`goal`]: goal distance, sparse and dense rewards and success, shared by every task and
//!   backend.
//! - [`Episode`]: the RNG, step counter and action checks every task's episode follows;
//!   [`GoalTask`]: a task's spec, rule and episode with the step tail they all end with.
//! - [`expert`]: scripted experts used as sanity baselines; [`sustained`]: held and slowly
//!   varied commands, the inputs a backend's arm is measured on.
//! - [`aubo`]: the AuboReach family's joints, fixed setup and observation layout.
//! - Specs the physics backends share: [`fetch`] (with its samplers, [`FetchLayout`], and
//!   observation builders, [`FetchState`]) and [`fetch_expert`], [`door`],
//!   [`aubo_reach_dynamic`].
//! - The physics-free tasks, each a typetag [`gadrl_core::EnvConfig`] plugin:
//!   [`point_reach`], [`aubo_reach`] and [`aubo_reach_random`].
//!
//! A module is public where it is a namespace: a task's or a family's facts, whose names
//! (`NAME`, `DT`, `MAX_EPISODE_STEPS`, `expert_action`…) repeat from one task to the next,
//! or a family of functions (`goal::distance`, `expert::for_task`). The pieces that are one
//! type each live in private modules and are re-exported here ([`Episode`], [`GoalTask`],
//! [`FetchLayout`], [`FetchState`]), as are each task's env and config.
#![deny(missing_docs)]
#![warn(unnameable_types)]

pub mod aubo;
pub mod aubo_reach;
pub mod aubo_reach_dynamic;
pub mod aubo_reach_random;
pub mod door;
mod episode;
pub mod expert;
pub mod fetch;
pub mod fetch_expert;
mod fetch_layout;
mod fetch_obs;
pub mod goal;
mod goal_task;
mod plugins;
pub mod point_reach;
pub mod sustained;

pub use aubo_reach::{AuboReach, AuboReachConfig};
pub use aubo_reach_random::{AuboReachRandom, AuboReachRandomConfig};
pub use episode::{clip_action, clip_component, Episode};
pub use fetch::FetchKind;
pub use fetch_layout::FetchLayout;
pub use fetch_obs::{FetchState, ObjectState};
pub use goal::{GoalMetric, GoalRule};
pub use goal_task::GoalTask;
pub use plugins::plugins;
pub use point_reach::{PointReach, PointReachConfig};

/// The `type` names of the task plugins this crate registers.
pub fn plugin_names() -> &'static [&'static str] {
    &[point_reach::NAME, aubo_reach::NAME, aubo_reach_random::NAME]
}
