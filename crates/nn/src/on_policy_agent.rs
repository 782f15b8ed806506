//! The agent PPO and A2C share around their update: acting with the Gaussian actor-critic,
//! the epoch of `episodes × T` env steps through a rollout carried across epochs, an update
//! each time the rollout is full, save and load. An algorithm is its config and its
//! [`OnPolicyUpdate::update`]; everything else is here, once.

use std::path::Path;

use gadrl_core::{ActMode, Agent, AgentError, EnvSpec, EpochPlan, EpochStats, Obs, VecEnv};
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use serde::{Deserialize, Serialize};

use crate::{
    pack_rows_into, read_saved_agent, write_saved_agent, ActorCritic, ActorCriticShape,
    ActorCriticSnapshot, ActorCriticWorkspace, OnPolicyBuffer, OnPolicyRollout, SavedAgentFile,
};

/// The rollout shape an algorithm asks for.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RolloutSettings {
    /// Steps per env per rollout.
    pub n_steps: usize,
    /// Envs stepped together.
    pub n_envs: usize,
    /// Discount.
    pub gamma: f32,
    /// GAE's λ.
    pub gae_lambda: f32,
}

/// The networks an algorithm asks for (the input and action widths come from the task).
#[derive(Debug, Clone, PartialEq)]
pub struct NetworkSettings {
    /// Hidden widths of the policy and of the value network.
    pub hidden: Vec<usize>,
    /// Hidden activation.
    pub activation: crate::Activation,
    /// Initial log standard deviation of the policy.
    pub log_std_init: f32,
}

/// Checks the fields PPO and A2C share, under their names: the rollout's shape and
/// discounting, the loss weights and the networks. Sizes are bounded before anything is
/// allocated from them (at most 2^22 samples per rollout).
#[allow(clippy::too_many_arguments)]
pub fn check_on_policy_fields(
    n_steps: usize,
    n_envs: usize,
    gamma: f64,
    gae_lambda: f64,
    ent_coef: f64,
    vf_coef: f64,
    max_grad_norm: f64,
    hidden: &[usize],
    log_std_init: f64,
) -> Result<(), gadrl_core::ConfigError> {
    use gadrl_core::ConfigError;
    const MAX_SAMPLES: usize = 1 << 22;
    ConfigError::count("n_steps", n_steps as u64, 1 << 20)?;
    ConfigError::count("n_envs", n_envs as u64, 256)?;
    if n_steps * n_envs > MAX_SAMPLES {
        return Err(ConfigError::new(
            "n_steps",
            format!(
                "n_steps × n_envs = {} samples per rollout; at most {MAX_SAMPLES}",
                n_steps * n_envs
            ),
        ));
    }
    ConfigError::within("gamma", gamma, 0.0, 1.0)?;
    ConfigError::within("gae_lambda", gae_lambda, 0.0, 1.0)?;
    ConfigError::within("ent_coef", ent_coef, -1e3, 1e3)?;
    ConfigError::non_negative("vf_coef", vf_coef)?;
    ConfigError::positive("max_grad_norm", max_grad_norm)?;
    ConfigError::layers("hidden", hidden, 16, 4096)?;
    ConfigError::within("log_std_init", log_std_init, -20.0, 5.0)
}

/// The hyperparameters PPO's and A2C's configs share, under the same names there: the one
/// place their checks ([`check_on_policy_fields`]), their rollout ([`RolloutSettings`]) and
/// their networks ([`NetworkSettings`]) are read from them. A config lends its fields
/// (its own `fields()`); [`OnPolicyUpdate::rollout`] and [`OnPolicyUpdate::networks`] follow.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct OnPolicyFields<'a> {
    /// Steps per env per rollout.
    pub n_steps: usize,
    /// Envs stepped together.
    pub n_envs: usize,
    /// Discount.
    pub gamma: f64,
    /// GAE's λ.
    pub gae_lambda: f64,
    /// Weight of the entropy bonus.
    pub ent_coef: f64,
    /// Weight of the value loss.
    pub vf_coef: f64,
    /// Global gradient-norm clip.
    pub max_grad_norm: f64,
    /// Hidden widths of the policy and of the value network.
    pub hidden: &'a [usize],
    /// Hidden activation.
    pub activation: crate::Activation,
    /// Initial log standard deviation of the policy.
    pub log_std_init: f64,
}

