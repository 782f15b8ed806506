//! DDPG with optional hindsight experience replay, as OpenAI baselines' `her` implemented it
//! (the version Sehgal et al. tuned): agent types `ddpg_her` (HER `future`, k = 4) and
//! `ddpg` (no relabelling), one implementation. `gadrl list` shows every default.
//!
//! Three presets set the defaults: `baselines` (the default), `sb3` (Stable-Baselines3 ≥
//! 2.3's DDPG: `type = "ddpg"`, `preset = "sb3"`) and `sb3_1x` (Stable-Baselines3 1.4's
//! DDPG, as the paper ran its plain-DDPG baseline: batch 100, and after each episode as many
//! updates as the episode's steps).
//!
//! Reading order: [`config`] (every hyperparameter), [`preset`] (defaults by preset),
//! [`replay`] (episodes and HER sampling), [`transition_replay`] (the flat buffer of the
//! `steps` schedule), [`update`] (one gradient step, top to bottom), [`agent`] (rollouts,
//! both epoch schedules, save/load).
#![warn(missing_docs)]

pub mod agent;
pub mod config;
mod plugins;
pub mod preset;
pub mod replay;
pub mod transition_replay;
pub mod update;

pub use agent::{DdpgAgent, DIAGNOSTICS, SAVE_FORMAT};
pub use config::{
    CheckedDdpg, DdpgConfig, DdpgHerConfig, GradientSteps, HerConfig, HerStrategy, NoHer,
    PlainDdpgConfig, Preset, Schedule, TrainFreqUnit, UpdateOrder, Variant, WithHer,
};
pub use plugins::plugins;
pub use replay::{Episode, EpisodeReplay, EpisodeShape, Transitions};
pub use transition_replay::{Transition, TransitionReplay};
pub use update::UpdateError;
