//! A2C's configuration: Stable-Baselines3's names and defaults; every field a
//! hyperparameter addressable by key path.

use gadrl_core::ConfigError;
use gadrl_nn::{Activation, OnPolicyFields};
use serde::{Deserialize, Serialize};

/// The registered agent type.
pub const NAME: &str = "a2c";

/// `agent = { type = "a2c" }`: A2C as Stable-Baselines3 runs it by default.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct A2cConfig {
    /// RMSprop's learning rate.
    pub learning_rate: f64,
    /// RMSprop's decay of the squared-gradient average.
    pub rms_prop_alpha: f64,
    /// RMSprop's ε.
    pub rms_prop_eps: f64,
    /// Steps per env per rollout (= per update).
    pub n_steps: usize,
    /// Envs stepped together.
    pub n_envs: usize,
    /// Discount.
    pub gamma: f64,
    /// GAE's λ (1 = n-step returns).
    pub gae_lambda: f64,
    /// Weight of the entropy bonus.
    pub ent_coef: f64,
    /// Weight of the value loss.
    pub vf_coef: f64,
    /// Global gradient-norm clip.
    pub max_grad_norm: f64,
    /// Normalise the rollout's advantages to mean 0, std 1.
    pub normalize_advantage: bool,
    /// Hidden widths of the policy and of the value network (separate networks).
    pub hidden: Vec<usize>,
    /// Hidden activation.
    pub activation: Activation,
    /// Initial log standard deviation of the policy.
    pub log_std_init: f64,
}

impl Default for A2cConfig {
    fn default() -> Self {
        Self {
            learning_rate: 7e-4,
            rms_prop_alpha: 0.99,
            rms_prop_eps: 1e-5,
            n_steps: 5,
            n_envs: 1,
            gamma: 0.99,
            gae_lambda: 1.0,
            ent_coef: 0.0,
            vf_coef: 0.5,
            max_grad_norm: 0.5,
            normalize_advantage: false,
            hidden: vec![64, 64],
            activation: Activation::Tanh,
            log_std_init: 0.0,
        }
    }
}

/// An [`A2cConfig`] checked by [`A2cConfig::check`]: what the agent is built from.
#[derive(Debug, Clone, PartialEq)]
pub struct CheckedA2c(A2cConfig);

impl CheckedA2c {
    /// The config.
    pub fn config(&self) -> &A2cConfig {
        &self.0
    }
}

impl A2cConfig {
    /// The fields it shares with the other on-policy algorithms, for the checks, rollout
    /// and networks `gadrl-nn` reads from them.
    pub fn fields(&self) -> OnPolicyFields<'_> {
        OnPolicyFields {
            n_steps: self.n_steps,
            n_envs: self.n_envs,
            gamma: self.gamma,
            gae_lambda: self.gae_lambda,
            ent_coef: self.ent_coef,
            vf_coef: self.vf_coef,
            max_grad_norm: self.max_grad_norm,
            hidden: &self.hidden,
            activation: self.activation,
            log_std_init: self.log_std_init,
        }
    }

    /// Checks every field once; the error names the field.
    pub fn check(&self) -> Result<CheckedA2c, ConfigError> {
        ConfigError::non_negative("learning_rate", self.learning_rate)?;
        ConfigError::within("rms_prop_alpha", self.rms_prop_alpha, 0.0, 1.0)?;
        ConfigError::positive("rms_prop_eps", self.rms_prop_eps)?;
        self.fields().check()?;
        if self.normalize_advantage && self.n_steps * self.n_envs < 2 {
            return Err(ConfigError::new(
                "normalize_advantage",
                "needs rollouts of at least 2 samples (n_steps × n_envs)",
            ));
        }
        Ok(CheckedA2c(self.clone()))
    }
}
