//! The diagonal Gaussian policy PPO and A2C share: the network gives the mean, a
//! state-independent parameter vector the log standard deviation (Stable-Baselines3's
//! `DiagGaussianDistribution`). Log-probabilities and entropies sum over action dimensions.

use rand::Rng;

/// ½·ln(2π).
const HALF_LN_2PI: f32 = 0.918_938_5;

/// `ln N(action; mean, exp(log_std)²)` summed over the dimensions.
pub fn log_prob(mean: &[f32], log_std: &[f32], action: &[f32]) -> f32 {
    mean.iter()
        .zip(log_std)
        .zip(action)
        .map(|((&m, &s), &a)| {
            let z = (a - m) / s.exp();
            -0.5 * z * z - s - HALF_LN_2PI
        })
        .sum()
}

/// The entropy `Σ (½ + ½·ln(2π) + log_std)`; it does not depend on the mean.
pub fn entropy(log_std: &[f32]) -> f32 {
    log_std.iter().map(|&s| 0.5 + HALF_LN_2PI + s).sum()
}

/// The gradients of [`log_prob`] with respect to the mean, `(a − μ)/σ²`, and to the log-std,
/// `((a − μ)/σ)² − 1`, written into `d_mean` and `d_log_std`.
pub fn log_prob_gradients(
    mean: &[f32],
    log_std: &[f32],
    action: &[f32],
    d_mean: &mut [f32],
    d_log_std: &mut [f32],
) {
    for i in 0..mean.len() {
        let sigma = log_std[i].exp();
        let z = (action[i] - mean[i]) / sigma;
        d_mean[i] = z / sigma;
        d_log_std[i] = z * z - 1.0;
    }
}

/// A sample `mean + exp(log_std)·ε`, ε standard normal (Box–Muller), into `out`.
pub fn sample(mean: &[f32], log_std: &[f32], rng: &mut impl Rng, out: &mut Vec<f32>) {
    out.clear();
    out.extend(
        mean.iter()
            .zip(log_std)
            .map(|(&m, &s)| m + s.exp() * crate::standard_normal(rng)),
    );
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::SeedableRng;

    #[test]
    fn log_prob_and_entropy_match_the_closed_form() {
        // One dimension, μ 0.5, σ 2, a 1.5: z = 0.5, ln p = −0.125 − ln 2 − ½ ln 2π.
        let lp = log_prob(&[0.5], &[2f32.ln()], &[1.5]);
        let hand = -0.125 - 2f64.ln() - 0.5 * (std::f64::consts::TAU).ln();
        assert!((f64::from(lp) - hand).abs() < 1e-6, "{lp} vs {hand}");
        // Independent dimensions add.
        let two = log_prob(&[0.5, 0.0], &[2f32.ln(), 0.0], &[1.5, 0.0]);
        let standard_at_0 = -0.5 * (std::f64::consts::TAU).ln();
        assert!((f64::from(two) - hand - standard_at_0).abs() < 1e-6);
        // Entropy of N(·, σ²): ½ ln(2πe σ²).
        let h = entropy(&[2f32.ln(), -1.0]);
        let closed = |s: f64| 0.5 * (std::f64::consts::TAU * std::f64::consts::E * s * s).ln();
        assert!(
            (f64::from(h) - closed(2.0) - closed((-1f64).exp())).abs() < 1e-5,
            "{h}"
        );
    }

    #[test]
    fn gradients_match_finite_differences() {
        let (mean, log_std, action) = ([0.3f32, -0.7], [-0.2f32, 0.4], [0.9f32, -1.5]);
        let (mut dm, mut ds) = ([0.0f32; 2], [0.0f32; 2]);
        log_prob_gradients(&mean, &log_std, &action, &mut dm, &mut ds);
        let h = 1e-3f32;
        for i in 0..2 {
            let (mut up, mut down) = (mean, mean);
            up[i] += h;
            down[i] -= h;
            let num =
                (log_prob(&up, &log_std, &action) - log_prob(&down, &log_std, &action)) / (2.0 * h);
            assert!((num - dm[i]).abs() < 1e-2, "d mean {i}: {num} vs {}", dm[i]);
            let (mut up, mut down) = (log_std, log_std);
            up[i] += h;
            down[i] -= h;
            let num = (log_prob(&mean, &up, &action) - log_prob(&mean, &down, &action)) / (2.0 * h);
            assert!(
                (num - ds[i]).abs() < 1e-2,
                "d log_std {i}: {num} vs {}",
                ds[i]
            );
        }
    }

    #[test]
    fn samples_have_the_mean_and_the_standard_deviation() {
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(4);
        let (mut sum, mut sum_sq, n) = (0.0f64, 0.0f64, 50_000);
        let mut out = Vec::new();
        for _ in 0..n {
            sample(&[1.0], &[0.5f32.ln()], &mut rng, &mut out);
            sum += f64::from(out[0]);
            sum_sq += f64::from(out[0]) * f64::from(out[0]);
        }
        let mean = sum / n as f64;
        let std = (sum_sq / n as f64 - mean * mean).sqrt();
        assert!(
            (mean - 1.0).abs() < 0.01 && (std - 0.5).abs() < 0.01,
            "{mean} {std}"
        );
    }
}
