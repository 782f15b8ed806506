//! The running mean/std normaliser of baselines' HER: inputs clipped to ±`clip_input`,
//! statistics over everything seen, std floored at `eps`, outputs clipped to ±`clip_output`.

use serde::{Deserialize, Serialize};

/// Running per-component statistics (sums in f64, so long runs do not drift).
#[derive(Debug, Clone, PartialEq)]
pub struct Normalizer {
    dim: usize,
    eps: f64,
    clip_input: f32,
    clip_output: f32,
    sum: Vec<f64>,
    sumsq: Vec<f64>,
    count: f64,
    mean: Vec<f32>,
    std: Vec<f32>,
}

/// The normaliser's full state, for save/load.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct NormalizerSnapshot {
    /// Sums per component.
    pub sum: Vec<f64>,
    /// Sums of squares per component.
    pub sumsq: Vec<f64>,
    /// Vectors seen.
    pub count: f64,
}

impl Normalizer {
    /// A normaliser for vectors of `dim` components with mean 0 and std 1 until updated.
    pub fn new(dim: usize, eps: f64, clip_input: f32, clip_output: f32) -> Self {
        Self {
            dim,
            eps,
            clip_input,
            clip_output,
            sum: vec![0.0; dim],
            sumsq: vec![0.0; dim],
            count: 0.0,
            mean: vec![0.0; dim],
            std: vec![1.0; dim],
        }
    }

    /// Components per vector.
    pub fn dim(&self) -> usize {
        self.dim
    }

    /// Adds the vectors packed in `batch` (`dim` components each), clipped to ±`clip_input`,
    /// and recomputes mean and std.
    pub fn update(&mut self, batch: &[f32]) {
        if self.dim == 0 {
            return;
        }
        for row in batch.chunks_exact(self.dim) {
            for ((s, q), &x) in self.sum.iter_mut().zip(&mut self.sumsq).zip(row) {
                let x = f64::from(x.clamp(-self.clip_input, self.clip_input));
                *s += x;
                *q += x * x;
            }
            self.count += 1.0;
        }
        if self.count > 0.0 {
            for i in 0..self.dim {
                let mean = self.sum[i] / self.count;
                let var = self.sumsq[i] / self.count - mean * mean;
                self.mean[i] = mean as f32;
                self.std[i] = var.max(self.eps * self.eps).sqrt() as f32;
            }
        }
    }

    /// Normalises `x` into `out` (same length, a multiple of `dim`).
    pub fn normalize_into(&self, x: &[f32], out: &mut [f32]) {
        if self.dim == 0 {
            return;
        }
        for (row, dst) in x.chunks_exact(self.dim).zip(out.chunks_exact_mut(self.dim)) {
            for (((d, &v), &m), &s) in dst.iter_mut().zip(row).zip(&self.mean).zip(&self.std) {
                let v = v.clamp(-self.clip_input, self.clip_input);
                *d = ((v - m) / s).clamp(-self.clip_output, self.clip_output);
            }
        }
    }

    /// Current means.
    pub fn mean(&self) -> &[f32] {
        &self.mean
    }

    /// Current standard deviations (at least `eps`).
    pub fn std(&self) -> &[f32] {
        &self.std
    }

    /// The statistics, for saving.
    pub fn snapshot(&self) -> NormalizerSnapshot {
        NormalizerSnapshot {
            sum: self.sum.clone(),
            sumsq: self.sumsq.clone(),
            count: self.count,
        }
    }

    /// Restores saved statistics.
    pub fn restore(&mut self, s: &NormalizerSnapshot) -> Result<(), crate::NnError> {
        if s.sum.len() != self.dim || s.sumsq.len() != self.dim {
            return Err(crate::NnError::Shape(format!(
                "normaliser of {} components, saved {}",
                self.dim,
                s.sum.len()
            )));
        }
        self.sum.clone_from(&s.sum);
        self.sumsq.clone_from(&s.sumsq);
        self.count = s.count;
        self.update(&[]);
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::{Rng, SeedableRng};

    #[test]
    fn statistics_equal_a_direct_computation() {
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(1);
        let data: Vec<f32> = (0..3000)
            .map(|i| rng.gen_range(-2.0..2.0) + (i % 3) as f32)
            .collect();
        let mut n = Normalizer::new(3, 0.01, 200.0, 5.0);
        for chunk in data.chunks(300) {
            n.update(chunk);
        }
        for c in 0..3 {
            let xs: Vec<f64> = data
                .iter()
                .skip(c)
                .step_by(3)
                .map(|&x| f64::from(x))
                .collect();
            let mean = xs.iter().sum::<f64>() / xs.len() as f64;
            let std = (xs.iter().map(|x| (x - mean).powi(2)).sum::<f64>() / xs.len() as f64).sqrt();
            assert!((f64::from(n.mean()[c]) - mean).abs() < 1e-5, "mean {c}");
            assert!((f64::from(n.std()[c]) - std).abs() < 1e-5, "std {c}");
        }
    }

    #[test]
    fn clipping_bounds_hold() {
        let mut n = Normalizer::new(2, 0.01, 10.0, 5.0);
        n.update(&[0.0, 0.0, 0.0, 0.0]); // std floors at eps
        assert_eq!(n.std(), &[0.01, 0.01]);
        let mut out = [0.0; 4];
        n.normalize_into(&[1e6, -3.0, 0.001, -1e9], &mut out);
        assert_eq!(out[0], 5.0);
        assert_eq!(out[1], -5.0);
        assert!((out[2] - 0.1).abs() < 1e-5);
        assert_eq!(out[3], -5.0);
        // Input clipping: a huge value counts as clip_input in the statistics.
        let mut m = Normalizer::new(1, 0.01, 10.0, 5.0);
        m.update(&[1e9, 10.0]);
        assert_eq!(m.mean(), &[10.0]);
    }

    #[test]
    fn snapshot_round_trips() {
        let mut n = Normalizer::new(2, 0.01, 200.0, 5.0);
        n.update(&[1.0, 2.0, 3.0, 5.0]);
        let mut m = Normalizer::new(2, 0.01, 200.0, 5.0);
        m.restore(&n.snapshot()).unwrap();
        assert_eq!(n, m);
        assert!(Normalizer::new(3, 0.01, 200.0, 5.0)
            .restore(&n.snapshot())
            .is_err());
    }
}
