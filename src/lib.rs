//! gadrl: a genetic algorithm tunes the hyperparameters of deep RL agents for robotic
//! manipulation, with RL algorithms and physics backends that plug together through traits.
//!
//! This facade re-exports the member crates under short names and holds what wires them
//! together: the one plugin registry ([`registry::plugins`]), which links every agent,
//! backend and optimizer, the files' JSON Schema with those plugins filled in ([`schema`]),
//! and the CLI ([`cli`]) with the scene drawing of `gadrl render`
//! ([`render`]). The study runner is [`study`] (`gadrl-study`), the report [`report`]
//! (`gadrl-report`).
//!
//! ```
//! use gadrl::ga::{paper6, BinaryEncoding, Decoding};
//! use gadrl::core::Encoding;
//! let encoding = BinaryEncoding::new(paper6(), Decoding::Binary).unwrap();
//! assert_eq!(encoding.genome_len(), 66);
//! ```
#![warn(missing_docs)]

pub use gadrl_a2c as a2c;
pub use gadrl_core as core;
pub use gadrl_ddpg_her as ddpg_her;
/// The MuJoCo backend (feature `mujoco`).
#[cfg(feature = "mujoco")]
pub use gadrl_env_mujoco as env_mujoco;
pub use gadrl_env_rapier as env_rapier;
pub use gadrl_ga as ga;
pub use gadrl_nn as nn;
pub use gadrl_ppo as ppo;
pub use gadrl_report as report;
pub use gadrl_serve as serve;
pub use gadrl_study as study;
pub use gadrl_tasks as tasks;

pub mod cli;
pub mod registry;
pub mod render;
pub mod saved_agent;
pub mod schema;

pub use gadrl_study::{input, run_dir, tune_file};
