//! One PPO update from a full rollout, read top to bottom: `n_epochs` passes over the
//! rollout in shuffled minibatches; per minibatch the clipped surrogate, the value loss and
//! the entropy bonus, their gradients through the Gaussian head and both networks, one
//! global gradient-norm clip and one Adam step.

use gadrl_core::AgentError;
use gadrl_nn::{
    normalize_advantages, ActorCritic, ActorCriticWorkspace, Adam, AdamSettings, OnPolicyBuffer,
    OnPolicyFields, OnPolicyUpdate, OutputGradients, PartsOptimizer, UpdateReport,
};
use rand::seq::SliceRandom;
use rand_chacha::ChaCha8Rng;

use crate::config::{CheckedPpo, PpoConfig, NAME};

/// What an update reports, Stable-Baselines3's names: means over its minibatches of the
/// clipped surrogate loss, the value loss, the policy's entropy, the approximate KL
/// divergence `mean((r − 1) − ln r)` and the fraction of clipped ratios; and the fraction of
/// the returns' variance the rollout's values explain.
pub const DIAGNOSTICS: [&str; 6] = [
    "policy_loss",
    "value_loss",
    "entropy",
    "approx_kl",
    "clip_fraction",
    "explained_variance",
];

/// The clipped surrogate of one sample, `−min(r·A, clip(r, 1 − ε, 1 + ε)·A)`, and its
/// derivative with respect to the log-probability (`r = exp(logp − logp_old)`, so
/// `dr/dlogp = r`): `−A·r` where the unclipped term is the smaller, else 0 (the clipped term
/// is then constant).
pub fn clipped_surrogate(ratio: f32, advantage: f32, clip_range: f32) -> (f32, f32) {
    let unclipped = ratio * advantage;
    let clipped = ratio.clamp(1.0 - clip_range, 1.0 + clip_range) * advantage;
    if unclipped <= clipped {
        (-unclipped, -advantage * ratio)
    } else {
        (-clipped, 0.0)
    }
}

/// Buffers of one minibatch, reused.
#[derive(Debug, Clone, Default)]
struct Minibatch {
    inputs: Vec<f32>,
    actions: Vec<f32>,
    old_log_probs: Vec<f32>,
    advantages: Vec<f32>,
    returns: Vec<f32>,
    out: OutputGradients,
    grads: Vec<Vec<f32>>,
    ws: ActorCriticWorkspace,
}

impl Minibatch {
    fn gather(&mut self, b: &OnPolicyBuffer, rows: &[usize]) {
        let (id, ad) = (b.input_dim, b.action_dim);
        self.inputs.clear();
        self.actions.clear();
        self.old_log_probs.clear();
        self.advantages.clear();
        self.returns.clear();
        for &i in rows {
            self.inputs
                .extend_from_slice(&b.inputs[i * id..(i + 1) * id]);
            self.actions
                .extend_from_slice(&b.actions[i * ad..(i + 1) * ad]);
            self.old_log_probs.push(b.log_probs[i]);
            self.advantages.push(b.advantages[i]);
            self.returns.push(b.returns[i]);
        }
    }

    /// One gradient step on the minibatch of `rows` of `b`: gathered (its advantages
    /// normalised if `c` says so), the clipped surrogate, the entropy bonus and the value
    /// loss, their gradients through both networks, the global-norm clip and one `adam`
    /// step. Its means of policy_loss, value_loss, entropy, approx_kl and clip_fraction (the
    /// first five [`DIAGNOSTICS`]).
    fn step(
        &mut self,
        c: &PpoConfig,
        ac: &mut ActorCritic,
        adam: &mut PartsOptimizer<Adam>,
        b: &OnPolicyBuffer,
        rows: &[usize],
    ) -> Result<[f64; 5], AgentError> {
        let (clip, ent_coef, vf_coef) = (c.clip_range as f32, c.ent_coef as f32, c.vf_coef as f32);
        let m = rows.len();
        self.gather(b, rows);
        if c.normalize_advantage && m > 1 {
            normalize_advantages(&mut self.advantages);
        }
        ac.forward(&self.inputs, m, &mut self.ws)
            .map_err(|e| AgentError::Internal(Box::new(e)))?;

        // The clipped surrogate, through log π(a|s).
        let g = &mut self.out;
        g.reset(&self.ws, ac.action_dim());
        let (mut policy_loss, mut approx_kl, mut clipped) = (0.0f64, 0.0f64, 0usize);
        let (old, advantages) = (&self.old_log_probs, &self.advantages);
        g.through_log_prob(&self.ws, &ac.log_std, &self.actions, |i, log_prob| {
            let log_ratio = log_prob - old[i];
            let ratio = log_ratio.exp();
            let (loss, d_log_prob) = clipped_surrogate(ratio, advantages[i], clip);
            policy_loss += f64::from(loss) / m as f64;
            approx_kl += f64::from((ratio - 1.0) - log_ratio) / m as f64;
            clipped += usize::from((ratio - 1.0).abs() > clip);
            d_log_prob / m as f32
        });
        // The entropy bonus and the value loss.
        let entropy = g.entropy_bonus(&ac.log_std, ent_coef);
        let value_loss = g.value_loss(&self.ws, &self.returns, vf_coef);
        if !(policy_loss.is_finite() && value_loss.is_finite()) {
            return Err(AgentError::Diverged(format!(
                "losses not finite (policy {policy_loss}, value {value_loss})"
            )));
        }

        // Backward through both networks, clip the global norm, one Adam step.
        g.backward(ac, &mut self.ws, &mut self.grads);
        ac.apply(adam, &mut self.grads, c.max_grad_norm as f32)
            .map_err(|e| AgentError::Diverged(e.to_string()))?;
        Ok([
            policy_loss,
            value_loss,
            f64::from(entropy),
            approx_kl,
            clipped as f64 / m as f64,
        ])
    }
}

