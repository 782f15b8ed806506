//! The Gaussian actor-critic PPO and A2C share (Stable-Baselines3's `MlpPolicy` for a box
//! action space): a policy MLP giving the mean, a state-independent log-std vector, and a
//! separate value MLP; both on packed rows of `[observation, desired goal]`.
//!
//! An agent runs [`ActorCritic::forward`], computes its own loss's gradients with respect to
//! the means, the log-std and the values (that is the algorithm), and hands them to
//! [`ActorCritic::backward`]; [`ActorCritic::apply`] then steps an optimizer over all
//! parameters, after one global gradient-norm clip.

use rand::Rng;
use serde::{Deserialize, Serialize};

use crate::{
    gaussian, Activation, Adam, Init, Mlp, MlpSnapshot, NnError, Rmsprop, Trace, Workspace,
};

/// An optimizer's step on flat parameter buffers (Adam, RMSprop).
pub trait StepRule {
    /// One step of `params` along `grads` (same layout).
    fn step(&mut self, params: &mut [Vec<f32>], grads: &[Vec<f32>]);
}

impl StepRule for Adam {
    fn step(&mut self, params: &mut [Vec<f32>], grads: &[Vec<f32>]) {
        Adam::step(self, params, grads);
    }
}

impl StepRule for Rmsprop {
    fn step(&mut self, params: &mut [Vec<f32>], grads: &[Vec<f32>]) {
        Rmsprop::step(self, params, grads);
    }
}

/// One optimizer state per part (policy, log-std, value). The rules act per element, so
/// three states stepped together are one optimizer over all the parameters.
#[derive(Debug, Clone)]
pub struct PartsOptimizer<O> {
    policy: O,
    log_std: O,
    value: O,
}

/// The shape of an [`ActorCritic`].
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ActorCriticShape {
    /// Input width (observation + goal).
    pub input: usize,
    /// Action width.
    pub action: usize,
    /// Hidden widths of each of the two MLPs.
    pub hidden: Vec<usize>,
    /// Hidden activation.
    pub activation: Activation,
}

/// The networks.
#[derive(Debug, Clone)]
pub struct ActorCritic {
    /// The policy mean network.
    pub policy: Mlp,
    /// The log standard deviation per action dimension (state-independent).
    pub log_std: Vec<f32>,
    /// The value network.
    pub value: Mlp,
}

/// Saved weights of an [`ActorCritic`].
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ActorCriticSnapshot {
    /// The policy mean network.
    pub policy: MlpSnapshot,
    /// The log-std.
    pub log_std: Vec<f32>,
    /// The value network.
    pub value: MlpSnapshot,
}

/// Buffers of the forward and backward passes, reused from call to call.
#[derive(Debug, Clone, Default)]
pub struct ActorCriticWorkspace {
    pi: Trace,
    vf: Trace,
    ws: Workspace,
    rows: usize,
}

impl ActorCriticWorkspace {
    /// The means of the last forward pass, `rows × action`.
    pub fn means(&self) -> &[f32] {
        self.pi.output()
    }

    /// The values of the last forward pass, one per row.
    pub fn values(&self) -> &[f32] {
        self.vf.output()
    }

    /// Rows of the last forward pass.
    pub fn rows(&self) -> usize {
        self.rows
    }
}

impl ActorCritic {
    /// Stable-Baselines3's initialisation: orthogonal weights with gain √2 in the hidden
    /// layers, 0.01 at the policy's output and 1 at the value's, zero biases; log-std
    /// `log_std_init` everywhere.
    pub fn new(shape: &ActorCriticShape, log_std_init: f32, rng: &mut impl Rng) -> Self {
        let sizes = |out: usize| {
            let mut s = vec![shape.input];
            s.extend(&shape.hidden);
            s.push(out);
            s
        };
        let dev = crate::Device::default();
        let ortho = |output_gain| Init::Orthogonal {
            hidden_gain: std::f32::consts::SQRT_2,
            output_gain,
        };
        let policy = Mlp::with_init(
            &dev,
            &sizes(shape.action),
            shape.activation,
            ortho(0.01),
            rng,
        );
        let value = Mlp::with_init(&dev, &sizes(1), shape.activation, ortho(1.0), rng);
        Self {
            policy,
            log_std: vec![log_std_init; shape.action],
            value,
        }
    }

    /// Input width.
    pub fn input_dim(&self) -> usize {
        self.policy.input_dim()
    }

    /// Action width.
    pub fn action_dim(&self) -> usize {
        self.log_std.len()
    }

    /// Gradient buffers, zeroed: the policy's, then the log-std, then the value's.
    pub fn zeros_like_params(&self) -> Vec<Vec<f32>> {
        let mut g = self.policy.zeros_like_params();
        g.push(vec![0.0; self.log_std.len()]);
        g.extend(self.value.zeros_like_params());
        g
    }

