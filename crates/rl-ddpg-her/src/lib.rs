//! DDPG with optional hindsight experience replay, as OpenAI baselines' `her` implemented it
//! (the version Sehgal et al. tuned): agent types `ddpg_her` (HER `future`, k = 4) and
//! `ddpg` (no relabelling), one implementation. `gadrl list` shows every default.
//!
//! Reading order: [`config`] (every hyperparameter), [`replay`] (episodes and HER
//! sampling), [`update`] (one gradient step, top to bottom), [`agent`] (rollouts, the epoch,
//! save/load).
#![warn(missing_docs)]

pub mod agent;
pub mod config;
pub mod replay;
pub mod update;

pub use agent::{DdpgAgent, DIAGNOSTICS, SAVE_FORMAT};
pub use config::{
    CheckedDdpg, DdpgConfig, DdpgHerConfig, HerConfig, HerStrategy, NoHer, PlainDdpgConfig,
    Variant, WithHer,
};
pub use replay::{Episode, EpisodeReplay, EpisodeShape, Transitions};
pub use update::UpdateError;

/// The agent types this crate registers.
pub fn plugin_names() -> &'static [&'static str] {
    &[WithHer::NAME, NoHer::NAME]
}
