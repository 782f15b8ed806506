//! A2C (Mnih et al. 2016, synchronous) with Stable-Baselines3's defaults, the paper's A2C
//! baseline: agent type `a2c`. The same Gaussian actor-critic as PPO (2×64 tanh, orthogonal
//! init, state-independent log-std); 5-step rollouts, GAE with λ = 1 (plain n-step
//! returns), one gradient step on the whole rollout, RMSprop (α 0.99, ε 1e-5), global
//! gradient-norm clipping, no advantage normalisation. `gadrl list` shows every default.
//!
//! Reading order: [`config`], then [`update`] (top to bottom). The rollout, the epoch and
//! save/load are [`gadrl_nn::OnPolicyAgent`], shared with PPO.
#![warn(missing_docs)]

pub mod config;
mod plugins;
pub mod update;

pub use config::{A2cConfig, CheckedA2c};
pub use plugins::plugins;
pub use update::{A2c, DIAGNOSTICS};

/// The agent type.
pub type A2cAgent = gadrl_nn::OnPolicyAgent<A2c>;