    /// An optimizer over all the parameters, from one constructor per part's sizes.
    pub fn optimizer<O>(&self, make: impl Fn(&[usize]) -> O) -> PartsOptimizer<O> {
        PartsOptimizer {
            policy: make(&self.policy.param_sizes()),
            log_std: make(&[self.log_std.len()]),
            value: make(&self.value.param_sizes()),
        }
    }

    /// Means and values for `rows` packed input rows, kept in `ws` for
    /// [`ActorCritic::backward`].
    pub fn forward(
        &self,
        input: &[f32],
        rows: usize,
        ws: &mut ActorCriticWorkspace,
    ) -> Result<(), NnError> {
        let cols = self.input_dim();
        if input.len() != rows * cols {
            return Err(NnError::Shape(format!(
                "{} values for {rows} rows of {cols}",
                input.len()
            )));
        }
        self.policy.forward_traced(input, rows, &mut ws.pi);
        self.value.forward_traced(input, rows, &mut ws.vf);
        ws.rows = rows;
        Ok(())
    }

    /// Actions for the rows of the last forward pass: the means (`sample` false) or a draw
    /// from the Gaussian, with their log-probabilities, into `actions` and `log_probs`.
    pub fn actions_into(
        &self,
        ws: &ActorCriticWorkspace,
        sample: bool,
        rng: &mut impl Rng,
        actions: &mut Vec<f32>,
        log_probs: &mut Vec<f32>,
    ) {
        let ad = self.action_dim();
        actions.clear();
        log_probs.clear();
        for mean in ws.means().chunks_exact(ad) {
            let start = actions.len();
            if sample {
                actions.extend(
                    mean.iter()
                        .zip(&self.log_std)
                        .map(|(&m, &s)| m + s.exp() * crate::standard_normal(rng)),
                );
            } else {
                actions.extend_from_slice(mean);
            }
            log_probs.push(gaussian::log_prob(mean, &self.log_std, &actions[start..]));
        }
    }

    /// Parameter gradients into `grads` (layout of [`ActorCritic::zeros_like_params`]) from
    /// the loss's gradients with respect to the last forward pass's means (`rows × action`)
    /// and values (`rows`), and with respect to the log-std (added as given).
    pub fn backward(
        &self,
        ws: &mut ActorCriticWorkspace,
        d_means: &[f32],
        d_log_std: &[f32],
        d_values: &[f32],
        grads: &mut [Vec<f32>],
    ) {
        let np = self.policy.params().len();
        let (pi, rest) = grads.split_at_mut(np);
        let (ls, vf) = rest.split_at_mut(1);
        self.policy
            .backward(&ws.pi, d_means, Some(pi), None, &mut ws.ws);
        ls[0].copy_from_slice(d_log_std);
        self.value
            .backward(&ws.vf, d_values, Some(vf), None, &mut ws.ws);
    }

    /// Clips `grads` to a global norm of `max_grad_norm` (PyTorch's `clip_grad_norm_`) and
    /// steps `opt` along them; returns the norm before clipping. Fails if a weight became
    /// non-finite.
    pub fn apply<O: StepRule>(
        &mut self,
        opt: &mut PartsOptimizer<O>,
        grads: &mut [Vec<f32>],
        max_grad_norm: f32,
    ) -> Result<f32, NonFinite> {
        let norm = crate::clip::clip_grad_norm(grads, max_grad_norm);
        let np = self.policy.params().len();
        let (pi, rest) = grads.split_at(np);
        let (ls, vf) = rest.split_at(1);
        self.policy.update_params(|p| opt.policy.step(p, pi));
        opt.log_std
            .step(std::slice::from_mut(&mut self.log_std), ls);
        self.value.update_params(|p| opt.value.step(p, vf));
        if self.is_finite() {
            Ok(norm)
        } else {
            Err(NonFinite)
        }
    }

    /// Whether every weight is finite.
    pub fn is_finite(&self) -> bool {
        self.policy.is_finite()
            && self.value.is_finite()
            && self.log_std.iter().all(|x| x.is_finite())
    }

    /// The weights, for saving.
    pub fn snapshot(&self) -> ActorCriticSnapshot {
        ActorCriticSnapshot {
            policy: self.policy.snapshot(),
            log_std: self.log_std.clone(),
            value: self.value.snapshot(),
        }
    }

    /// Replaces the weights by saved ones of the same shape.
    pub fn restore(&mut self, s: &ActorCriticSnapshot) -> Result<(), NnError> {
        if s.log_std.len() != self.log_std.len() {
            return Err(NnError::Shape(format!(
                "log-std of {}, saved {}",
                self.log_std.len(),
                s.log_std.len()
            )));
        }
        self.policy.restore(&s.policy)?;
        self.value.restore(&s.value)?;
        self.log_std.clone_from(&s.log_std);
        Ok(())
    }
}

