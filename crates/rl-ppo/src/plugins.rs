//! This crate's plugin: the agent config's registration (built into the agent that
//! trains with the update), and its description for `gadrl list`.

use gadrl_core::{Agent, AgentConfig, AgentError, ConfigError, EnvSpec, PluginDescription};

use crate::update::{Ppo, DIAGNOSTICS};
use crate::{PpoAgent, PpoConfig};

/// PPO.
pub fn plugins() -> Vec<PluginDescription> {
    vec![PluginDescription::agent(
        "PPO with Stable-Baselines3's defaults (Gaussian policy, GAE, clipped surrogate)",
        PpoConfig::default(),
    )]
}

#[typetag::serde(name = "ppo")]
impl AgentConfig for PpoConfig {
    fn build(&self, spec: &EnvSpec, seed: u64) -> Result<Box<dyn Agent>, AgentError> {
        Ok(Box::new(PpoAgent::new(Ppo::new(self.check()?), spec, seed)))
    }
    fn n_envs(&self) -> usize {
        self.n_envs
    }
    fn diagnostic_names(&self) -> Vec<&'static str> {
        DIAGNOSTICS.to_vec()
    }
    fn validate(&self) -> Result<(), ConfigError> {
        self.check().map(drop)
    }
}