impl OnPolicyFields<'_> {
    /// [`check_on_policy_fields`] on these fields.
    pub fn check(&self) -> Result<(), gadrl_core::ConfigError> {
        check_on_policy_fields(
            self.n_steps,
            self.n_envs,
            self.gamma,
            self.gae_lambda,
            self.ent_coef,
            self.vf_coef,
            self.max_grad_norm,
            self.hidden,
            self.log_std_init,
        )
    }

    /// The rollout these fields ask for (discounts in `f32`, as the rollout computes).
    pub fn rollout(&self) -> RolloutSettings {
        RolloutSettings {
            n_steps: self.n_steps,
            n_envs: self.n_envs,
            gamma: self.gamma as f32,
            gae_lambda: self.gae_lambda as f32,
        }
    }

    /// The networks these fields ask for.
    pub fn networks(&self) -> NetworkSettings {
        NetworkSettings {
            hidden: self.hidden.to_vec(),
            activation: self.activation,
            log_std_init: self.log_std_init as f32,
        }
    }
}

/// What one update did.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct UpdateReport {
    /// Gradient steps taken.
    pub gradient_steps: u64,
    /// The algorithm's diagnostics, in the order of [`OnPolicyUpdate::DIAGNOSTICS`].
    pub diagnostics: Vec<f64>,
}

/// An on-policy algorithm: the update from a full rollout.
pub trait OnPolicyUpdate: Send + 'static {
    /// The registered agent type.
    const NAME: &'static str;
    /// The diagnostics every update reports (means over its gradient steps), fixed names.
    const DIAGNOSTICS: &'static [&'static str];
    /// The hyperparameters it shares with the other on-policy algorithms (its config's).
    fn fields(&self) -> OnPolicyFields<'_>;
    /// The rollout it learns from: its [`OnPolicyFields::rollout`].
    fn rollout(&self) -> RolloutSettings {
        self.fields().rollout()
    }
    /// The networks it trains: its [`OnPolicyFields::networks`].
    fn networks(&self) -> NetworkSettings {
        self.fields().networks()
    }
    /// Learns from a full rollout (advantages and returns computed).
    fn update(
        &mut self,
        ac: &mut ActorCritic,
        buffer: &OnPolicyBuffer,
        rng: &mut ChaCha8Rng,
    ) -> Result<UpdateReport, AgentError>;
    /// The config, for the saved agent.
    fn config_json(&self) -> serde_json::Value;
}

/// An on-policy agent: the networks, the carried rollout and the algorithm.
pub struct OnPolicyAgent<U: OnPolicyUpdate> {
    update: U,
    ac: ActorCritic,
    spec: EnvSpec,
    rollout: OnPolicyRollout,
    rng: ChaCha8Rng,
    input: Vec<f32>,
    ws: ActorCriticWorkspace,
    actions: Vec<f32>,
    log_probs: Vec<f32>,
}

/// What a saved on-policy agent holds.
#[derive(Serialize, Deserialize)]
struct SavedAgent {
    format: String,
    agent_type: String,
    gadrl_version: String,
    config: serde_json::Value,
    spec: EnvSpec,
    networks: ActorCriticSnapshot,
}

impl SavedAgentFile for SavedAgent {
    fn format(&self) -> &str {
        &self.format
    }
    fn agent_type(&self) -> &str {
        &self.agent_type
    }
}

fn format_of(name: &str) -> String {
    format!("gadrl-{name}/1")
}

impl<U: OnPolicyUpdate> OnPolicyAgent<U> {
    /// An agent of `update` for `spec` (network input = observation + goal), with the
    /// networks `update` asks for, seeded with `seed`.
    pub fn new(update: U, spec: &EnvSpec, seed: u64) -> Self {
        let mut rng = ChaCha8Rng::seed_from_u64(seed);
        let nets = update.networks();
        let shape = ActorCriticShape {
            input: spec.obs_dim + spec.goal_dim,
            action: spec.action_dim,
            hidden: nets.hidden,
            activation: nets.activation,
        };
        let ac = ActorCritic::new(&shape, nets.log_std_init, &mut rng);
        let r = update.rollout();
        Self {
            rollout: OnPolicyRollout::new(r.n_steps, r.n_envs, shape.input, shape.action),
            update,
            ac,
            spec: spec.clone(),
            rng,
            input: Vec::new(),
            ws: ActorCriticWorkspace::default(),
            actions: Vec::new(),
            log_probs: Vec::new(),
        }
    }

    /// The networks.
    pub fn networks(&self) -> &ActorCritic {
        &self.ac
    }

