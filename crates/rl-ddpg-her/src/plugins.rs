//! This crate's plugins, as `gadrl list` describes them.

use gadrl_core::PluginDescription;

use crate::{DdpgHerConfig, PlainDdpgConfig};

/// DDPG with and without HER.
pub fn plugins() -> Vec<PluginDescription> {
    vec![
        PluginDescription::agent(
            "DDPG + HER (future, k 4), the baselines preset the paper tuned",
            DdpgHerConfig::default(),
        ),
        PluginDescription::agent(
            "DDPG without HER (her.strategy none); preset = \"sb3\" gives Stable-Baselines3's DDPG",
            PlainDdpgConfig::default(),
        ),
    ]
}
