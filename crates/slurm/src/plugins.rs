//! This crate's plugins, as `gadrl list` describes them.

use gadrl_core::PluginDescription;

use crate::SlurmConfig;

/// The Slurm executor.
pub fn plugins() -> Vec<PluginDescription> {
    vec![PluginDescription::executor(
        "each batch a Slurm job array of `gadrl evaluate` tasks (the tune directory on a shared filesystem)",
        SlurmConfig::default(),
    )
    .null_means(&[
        ("partition", "the cluster's default partition"),
        ("time", "the partition's time limit"),
    ])]
}
