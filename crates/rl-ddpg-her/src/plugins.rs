//! This crate's plugins, as `gadrl list` describes them.

use gadrl_core::PluginDescription;

use crate::{DdpgHerConfig, PlainDdpgConfig};

/// What the agents' `null` defaults mean.
const NULLS: &[(&str, &str)] = &[
    (
        "n_cycles",
        "epoch episodes / (workers × rollout_batch_size)",
    ),
    ("max_u", "the task's action bound"),
    ("clip_return", "1 / (1 − gamma)"),
];

/// DDPG with and without HER.
pub fn plugins() -> Vec<PluginDescription> {
    vec![
        PluginDescription::agent(
            "DDPG + HER (future, k 4), the baselines preset the paper tuned",
            DdpgHerConfig::default(),
        )
        .null_means(NULLS),
        PluginDescription::agent(
            "DDPG without HER (her.strategy none); preset = \"sb3\" gives Stable-Baselines3's DDPG",
            PlainDdpgConfig::default(),
        )
        .null_means(NULLS),
    ]
}
