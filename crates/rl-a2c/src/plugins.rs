//! This crate's plugin: the agent config's registration (built into the agent that
//! trains with the update), and its description for `gadrl list`.

use gadrl_core::{Agent, AgentConfig, AgentError, ConfigError, EnvSpec, PluginDescription};

use crate::update::{A2c, DIAGNOSTICS};
use crate::{A2cAgent, A2cConfig};

/// A2C.
pub fn plugins() -> Vec<PluginDescription> {
    vec![PluginDescription::agent(
        "A2C with Stable-Baselines3's defaults (5-step rollouts, RMSprop)",
        A2cConfig::default(),
    )]
}

#[typetag::serde(name = "a2c")]
impl AgentConfig for A2cConfig {
    fn build(&self, spec: &EnvSpec, seed: u64) -> Result<Box<dyn Agent>, AgentError> {
        Ok(Box::new(A2cAgent::new(A2c::new(self.check()?), spec, seed)))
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