/// A weight became NaN or infinite after an optimizer step.
#[derive(Debug, Clone, Copy, PartialEq, Eq, thiserror::Error)]
#[error("weights not finite after the optimizer step")]
pub struct NonFinite;

#[cfg(test)]
mod tests {
    use super::*;
    use crate::AdamSettings;
    use rand::SeedableRng;

    fn net() -> (ActorCritic, rand_chacha::ChaCha8Rng) {
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(3);
        let shape = ActorCriticShape {
            input: 5,
            action: 2,
            hidden: vec![8, 8],
            activation: Activation::Tanh,
        };
        (ActorCritic::new(&shape, -0.5, &mut rng), rng)
    }

    /// The loss Σ_rows (logp(a) + v) differentiated by the parts, checked against central
    /// finite differences on a few weights of each part.
    #[test]
    fn backward_matches_finite_differences() {
        let (mut ac, mut rng) = net();
        let rows = 3;
        let input: Vec<f32> = (0..rows * 5).map(|i| (i as f32 * 0.37).sin()).collect();
        let actions: Vec<f32> = (0..rows * 2).map(|i| (i as f32 * 0.71).cos()).collect();
        let loss = |ac: &ActorCritic| -> f64 {
            let mut ws = ActorCriticWorkspace::default();
            ac.forward(&input, rows, &mut ws).unwrap();
            (0..rows)
                .map(|r| {
                    let m = &ws.means()[r * 2..r * 2 + 2];
                    f64::from(gaussian::log_prob(
                        m,
                        &ac.log_std,
                        &actions[r * 2..r * 2 + 2],
                    )) + f64::from(ws.values()[r])
                })
                .sum()
        };
        let mut ws = ActorCriticWorkspace::default();
        ac.forward(&input, rows, &mut ws).unwrap();
        let (mut d_means, mut d_ls) = (vec![0.0; rows * 2], vec![0.0f32; 2]);
        for r in 0..rows {
            let (mut dm, mut dl) = ([0.0; 2], [0.0; 2]);
            let m = ws.means()[r * 2..r * 2 + 2].to_vec();
            gaussian::log_prob_gradients(
                &m,
                &ac.log_std,
                &actions[r * 2..r * 2 + 2],
                &mut dm,
                &mut dl,
            );
            d_means[r * 2..r * 2 + 2].copy_from_slice(&dm);
            d_ls.iter_mut().zip(dl).for_each(|(a, b)| *a += b);
        }
        let mut grads = ac.zeros_like_params();
        ac.backward(&mut ws, &d_means, &d_ls, &vec![1.0; rows], &mut grads);
        let np = ac.policy.params().len();
        let h = 1e-3f32;
        let check = |part: usize, idx: usize, ac: &mut ActorCritic| {
            let bump = |ac: &mut ActorCritic, by: f32| {
                if part < np {
                    ac.policy.update_params(|p| p[part][idx] += by);
                } else if part == np {
                    ac.log_std[idx] += by;
                } else {
                    ac.value.update_params(|p| p[part - np - 1][idx] += by);
                }
            };
            bump(ac, h);
            let up = loss(ac);
            bump(ac, -2.0 * h);
            let down = loss(ac);
            bump(ac, h);
            let numeric = (up - down) / (2.0 * f64::from(h));
            let analytic = f64::from(grads[part][idx]);
            assert!(
                (numeric - analytic).abs() < 2e-2 * (1.0 + analytic.abs()),
                "part {part}[{idx}]: numeric {numeric}, analytic {analytic}"
            );
        };
        let lens: Vec<usize> = grads.iter().map(Vec::len).collect();
        for (part, len) in lens.into_iter().enumerate() {
            for idx in [0, len - 1] {
                check(part, idx, &mut ac);
            }
        }
        // An Adam step over the parts moves every part.
        let mut opt = ac.optimizer(|s| Adam::new(AdamSettings::with_lr(1e-2), s));
        let before = ac.snapshot();
        ac.apply(&mut opt, &mut grads, 0.5).unwrap();
        assert_ne!(ac.log_std, before.log_std);
        assert_ne!(ac.policy.params(), &before.policy.params[..]);
        assert_ne!(ac.value.params(), &before.value.params[..]);
        let mut sampled = (Vec::new(), Vec::new());
        ac.forward(&input, rows, &mut ws).unwrap();
        ac.actions_into(&ws, true, &mut rng, &mut sampled.0, &mut sampled.1);
        assert_eq!((sampled.0.len(), sampled.1.len()), (rows * 2, rows));
    }
}
