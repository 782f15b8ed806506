//! Adam on flat parameter buffers (Kingma & Ba, bias-corrected, as PyTorch and TF1).

use serde::{Deserialize, Serialize};

/// Adam's settings.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct AdamSettings {
    /// Learning rate.
    pub lr: f64,
    /// First-moment decay.
    pub beta1: f64,
    /// Second-moment decay.
    pub beta2: f64,
    /// Added to the root of the second moment.
    pub eps: f64,
}

impl AdamSettings {
    /// The usual (0.9, 0.999, 1e-8) at learning rate `lr`.
    pub fn with_lr(lr: f64) -> Self {
        Self {
            lr,
            beta1: 0.9,
            beta2: 0.999,
            eps: 1e-8,
        }
    }
}

/// Adam state for one network: moments per parameter buffer and the step count.
#[derive(Debug, Clone)]
pub struct Adam {
    settings: AdamSettings,
    m: Vec<Vec<f32>>,
    v: Vec<Vec<f32>>,
    t: u64,
}

impl Adam {
    /// Adam for parameters of these sizes.
    pub fn new(settings: AdamSettings, sizes: &[usize]) -> Self {
        Self {
            settings,
            m: sizes.iter().map(|&n| vec![0.0; n]).collect(),
            v: sizes.iter().map(|&n| vec![0.0; n]).collect(),
            t: 0,
        }
    }

    /// Steps taken.
    pub fn steps(&self) -> u64 {
        self.t
    }

    /// One step: `params[i] -= lr · m̂ / (√v̂ + eps)` for every buffer.
    pub fn step(&mut self, params: &mut [Vec<f32>], grads: &[Vec<f32>]) {
        let _flush = crate::FlushDenormals::new();
        self.t += 1;
        let s = self.settings;
        let (b1, b2) = (s.beta1 as f32, s.beta2 as f32);
        // Bias corrections folded into the step size, as PyTorch does.
        let c1 = 1.0 - s.beta1.powf(self.t as f64);
        let c2 = 1.0 - s.beta2.powf(self.t as f64);
        let step = (s.lr / c1) as f32;
        let c2_sqrt = c2.sqrt() as f32;
        let eps = s.eps as f32;
        for (((p, g), m), v) in params
            .iter_mut()
            .zip(grads)
            .zip(&mut self.m)
            .zip(&mut self.v)
        {
            crate::elementwise::adam(p, g, m, v, (b1, b2), step, c2_sqrt, eps);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn first_step_moves_each_weight_by_lr_against_its_gradient_sign() {
        let mut adam = Adam::new(AdamSettings::with_lr(0.01), &[3]);
        let mut p = vec![vec![1.0, 1.0, 1.0]];
        adam.step(&mut p, &[vec![2.0, -0.5, 0.0]]);
        // m̂ = g, v̂ = g², so the step is lr·g/|g| (and 0 for g = 0).
        assert!((p[0][0] - 0.99).abs() < 1e-6);
        assert!((p[0][1] - 1.01).abs() < 1e-6);
        assert_eq!(p[0][2], 1.0);
    }

    #[test]
    fn minimises_a_quadratic() {
        let mut adam = Adam::new(AdamSettings::with_lr(0.05), &[2]);
        let mut p = vec![vec![3.0f32, -2.0]];
        for _ in 0..2000 {
            let g = vec![2.0 * (p[0][0] - 1.0), 2.0 * (p[0][1] + 0.5)];
            adam.step(&mut p, &[g]);
        }
        assert!(
            (p[0][0] - 1.0).abs() < 1e-2 && (p[0][1] + 0.5).abs() < 1e-2,
            "{p:?}"
        );
    }
}
