//! This crate's plugins, as `gadrl list` describes them.

use gadrl_core::PluginDescription;

use crate::PpoConfig;

/// PPO.
pub fn plugins() -> Vec<PluginDescription> {
    vec![PluginDescription::agent(
        "PPO with Stable-Baselines3's defaults (Gaussian policy, GAE, clipped surrogate)",
        PpoConfig::default(),
    )]
}
