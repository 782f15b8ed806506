//! This crate's plugins, as `gadrl list` describes them.

use gadrl_core::PluginDescription;

use crate::A2cConfig;

/// A2C.
pub fn plugins() -> Vec<PluginDescription> {
    vec![PluginDescription::agent(
        "A2C with Stable-Baselines3's defaults (5-step rollouts, RMSprop)",
        A2cConfig::default(),
    )]
}
