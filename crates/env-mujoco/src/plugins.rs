//! This crate's plugins, as `gadrl list` describes them.

use gadrl_core::PluginDescription;

use crate::{
    MujocoAuboReachDynamicConfig, MujocoDoorOpenConfig, MujocoDoorReachConfig,
    MujocoFetchPickAndPlaceConfig, MujocoFetchPushConfig, MujocoFetchReachConfig,
    MujocoFetchSlideConfig,
};

/// What the tasks' `null` defaults mean.
const NULLS: &[(&str, &str)] = &[("python", "$GADRL_PYTHON, else python3")];

/// The MuJoCo backend's tasks.
pub fn plugins() -> Vec<PluginDescription> {
    let tasks = vec![
        PluginDescription::task(
            "FetchReach-v4 in MuJoCo (native, or the Gymnasium env on the Python bridge)",
            MujocoFetchReachConfig::default(),
        ),
        PluginDescription::task(
            "FetchPush-v4 in MuJoCo (native, or the Gymnasium env on the Python bridge)",
            MujocoFetchPushConfig::default(),
        ),
        PluginDescription::task(
            "FetchSlide-v4 in MuJoCo (native, or the Gymnasium env on the Python bridge)",
            MujocoFetchSlideConfig::default(),
        ),
        PluginDescription::task(
            "FetchPickAndPlace-v4 in MuJoCo (native, or the Gymnasium env on the Python bridge)",
            MujocoFetchPickAndPlaceConfig::default(),
        ),
        PluginDescription::task(
            "the paper's DoorOpening: reach the point by the handle (MJCF model, native or Python bridge)",
            MujocoDoorReachConfig::default(),
        ),
        PluginDescription::task(
            "push the door open to at least 0.35 rad (MJCF model, native or Python bridge)",
            MujocoDoorOpenConfig::default(),
        ),
        PluginDescription::task(
            "AuboReach on a servo-driven Aubo i5 arm: motion takes time (MJCF model, native or Python bridge)",
            MujocoAuboReachDynamicConfig::default(),
        ),
    ];
    tasks.into_iter().map(|t| t.null_means(NULLS)).collect()
}