    /// The networks, mutable (tests that fix weights).
    pub fn networks_mut(&mut self) -> &mut ActorCritic {
        &mut self.ac
    }

    /// The algorithm.
    pub fn algorithm(&self) -> &U {
        &self.update
    }
}

impl<U: OnPolicyUpdate> Agent for OnPolicyAgent<U> {
    fn act(&mut self, obs: &Obs, mode: ActMode, action: &mut [f32]) -> Result<(), AgentError> {
        if action.len() != self.spec.action_dim {
            return Err(AgentError::ActionBuffer {
                expected: self.spec.action_dim,
                got: action.len(),
            });
        }
        let blocks = [
            (&obs.observation[..], self.spec.obs_dim),
            (&obs.desired_goal[..], self.spec.goal_dim),
        ];
        pack_rows_into(&mut self.input, &blocks, 1);
        self.ac
            .forward(&self.input, 1, &mut self.ws)
            .map_err(|e| AgentError::Internal(Box::new(e)))?;
        let sample = mode == ActMode::Explore;
        self.ac.actions_into(
            &self.ws,
            sample,
            &mut self.rng,
            &mut self.actions,
            &mut self.log_probs,
        );
        action.copy_from_slice(&self.actions);
        Ok(())
    }

    /// `plan.episodes × T` env steps (rounded up to whole steps of every env), the rollout
    /// carried across epoch ends; an update whenever it holds `n_steps` of every env.
    fn train_epoch(
        &mut self,
        envs: &mut VecEnv,
        plan: &EpochPlan,
    ) -> Result<EpochStats, AgentError> {
        let settings = self.update.rollout();
        let budget = (plan.episodes * self.spec.max_episode_steps) as u64;
        let mut stats = EpochStats::default();
        let mut sums = vec![0.0f64; U::DIAGNOSTICS.len()];
        let mut updates = 0u64;
        while stats.env_steps < budget {
            let got = self.rollout.step(&self.ac, envs, &mut self.rng)?;
            stats.env_steps += got.env_steps;
            stats.episodes += got.episodes;
            if self.rollout.buffer.is_full() {
                self.rollout
                    .finish(&self.ac, settings.gamma, settings.gae_lambda)?;
                let report =
                    self.update
                        .update(&mut self.ac, &self.rollout.buffer, &mut self.rng)?;
                self.rollout.clear();
                stats.gradient_steps += report.gradient_steps;
                for (s, v) in sums.iter_mut().zip(&report.diagnostics) {
                    *s += v;
                }
                updates += 1;
            }
        }
        stats.diagnostics = U::DIAGNOSTICS
            .iter()
            .zip(sums)
            .map(|(name, sum)| {
                let mean = if updates == 0 {
                    f64::NAN
                } else {
                    sum / updates as f64
                };
                (name.to_string(), mean)
            })
            .collect();
        Ok(stats)
    }

    fn save(&self, path: &Path) -> Result<(), AgentError> {
        let saved = SavedAgent {
            format: format_of(U::NAME),
            agent_type: U::NAME.into(),
            gadrl_version: gadrl_core::VERSION.into(),
            config: self.update.config_json(),
            spec: self.spec.clone(),
            networks: self.ac.snapshot(),
        };
        write_saved_agent(path, &saved)
    }

    fn load(&mut self, path: &Path) -> Result<(), AgentError> {
        let saved: SavedAgent = read_saved_agent(path, &format_of(U::NAME), U::NAME)?;
        self.ac
            .restore(&saved.networks)
            .map_err(|e| AgentError::SavedAgent {
                path: path.to_path_buf(),
                reason: e.to_string(),
            })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_shared_checks_name_the_field_and_bound_the_rollout() {
        let ok = |n_steps, n_envs, gamma, hidden: &[usize]| {
            check_on_policy_fields(n_steps, n_envs, gamma, 0.95, 0.0, 0.5, 0.5, hidden, 0.0)
        };
        assert!(ok(2048, 1, 0.99, &[64, 64]).is_ok());
        assert_eq!(ok(1 << 20, 256, 0.99, &[64]).unwrap_err().path, "n_steps");
        assert_eq!(ok(5, 0, 0.99, &[64]).unwrap_err().path, "n_envs");
        assert_eq!(ok(5, 1, 1.5, &[64]).unwrap_err().path, "gamma");
        assert_eq!(ok(5, 1, 0.99, &[]).unwrap_err().path, "hidden");
    }
}
