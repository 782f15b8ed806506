//! A policy-gradient loss's gradients with respect to an [`ActorCritic`]'s outputs (means,
//! log-std, values), built term by term — the pieces PPO's and A2C's losses share, so each
//! update states only its own policy term.

use crate::{gaussian, ActorCritic, ActorCriticWorkspace};

/// Gradients of a loss with respect to the outputs of the last forward pass.
#[derive(Debug, Clone, Default)]
pub struct OutputGradients {
    d_means: Vec<f32>,
    d_log_std: Vec<f32>,
    d_values: Vec<f32>,
    dm: Vec<f32>,
    dl: Vec<f32>,
}

impl OutputGradients {
    /// Zeroes the gradients for the rows of the last forward pass.
    pub fn reset(&mut self, ws: &ActorCriticWorkspace, action_dim: usize) {
        let rows = ws.rows();
        for (v, n) in [
            (&mut self.d_means, rows * action_dim),
            (&mut self.d_log_std, action_dim),
            (&mut self.d_values, rows),
            (&mut self.dm, action_dim),
            (&mut self.dl, action_dim),
        ] {
            v.clear();
            v.resize(n, 0.0);
        }
    }

    /// Adds a term that depends on each row's `log π(a_i|s_i)`: `d_log_prob(i, log_prob)`
    /// returns the loss's derivative with respect to it, which flows on into the mean and
    /// the log-std.
    pub fn through_log_prob(
        &mut self,
        ws: &ActorCriticWorkspace,
        log_std: &[f32],
        actions: &[f32],
        mut d_log_prob: impl FnMut(usize, f32) -> f32,
    ) {
        let ad = log_std.len();
        for (i, (mean, action)) in ws
            .means()
            .chunks_exact(ad)
            .zip(actions.chunks_exact(ad))
            .enumerate()
        {
            let d = d_log_prob(i, gaussian::log_prob(mean, log_std, action));
            gaussian::log_prob_gradients(mean, log_std, action, &mut self.dm, &mut self.dl);
            for j in 0..ad {
                self.d_means[i * ad + j] += d * self.dm[j];
                self.d_log_std[j] += d * self.dl[j];
            }
        }
    }

    /// Adds the entropy bonus `−weight·H` (dH/dlog_std = 1 per dimension); returns H.
    pub fn entropy_bonus(&mut self, log_std: &[f32], weight: f32) -> f32 {
        self.d_log_std.iter_mut().for_each(|g| *g -= weight);
        gaussian::entropy(log_std)
    }

    /// Adds the value term `weight·mean((R − V)²)`; returns the mean squared error.
    pub fn value_loss(&mut self, ws: &ActorCriticWorkspace, returns: &[f32], weight: f32) -> f64 {
        let n = returns.len().max(1) as f32;
        let mut loss = 0.0f64;
        for ((d, v), r) in self.d_values.iter_mut().zip(ws.values()).zip(returns) {
            loss += f64::from((r - v) * (r - v));
            *d += weight * 2.0 * (v - r) / n;
        }
        loss / f64::from(n)
    }

    /// The parameter gradients of the built loss into `grads`
    /// ([`ActorCritic::zeros_like_params`]' layout).
    pub fn backward(
        &self,
        ac: &ActorCritic,
        ws: &mut ActorCriticWorkspace,
        grads: &mut [Vec<f32>],
    ) {
        ac.backward(ws, &self.d_means, &self.d_log_std, &self.d_values, grads);
    }
}

/// `(x − mean)/(std + 1e-8)` with the unbiased std, as Stable-Baselines3 normalises
/// advantages (PyTorch's `std`); a single value is left as it is.
pub fn normalize_advantages(x: &mut [f32]) {
    if x.len() < 2 {
        return;
    }
    let n = x.len() as f64;
    let mean = x.iter().map(|&v| f64::from(v)).sum::<f64>() / n;
    let var = x
        .iter()
        .map(|&v| (f64::from(v) - mean).powi(2))
        .sum::<f64>()
        / (n - 1.0);
    let std = var.sqrt() + 1e-8;
    x.iter_mut()
        .for_each(|v| *v = ((f64::from(*v) - mean) / std) as f32);
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn advantages_are_normalised_with_the_unbiased_std() {
        let mut x = [1.0f32, 2.0, 3.0, 4.0];
        normalize_advantages(&mut x);
        // mean 2.5, unbiased std √(5/3) = 1.2910.
        assert!((x[0] + 1.161_895).abs() < 1e-5 && (x[3] - 1.161_895).abs() < 1e-5);
        let mut one = [3.0f32];
        normalize_advantages(&mut one);
        assert_eq!(one, [3.0]);
    }
}
