//! gadrl-tasks: what a task is, independent of physics, and the physics-free tasks.
//!
//! - [`goal`]: goal distance, sparse and dense rewards and success, shared by every task and
//!   backend.
//! - [`episode`]: the RNG, step counter and action checks every task's episode follows;
//!   [`goal_task`]: a task's spec, rule and episode with the step tail they all end with.
//! - [`expert`]: scripted experts used as sanity baselines; [`sustained`]: held and slowly
//!   varied commands, the inputs a backend's arm is measured on.
//! - [`aubo`]: the AuboReach family's joints, fixed setup and observation layout.
//! - Specs the physics backends share: [`fetch`] (with its samplers, [`fetch_layout`], and
//!   observation builders, [`fetch_obs`]) and [`fetch_expert`], [`door`],
//!   [`aubo_reach_dynamic`].
//! - The physics-free tasks, each a typetag [`gadrl_core::EnvConfig`] plugin:
//!   [`point_reach`], [`aubo_reach`] and [`aubo_reach_random`].
#![deny(missing_docs)]

pub mod aubo;
pub mod aubo_reach;
pub mod aubo_reach_dynamic;
pub mod aubo_reach_random;
pub mod door;
pub mod episode;
pub mod expert;
pub mod fetch;
pub mod fetch_expert;
pub mod fetch_layout;
pub mod fetch_obs;
pub mod goal;
pub mod goal_task;
mod plugins;
pub mod point_reach;
pub mod sustained;

pub use aubo_reach::{AuboReach, AuboReachConfig};
pub use aubo_reach_random::{AuboReachRandom, AuboReachRandomConfig};
pub use episode::{clip_component, Episode};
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
