//! One A2C update from a full rollout, read top to bottom: the policy-gradient loss
//! `−mean(A·log π(a|s))`, the value loss and the entropy bonus on the whole rollout, their
//! gradients through the Gaussian head and both networks, one global gradient-norm clip and
//! one RMSprop step.

use gadrl_core::{AgentError, EnvSpec};
use gadrl_nn::{
    gaussian, ActorCritic, ActorCriticWorkspace, OnPolicyBuffer, OnPolicyUpdate, PartsOptimizer,
    Rmsprop, RmspropSettings, RolloutSettings, UpdateReport,
};
use rand_chacha::ChaCha8Rng;

use crate::config::{A2cConfig, CheckedA2c, NAME};
use crate::A2cAgent;

/// What an update reports, Stable-Baselines3's names: the policy-gradient loss, the value
/// loss, the policy's entropy, and the fraction of the returns' variance the rollout's
/// values explain.
pub const DIAGNOSTICS: [&str; 4] = ["policy_loss", "value_loss", "entropy", "explained_variance"];

/// A2C's state between updates: its config, RMSprop's averages, reused buffers.
pub struct A2c {
    config: A2cConfig,
    rmsprop: Option<PartsOptimizer<Rmsprop>>,
    advantages: Vec<f32>,
    d_means: Vec<f32>,
    d_log_std: Vec<f32>,
    d_values: Vec<f32>,
    dm: Vec<f32>,
    dl: Vec<f32>,
    grads: Vec<Vec<f32>>,
    ws: ActorCriticWorkspace,
}

impl A2c {
    /// The algorithm for a checked config.
    pub fn new(checked: CheckedA2c) -> Self {
        Self {
            config: checked.config().clone(),
            rmsprop: None,
            advantages: Vec::new(),
            d_means: Vec::new(),
            d_log_std: Vec::new(),
            d_values: Vec::new(),
            dm: Vec::new(),
            dl: Vec::new(),
            grads: Vec::new(),
            ws: ActorCriticWorkspace::default(),
        }
    }

    /// An A2C agent for a task of `spec`, initialised from `seed`.
    pub fn agent(checked: CheckedA2c, spec: &EnvSpec, seed: u64) -> A2cAgent {
        let c = checked.config().clone();
        A2cAgent::new(
            Self::new(checked),
            spec,
            &c.hidden,
            c.activation,
            c.log_std_init as f32,
            seed,
        )
    }

    /// The config.
    pub fn config(&self) -> &A2cConfig {
        &self.config
    }
}

impl OnPolicyUpdate for A2c {
    const NAME: &'static str = NAME;
    const DIAGNOSTICS: &'static [&'static str] = &DIAGNOSTICS;

    fn rollout(&self) -> RolloutSettings {
        RolloutSettings {
            n_steps: self.config.n_steps,
            n_envs: self.config.n_envs,
            gamma: self.config.gamma as f32,
            gae_lambda: self.config.gae_lambda as f32,
        }
    }

    fn update(
        &mut self,
        ac: &mut ActorCritic,
        b: &OnPolicyBuffer,
        _rng: &mut ChaCha8Rng,
    ) -> Result<UpdateReport, AgentError> {
        let c = &self.config;
        let (ent_coef, vf_coef) = (c.ent_coef as f32, c.vf_coef as f32);
        let settings = RmspropSettings {
            lr: c.learning_rate,
            alpha: c.rms_prop_alpha,
            eps: c.rms_prop_eps,
        };
        let rmsprop = self
            .rmsprop
            .get_or_insert_with(|| ac.optimizer(|sizes| Rmsprop::new(settings, sizes)));
        if self.grads.is_empty() {
            self.grads = ac.zeros_like_params();
        }
        let (n, ad) = (b.samples(), ac.action_dim());
        self.advantages.clone_from(&b.advantages);
        if c.normalize_advantage && n > 1 {
            let mean = self.advantages.iter().sum::<f32>() / n as f32;
            let var = self
                .advantages
                .iter()
                .map(|a| (a - mean).powi(2))
                .sum::<f32>()
                / (n - 1) as f32;
            let std = var.sqrt() + 1e-8;
            self.advantages
                .iter_mut()
                .for_each(|a| *a = (*a - mean) / std);
        }
        ac.forward(&b.inputs, n, &mut self.ws)
            .map_err(|e| AgentError::Internal(Box::new(e)))?;

        // The policy gradient −mean(A·log π(a|s)) through the Gaussian head.
        self.d_means.clear();
        self.d_means.resize(n * ad, 0.0);
        self.d_log_std.clear();
        self.d_log_std.resize(ad, 0.0);
        self.dm.resize(ad, 0.0);
        self.dl.resize(ad, 0.0);
        let mut policy_loss = 0.0f64;
        for i in 0..n {
            let mean = &self.ws.means()[i * ad..(i + 1) * ad];
            let action = &b.actions[i * ad..(i + 1) * ad];
            let a = self.advantages[i];
            policy_loss -= f64::from(a * gaussian::log_prob(mean, &ac.log_std, action)) / n as f64;
            gaussian::log_prob_gradients(mean, &ac.log_std, action, &mut self.dm, &mut self.dl);
            let d = -a / n as f32;
            for j in 0..ad {
                self.d_means[i * ad + j] = d * self.dm[j];
                self.d_log_std[j] += d * self.dl[j];
            }
        }

        // The entropy bonus −ent_coef·H: dH/dlog_std = 1 per dimension.
        let entropy = gaussian::entropy(&ac.log_std);
        self.d_log_std.iter_mut().for_each(|g| *g -= ent_coef);

        // The value loss vf_coef·mean((R − V)²).
        self.d_values.clear();
        let mut value_loss = 0.0f64;
        for (v, r) in self.ws.values().iter().zip(&b.returns) {
            value_loss += f64::from((r - v) * (r - v)) / n as f64;
            self.d_values.push(vf_coef * 2.0 * (v - r) / n as f32);
        }
        if !(policy_loss.is_finite() && value_loss.is_finite()) {
            return Err(AgentError::Diverged(format!(
                "losses not finite (policy {policy_loss}, value {value_loss})"
            )));
        }

        // Backward through both networks, clip the global norm, one RMSprop step.
        ac.backward(
            &mut self.ws,
            &self.d_means,
            &self.d_log_std,
            &self.d_values,
            &mut self.grads,
        );
        ac.apply(rmsprop, &mut self.grads, c.max_grad_norm as f32)
            .map_err(|e| AgentError::Diverged(e.to_string()))?;
        Ok(UpdateReport {
            gradient_steps: 1,
            diagnostics: vec![
                policy_loss,
                value_loss,
                f64::from(entropy),
                b.explained_variance(),
            ],
        })
    }

    fn config_json(&self) -> serde_json::Value {
        serde_json::to_value(&self.config).unwrap_or(serde_json::Value::Null)
    }
}
