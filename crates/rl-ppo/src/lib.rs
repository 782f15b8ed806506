//! PPO (Schulman et al. 2017) with Stable-Baselines3's defaults, the paper's PPO baseline:
//! agent type `ppo`. Gaussian policy with a state-independent log-std and a separate value
//! network (2×64 tanh, orthogonal init), GAE, the clipped surrogate, Adam (ε 1e-5),
//! global gradient-norm clipping, per-minibatch advantage normalisation. The goal is
//! concatenated to the observation. `gadrl list` shows every default.
//!
//! Reading order: [`config`] (every hyperparameter, checked once), [`update`] (one update
//! from a full rollout, top to bottom). The rollout, the epoch and save/load are
//! [`gadrl_nn::OnPolicyAgent`], shared with A2C.
#![warn(missing_docs)]

pub mod config;
mod plugins;
pub mod update;

pub use config::{CheckedPpo, PpoConfig};
pub use plugins::plugins;
pub use update::{clipped_surrogate, Ppo, DIAGNOSTICS};

/// The agent type.
pub type PpoAgent = gadrl_nn::OnPolicyAgent<Ppo>;
