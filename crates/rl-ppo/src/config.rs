//! PPO's configuration: Stable-Baselines3's names and defaults; every field a hyperparameter
//! addressable by key path (`learning_rate`, `clip_range`, `hidden`).

use gadrl_core::ConfigError;
use gadrl_nn::{Activation, OnPolicyFields};
use serde::{Deserialize, Serialize};

/// The registered agent type.
pub const NAME: &str = "ppo";

/// `agent = { type = "ppo" }`: PPO as Stable-Baselines3 runs it by default.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct PpoConfig {
    /// Adam's learning rate.
    pub learning_rate: f64,
    /// Adam's ε (Stable-Baselines3 uses 1e-5, not PyTorch's 1e-8).
    pub adam_eps: f64,
    /// Steps per env per rollout.
    pub n_steps: usize,
    /// Envs stepped together (the rollout holds `n_steps × n_envs` samples).
    pub n_envs: usize,
    /// Minibatch size.
    pub batch_size: usize,
    /// Passes over the rollout per update.
    pub n_epochs: usize,
    /// Discount.
    pub gamma: f64,
    /// GAE's λ.
    pub gae_lambda: f64,
    /// The surrogate's clip: ratios outside `[1 − clip_range, 1 + clip_range]` give no
    /// gradient.
    pub clip_range: f64,
    /// Weight of the entropy bonus.
    pub ent_coef: f64,
    /// Weight of the value loss.
    pub vf_coef: f64,
    /// Global gradient-norm clip.
    pub max_grad_norm: f64,
    /// Normalise the advantages of each minibatch to mean 0, std 1.
    pub normalize_advantage: bool,
    /// Hidden widths of the policy and of the value network (separate networks).
    pub hidden: Vec<usize>,
    /// Hidden activation.
    pub activation: Activation,
    /// Initial log standard deviation of the policy.
    pub log_std_init: f64,
}

impl Default for PpoConfig {
    fn default() -> Self {
        Self {
            learning_rate: 3e-4,
            adam_eps: 1e-5,
            n_steps: 2048,
            n_envs: 1,
            batch_size: 64,
            n_epochs: 10,
            gamma: 0.99,
            gae_lambda: 0.95,
            clip_range: 0.2,
            ent_coef: 0.0,
            vf_coef: 0.5,
            max_grad_norm: 0.5,
            normalize_advantage: true,
            hidden: vec![64, 64],
            activation: Activation::Tanh,
            log_std_init: 0.0,
        }
    }
}

/// A [`PpoConfig`] checked by [`PpoConfig::check`]: what the agent is built from.
#[derive(Debug, Clone, PartialEq)]
pub struct CheckedPpo(PpoConfig);

impl CheckedPpo {
    /// The config.
    pub fn config(&self) -> &PpoConfig {
        &self.0
    }
}

impl PpoConfig {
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
    pub fn check(&self) -> Result<CheckedPpo, ConfigError> {
        ConfigError::non_negative("learning_rate", self.learning_rate)?;
        ConfigError::positive("adam_eps", self.adam_eps)?;
        self.fields().check()?;
        ConfigError::count("batch_size", self.batch_size as u64, 1 << 22)?;
        if self.normalize_advantage && self.batch_size < 2 {
            return Err(ConfigError::new(
                "batch_size",
                "normalize_advantage needs minibatches of at least 2",
            ));
        }
        ConfigError::count("n_epochs", self.n_epochs as u64, 10_000)?;
        ConfigError::positive("clip_range", self.clip_range)?;
        Ok(CheckedPpo(self.clone()))
    }
}
