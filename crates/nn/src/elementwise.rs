//! The element-wise passes — Adam, RMSprop, Polyak averaging and the finiteness check over
//! flat parameter buffers, tanh over activations — compiled for the widest SIMD the CPU has,
//! chosen at run time.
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

/// Coefficients of `tanh(a) = a + a³·P(a²)` on [0, 0.625] (a least-squares fit of the
/// relative error, evaluated in f32).
const TANH_SMALL: [f32; 5] = [
    -0.333_332_87,
    0.133_315_13,
    -0.053_744_64,
    0.020_653_063,
    -0.005_718_891_5,
];
/// Coefficients of `eʳ = 1 + r + r²·Q(r)` on [−ln2/2, ln2/2] (fit as above).
const EXP_REDUCED: [f32; 5] = [
    0.499_999_88,
    0.166_665_18,
    0.041_669_533,
    0.008_368_919,
    0.001_375_140_9,
];

fn horner(c: &[f32; 5], z: f32) -> f32 {
    (((c[4] * z + c[3]) * z + c[2]) * z + c[1]) * z + c[0]
}

/// tanh in straight-line f32 arithmetic (no call, no branch, so loops of it vectorise):
/// a polynomial below |x| = 0.625, `1 − 2/(e^{2|x|} + 1)` above, with `e^y = 2^k·e^r` from a
/// polynomial on the reduced `r`. Within 1.32 ulp of the exact value over [−12, 12] (glibc's
/// `tanhf`: within 1.37); exactly ±1 from |x| ≈ 9.01 on, as the rounded exact value; NaN for NaN.
#[inline(always)]
pub(crate) fn tanh(x: f32) -> f32 {
    const LOG2E: f32 = std::f32::consts::LOG2_E;
    const LN2_HI: f32 = 0.693_145_75; // ln 2 split so k·LN2_HI is exact for k < 2⁸
    const LN2_LO: f32 = 1.428_606_8e-6;
    let a = x.abs().min(10.0);
    let z = a * a;
    let small = a + a * z * horner(&TANH_SMALL, z);
    let y = a + a;
    let k = (y * LOG2E + 0.5).floor();
    let r = y - k * LN2_HI - k * LN2_LO;
    let exp_r = 1.0 + r + r * r * horner(&EXP_REDUCED, r);
    let two_k = f32::from_bits(((k as i32 + 127) as u32) << 23);
    let large = 1.0 - 2.0 / (exp_r * two_k + 1.0);
    let t = if a < 0.625 { small } else { large };
    if x.is_nan() {
        x
    } else {
        t.copysign(x)
    }
}

/// `x ← scale · tanh(x)`.
#[multiversion(targets("x86_64+avx512f+avx512vl", "x86_64+avx2+fma", "x86_64+sse4.1"))]
pub(crate) fn scaled_tanh(x: &mut [f32], scale: f32) {
    for v in x.iter_mut() {
        *v = scale * tanh(*v);
    }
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

    /// Against the exact value (f64) over a dense grid and the special values; and every SIMD
    /// width gives the scalar function's bits.
    #[test]
    fn tanh_is_within_two_ulp_everywhere() {
        let mut worst = 0.0f64;
        for i in 0..=2_000_000 {
            let x = -12.0 + 24.0 * i as f32 / 2_000_000.0;
            let exact = f64::from(x).tanh();
            // The spacing of f32 values around the exact one.
            let ulp = 2f64.powi(exact.abs().max(1e-30).log2().floor() as i32 - 23);
            worst = worst.max((f64::from(tanh(x)) - exact).abs() / ulp);
        }
        assert!(worst <= 2.0, "worst error {worst} ulp");
        for x in [1e-30f32, -1e-20, 1e-8, 0.624_999, 0.625, 8.999, 9.0, 30.0] {
            let exact = f64::from(x).tanh();
            assert!(
                (f64::from(tanh(x)) - exact).abs() <= 2.0 * f64::from(f32::EPSILON) * exact.abs(),
                "{x}"
            );
        }
        assert_eq!(tanh(0.0).to_bits(), 0.0f32.to_bits());
        assert_eq!(tanh(-0.0).to_bits(), (-0.0f32).to_bits());
        assert_eq!((tanh(f32::INFINITY), tanh(f32::NEG_INFINITY)), (1.0, -1.0));
        assert!(tanh(f32::NAN).is_nan());

        let xs = values(1037, 9).iter().map(|v| v * 7.0).collect::<Vec<_>>();
        let mut simd = xs.clone();
        scaled_tanh(&mut simd, 0.5);
        let scalar: Vec<f32> = xs.iter().map(|&x| 0.5 * tanh(x)).collect();
        assert_eq!(simd, scalar);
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
