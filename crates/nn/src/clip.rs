//! Gradient-norm clipping over all of a network's buffers, as PyTorch's
//! `clip_grad_norm_` (the `max_grad_norm` of Stable-Baselines3's PPO and A2C).

/// The L2 norm of all gradients together.
pub fn global_norm(grads: &[Vec<f32>]) -> f32 {
    grads
        .iter()
        .flatten()
        .map(|&g| f64::from(g) * f64::from(g))
        .sum::<f64>()
        .sqrt() as f32
}

/// Scales every gradient by `max_norm / (norm + 1e-6)` when the global norm exceeds
/// `max_norm`; returns the norm before clipping.
pub fn clip_grad_norm(grads: &mut [Vec<f32>], max_norm: f32) -> f32 {
    let norm = global_norm(grads);
    let coef = max_norm / (norm + 1e-6);
    if coef < 1.0 {
        grads.iter_mut().flatten().for_each(|g| *g *= coef);
    }
    norm
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn large_gradients_are_scaled_to_the_max_norm_and_small_ones_kept() {
        // Norm of (3, 4) and (12): 13.
        let mut g = vec![vec![3.0f32, 4.0], vec![12.0]];
        let norm = clip_grad_norm(&mut g, 0.5);
        assert!((norm - 13.0).abs() < 1e-6);
        assert!((global_norm(&g) - 0.5).abs() < 1e-5);
        let coef = 0.5 / (13.0 + 1e-6);
        assert!((g[0][0] - 3.0 * coef).abs() < 1e-7 && (g[1][0] - 12.0 * coef).abs() < 1e-7);

        let mut small = vec![vec![0.1f32, -0.2]];
        let before = small.clone();
        clip_grad_norm(&mut small, 0.5);
        assert_eq!(small, before);
    }
}
