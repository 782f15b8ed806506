//! One A2C update from a full rollout, read top to bottom: the policy-gradient loss
//! `−mean(A·log π(a|s))`, the value loss and the entropy bonus on the whole rollout, their
//! gradients through the Gaussian head and both networks, one global gradient-norm clip and
//! one RMSprop step.

use gadrl_core::AgentError;
use gadrl_nn::{
    normalize_advantages, ActorCritic, ActorCriticWorkspace, OnPolicyBuffer, OnPolicyFields,
    OnPolicyUpdate, OutputGradients, PartsOptimizer, Rmsprop, RmspropSettings, UpdateReport,
};
use rand_chacha::ChaCha8Rng;

use crate::config::{A2cConfig, CheckedA2c, NAME};

/// What an update reports, Stable-Baselines3's names: the policy-gradient loss, the value
/// loss, the policy's entropy, and the fraction of the returns' variance the rollout's
/// values explain.
pub const DIAGNOSTICS: [&str; 4] = ["policy_loss", "value_loss", "entropy", "explained_variance"];

/// A2C's state between updates: its config, RMSprop's averages, reused buffers.
pub struct A2c {
    config: A2cConfig,
    rmsprop: Option<PartsOptimizer<Rmsprop>>,
    advantages: Vec<f32>,
    out: OutputGradients,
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
            out: OutputGradients::default(),
            grads: Vec::new(),
            ws: ActorCriticWorkspace::default(),
        }
    }

    /// The config.
    pub fn config(&self) -> &A2cConfig {
        &self.config
    }
}

impl OnPolicyUpdate for A2c {
    const NAME: &'static str = NAME;
    const DIAGNOSTICS: &'static [&'static str] = &DIAGNOSTICS;

    fn fields(&self) -> OnPolicyFields<'_> {
        self.config.fields()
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
        let n = b.samples();
        self.advantages.clone_from(&b.advantages);
        if c.normalize_advantage {
            normalize_advantages(&mut self.advantages);
        }
        ac.forward(&b.inputs, n, &mut self.ws)
            .map_err(|e| AgentError::Internal(Box::new(e)))?;

        // The policy gradient −mean(A·log π(a|s)).
        let g = &mut self.out;
        g.reset(&self.ws, ac.action_dim());
        let mut policy_loss = 0.0f64;
        let advantages = &self.advantages;
        g.through_log_prob(&self.ws, &ac.log_std, &b.actions, |i, log_prob| {
            policy_loss -= f64::from(advantages[i] * log_prob) / n as f64;
            -advantages[i] / n as f32
        });
        // The entropy bonus and the value loss.
        let entropy = g.entropy_bonus(&ac.log_std, ent_coef);
        let value_loss = g.value_loss(&self.ws, &b.returns, vf_coef);
        if !(policy_loss.is_finite() && value_loss.is_finite()) {
            return Err(AgentError::Diverged(format!(
                "losses not finite (policy {policy_loss}, value {value_loss})"
            )));
        }

        // Backward through both networks, clip the global norm, one RMSprop step.
        g.backward(ac, &mut self.ws, &mut self.grads);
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
