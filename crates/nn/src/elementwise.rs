//! The element-wise passes over flat parameter buffers — Adam, RMSprop, Polyak averaging, the
//! finiteness check — compiled for the widest SIMD the CPU has, chosen at run time.
//!
//! Each is one loop of IEEE-exact operations (no fused multiply-add: Rust never contracts),
//! so every SIMD width gives the same bits as the scalar loop.

use multiversion::multiversion;

/// One Adam step on one buffer: `m ← b1·m + (1 − b1)·g`, `v ← b2·v + (1 − b2)·g²`,
/// `p -= step·m / (√v / c2_sqrt + eps)` (the bias corrections folded in, as PyTorch does).
#[multiversion(targets("x86_64+avx512f+avx512vl", "x86_64+avx2+fma", "x86_64+sse4.1"))]
#[allow(clippy::too_many_arguments)]
pub(crate) fn adam(
    p: &mut [f32],
    g: &[f32],
    m: &mut [f32],
    v: &mut [f32],
    (b1, b2): (f32, f32),
    step: f32,
    c2_sqrt: f32,
    eps: f32,
) {
    let n = p.len().min(g.len()).min(m.len()).min(v.len());
    let (p, g, m, v) = (&mut p[..n], &g[..n], &mut m[..n], &mut v[..n]);
    for i in 0..n {
        let gi = g[i];
        m[i] = b1 * m[i] + (1.0 - b1) * gi;
        v[i] = b2 * v[i] + (1.0 - b2) * gi * gi;
        p[i] -= step * m[i] / (v[i].sqrt() / c2_sqrt + eps);
    }
}

/// One RMSprop step on one buffer: `v ← α·v + (1 − α)·g²`, `p -= lr·g / (√v + eps)`.
#[multiversion(targets("x86_64+avx512f+avx512vl", "x86_64+avx2+fma", "x86_64+sse4.1"))]
pub(crate) fn rmsprop(p: &mut [f32], g: &[f32], v: &mut [f32], lr: f32, alpha: f32, eps: f32) {
    let n = p.len().min(g.len()).min(v.len());
    let (p, g, v) = (&mut p[..n], &g[..n], &mut v[..n]);
    for i in 0..n {
        let gi = g[i];
        v[i] = alpha * v[i] + (1.0 - alpha) * gi * gi;
        p[i] -= lr * gi / (v[i].sqrt() + eps);
    }
}

/// `t ← polyak·t + (1 − polyak)·m`.
#[multiversion(targets("x86_64+avx512f+avx512vl", "x86_64+avx2+fma", "x86_64+sse4.1"))]
pub(crate) fn polyak(t: &mut [f32], m: &[f32], polyak: f32) {
    let n = t.len().min(m.len());
    let (t, m) = (&mut t[..n], &m[..n]);
    for i in 0..n {
        t[i] = polyak * t[i] + (1.0 - polyak) * m[i];
    }
}

/// Whether every value is finite. No early exit and integer arithmetic only, so it
/// vectorises: a value is finite unless its exponent bits are all ones.
#[multiversion(targets("x86_64+avx512f+avx512vl", "x86_64+avx2+fma", "x86_64+sse4.1"))]
pub(crate) fn all_finite(x: &[f32]) -> bool {
    const EXPONENT: u32 = 0x7f80_0000;
    let mut max = 0u32;
    for &v in x {
        max = max.max(v.to_bits() & EXPONENT);
    }
    max < EXPONENT
}

#[cfg(test)]
mod tests {
    use super::*;

    fn values(n: usize, seed: u32) -> Vec<f32> {
        (0..n as u32)
            .map(|i| ((i.wrapping_mul(2_654_435_761) ^ seed) % 2001) as f32 / 1000.0 - 1.0)
            .collect()
    }

    /// The old scalar loops, verbatim, as the reference.
    #[test]
    fn the_simd_passes_give_the_scalar_loops_bits() {
        let n = 1037; // not a multiple of any vector width
        let g = values(n, 1);
        let (mut p, mut m, mut v) = (values(n, 2), values(n, 3), values(n, 4));
        v.iter_mut().for_each(|x| *x = x.abs());
        let (mut p2, mut m2, mut v2) = (p.clone(), m.clone(), v.clone());
        let (b1, b2, step, c2s, eps) = (0.9f32, 0.999f32, 1e-3f32, 0.0447f32, 1e-8f32);
        adam(&mut p, &g, &mut m, &mut v, (b1, b2), step, c2s, eps);
        for (((p, &g), m), v) in p2.iter_mut().zip(&g).zip(&mut m2).zip(&mut v2) {
            *m = b1 * *m + (1.0 - b1) * g;
            *v = b2 * *v + (1.0 - b2) * g * g;
            *p -= step * *m / (v.sqrt() / c2s + eps);
        }
        assert_eq!((p, m, v), (p2, m2, v2));

        let (mut p, mut v) = (values(n, 5), values(n, 6));
        v.iter_mut().for_each(|x| *x = x.abs());
        let (mut p2, mut v2) = (p.clone(), v.clone());
        rmsprop(&mut p, &g, &mut v, 7e-4, 0.99, 1e-5);
        for ((p, &g), v) in p2.iter_mut().zip(&g).zip(&mut v2) {
            *v = 0.99 * *v + (1.0 - 0.99) * g * g;
            *p -= 7e-4 * g / (v.sqrt() + 1e-5);
        }
        assert_eq!((p, v), (p2, v2));

        let mut t = values(n, 7);
        let mut t2 = t.clone();
        polyak(&mut t, &g, 0.95);
        t2.iter_mut()
            .zip(&g)
            .for_each(|(t, &m)| *t = 0.95 * *t + (1.0 - 0.95) * m);
        assert_eq!(t, t2);
    }

    #[test]
    fn all_finite_finds_one_bad_value_anywhere() {
        let mut x = values(1037, 8);
        assert!(all_finite(&x));
        assert!(all_finite(&[]));
        for bad in [f32::NAN, f32::INFINITY, f32::NEG_INFINITY] {
            for at in [0, 517, 1036] {
                let keep = x[at];
                x[at] = bad;
                assert!(!all_finite(&x), "{bad} at {at}");
                x[at] = keep;
            }
        }
        // Large finite values must not overflow the check.
        assert!(all_finite(&[f32::MAX, -f32::MAX, f32::MAX]));
    }
}
