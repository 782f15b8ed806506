//! RMSprop on flat parameter buffers, as PyTorch's `torch.optim.RMSprop` without momentum or
//! centring (what Stable-Baselines3's A2C uses, with α 0.99 and ε 1e-5).

use serde::{Deserialize, Serialize};

/// RMSprop's settings.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct RmspropSettings {
    /// Learning rate.
    pub lr: f64,
    /// Decay of the running mean of squared gradients.
    pub alpha: f64,
    /// Added to the root of that mean.
    pub eps: f64,
}

impl RmspropSettings {
    /// Stable-Baselines3's A2C settings (α 0.99, ε 1e-5) at learning rate `lr`.
    pub fn with_lr(lr: f64) -> Self {
        Self {
            lr,
            alpha: 0.99,
            eps: 1e-5,
        }
    }
}

/// RMSprop state for one network: the running mean of squared gradients per buffer.
#[derive(Debug, Clone)]
pub struct Rmsprop {
    settings: RmspropSettings,
    square_avg: Vec<Vec<f32>>,
}

impl Rmsprop {
    /// RMSprop for parameters of these sizes.
    pub fn new(settings: RmspropSettings, sizes: &[usize]) -> Self {
        Self {
            settings,
            square_avg: sizes.iter().map(|&n| vec![0.0; n]).collect(),
        }
    }

    /// One step: `v ← α·v + (1 − α)·g²`, `params -= lr · g / (√v + eps)` for every buffer.
    pub fn step(&mut self, params: &mut [Vec<f32>], grads: &[Vec<f32>]) {
        let _flush = crate::FlushDenormals::new();
        let s = self.settings;
        let (lr, alpha, eps) = (s.lr as f32, s.alpha as f32, s.eps as f32);
        for ((p, g), v) in params.iter_mut().zip(grads).zip(&mut self.square_avg) {
            crate::elementwise::rmsprop(p, g, v, lr, alpha, eps);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn two_steps_match_the_hand_values() {
        let mut opt = Rmsprop::new(RmspropSettings::with_lr(0.01), &[2]);
        let mut p = vec![vec![1.0f32, -1.0]];
        // Step 1, g = (2, −0.5): v = 0.01·g² = (0.04, 0.0025), √v = (0.2, 0.05);
        // p -= 0.01·g/(√v + 1e-5).
        opt.step(&mut p, &[vec![2.0, -0.5]]);
        let hand = [
            1.0 - 0.01 * 2.0 / (0.2 + 1e-5),
            -1.0 + 0.01 * 0.5 / (0.05 + 1e-5),
        ];
        for (a, b) in p[0].iter().zip(hand) {
            assert!((f64::from(*a) - b).abs() < 1e-6, "{p:?} vs {hand:?}");
        }
        // Step 2, g = (1, 0): v0 = 0.99·0.04 + 0.01·1 = 0.0496; v1 = 0.99·0.0025.
        let before = p[0].clone();
        opt.step(&mut p, &[vec![1.0, 0.0]]);
        let expected = f64::from(before[0]) - 0.01 / (0.0496f64.sqrt() + 1e-5);
        assert!((f64::from(p[0][0]) - expected).abs() < 1e-6);
        assert_eq!(p[0][1], before[1], "a zero gradient moves nothing");
    }

    #[test]
    fn minimises_a_quadratic() {
        let mut opt = Rmsprop::new(RmspropSettings::with_lr(0.01), &[1]);
        let mut p = vec![vec![3.0f32]];
        for _ in 0..2000 {
            let g = vec![2.0 * (p[0][0] - 1.0)];
            opt.step(&mut p, &[g]);
        }
        assert!((p[0][0] - 1.0).abs() < 0.05, "{p:?}");
    }
}
