//! This crate's plugins, as `gadrl list` describes them.

use gadrl_core::PluginDescription;

use crate::{
    RapierAuboReachDynamicConfig, RapierDoorOpenConfig, RapierDoorReachConfig,
    RapierFetchPickAndPlaceConfig, RapierFetchPushConfig, RapierFetchReachConfig,
    RapierFetchSlideConfig,
};

/// The rapier backend's tasks (the default backend).
pub fn plugins() -> Vec<PluginDescription> {
    vec![
        PluginDescription::task(
            "FetchReach-v4 on rapier (pure Rust)",
            RapierFetchReachConfig::default(),
        ),
        PluginDescription::task(
            "FetchPush-v4 on rapier (pure Rust)",
            RapierFetchPushConfig::default(),
        ),
        PluginDescription::task(
            "FetchSlide-v4 on rapier (pure Rust)",
            RapierFetchSlideConfig::default(),
        ),
        PluginDescription::task(
            "FetchPickAndPlace-v4 on rapier (pure Rust)",
            RapierFetchPickAndPlaceConfig::default(),
        ),
        PluginDescription::task(
            "the paper's DoorOpening: reach the point by the handle (rapier, pure Rust)",
            RapierDoorReachConfig::default(),
        ),
        PluginDescription::task(
            "push the door open to at least 0.35 rad (rapier, pure Rust)",
            RapierDoorOpenConfig::default(),
        ),
        PluginDescription::task(
            "AuboReach on a servo-driven Aubo i5 arm: motion takes time (rapier, pure Rust)",
            RapierAuboReachDynamicConfig::default(),
        ),
    ]
}
