//! This crate's plugins, as `gadrl list` describes them.

use gadrl_core::PluginDescription;

use crate::{AuboReachConfig, AuboReachRandomConfig, PointReachConfig};

/// The physics-free tasks.
pub fn plugins() -> Vec<PluginDescription> {
    vec![
        PluginDescription::task(
            "a point in 3-D moved by 0.05·action toward a goal (physics-free; tests, examples)",
            PointReachConfig::default(),
        ),
        PluginDescription::task(
            "the paper's fixed AuboReach: 4 joints, the action is the new joint state",
            AuboReachConfig::default(),
        ),
        PluginDescription::task(
            "AuboReach with random start and goal, q += 0.05·a, T 200, dense (physics-free)",
            AuboReachRandomConfig::default(),
        ),
    ]
}
