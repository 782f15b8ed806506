//! This crate's plugins, as `gadrl list` describes them.

use gadrl_core::PluginDescription;

use crate::{
    CmaesConfig, GaConfig, GridConfig, RandomSearchConfig, SphereConfig, SyntheticEpochsConfig,
    TpeConfig,
};

/// The GA, random search, the grid, TPE, CMA-ES, and the two test objectives.
pub fn plugins() -> Vec<PluginDescription> {
    vec![
        PluginDescription::optimizer(
            "the paper's GA: rank selection, uniform crossover, flip mutation, exact pruning",
            GaConfig::default(),
        ),
        PluginDescription::optimizer(
            "uniformly random genomes under the tune's encoding",
            RandomSearchConfig::default(),
        ),
        PluginDescription::optimizer("a sweep over one or two parameters", GridConfig::default()),
        PluginDescription::optimizer(
            "tree-structured Parzen estimators (Optuna's, univariate unless multivariate = true), constant liar per batch, exact pruning",
            TpeConfig::default(),
        ),
        PluginDescription::optimizer(
            "CMA-ES on the space's unit cube, a generation per batch, IPOP restarts",
            CmaesConfig::default(),
        )
        .null_means(&[("population", "4 + ⌊3 ln d⌋ for d parameters")]),
        PluginDescription::objective(
            "minus the distance of the decoded point to a target (optimizer tests)",
            SphereConfig::default(),
        ),
        PluginDescription::objective(
            "a deterministic model of epochs-to-target as a function of the hyperparameters",
            SyntheticEpochsConfig::default(),
        ),
    ]
}