/// PPO's state between updates: its config, Adam's moments, the minibatch buffers.
pub struct Ppo {
    config: PpoConfig,
    adam: Option<PartsOptimizer<Adam>>,
    mb: Minibatch,
    order: Vec<usize>,
}

impl Ppo {
    /// The algorithm for a checked config.
    pub fn new(checked: CheckedPpo) -> Self {
        Self {
            config: checked.config().clone(),
            adam: None,
            mb: Minibatch::default(),
            order: Vec::new(),
        }
    }

    /// The config.
    pub fn config(&self) -> &PpoConfig {
        &self.config
    }
}

impl OnPolicyUpdate for Ppo {
    const NAME: &'static str = NAME;
    const DIAGNOSTICS: &'static [&'static str] = &DIAGNOSTICS;

    fn fields(&self) -> OnPolicyFields<'_> {
        self.config.fields()
    }

    fn update(
        &mut self,
        ac: &mut ActorCritic,
        buffer: &OnPolicyBuffer,
        rng: &mut ChaCha8Rng,
    ) -> Result<UpdateReport, AgentError> {
        let c = &self.config;
        let adam_settings = AdamSettings {
            eps: c.adam_eps,
            ..AdamSettings::with_lr(c.learning_rate)
        };
        let adam = self
            .adam
            .get_or_insert_with(|| ac.optimizer(|sizes| Adam::new(adam_settings, sizes)));
        let mb = &mut self.mb;
        if mb.grads.is_empty() {
            mb.grads = ac.zeros_like_params();
        }
        self.order.clear();
        self.order.extend(0..buffer.samples());
        // policy_loss, value_loss, entropy, approx_kl, clip_fraction: sums over minibatches.
        let mut sums = [0.0f64; 5];
        let mut steps = 0u64;
        for _ in 0..c.n_epochs {
            self.order.shuffle(rng);
            for rows in self.order.chunks(c.batch_size) {
                let means = mb.step(c, ac, adam, buffer, rows)?;
                for (s, v) in sums.iter_mut().zip(means) {
                    *s += v;
                }
                steps += 1;
            }
        }
        let mut diagnostics: Vec<f64> = sums.iter().map(|s| s / steps.max(1) as f64).collect();
        diagnostics.push(buffer.explained_variance());
        Ok(UpdateReport {
            gradient_steps: steps,
            diagnostics,
        })
    }

    fn config_json(&self) -> serde_json::Value {
        serde_json::to_value(&self.config).unwrap_or(serde_json::Value::Null)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_clipped_objective_on_hand_computed_ratios() {
        // (ratio, advantage) → (loss, d loss/d logp) with clip 0.2.
        let cases = [
            // Inside the clip range: the plain surrogate −r·A, gradient −A·r.
            (1.1f32, 2.0f32, -2.2f32, -2.2f32),
            (0.9, -1.0, 0.9, 0.9),
            // A > 0 and r above 1 + ε: clipped at 1.2·A, no gradient.
            (1.5, 2.0, -2.4, 0.0),
            // A > 0 and r below 1 − ε: min picks the unclipped r·A, gradient flows.
            (0.5, 2.0, -1.0, -1.0),
            // A < 0 and r below 1 − ε: clipped at 0.8·A, no gradient.
            (0.5, -2.0, 1.6, 0.0),
            // A < 0 and r above 1 + ε: min picks r·A (more negative), gradient flows.
            (1.5, -2.0, 3.0, 3.0),
        ];
        for (ratio, adv, loss, grad) in cases {
            let (l, g) = clipped_surrogate(ratio, adv, 0.2);
            assert!(
                (l - loss).abs() < 1e-6,
                "r {ratio} A {adv}: loss {l}, want {loss}"
            );
            assert!(
                (g - grad).abs() < 1e-6,
                "r {ratio} A {adv}: grad {g}, want {grad}"
            );
        }
    }
}
