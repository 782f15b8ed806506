//! The statistics of a report: mean and sample standard deviation, the interquartile mean
//! (IQM), quantiles, and percentile-bootstrap intervals of the IQM — plain and stratified.
//!
//! **IQM.** The mean of the empirical quantile function over [0.25, 0.75]: sort the `n`
//! values; value `i` (0-based) owns the probability interval `[i/n, (i+1)/n]` and gets the
//! weight of that interval's overlap with [0.25, 0.75], divided by 0.5. When `n` is a
//! multiple of 4 this drops exactly the bottom and top quarter (IQM of 1..=8 is the mean of
//! 3, 4, 5, 6); otherwise the values straddling the quartiles count in part. This is the
//! definition of Agarwal et al. (2021, "rliable"); their code calls
//! `scipy.stats.trim_mean(x, 0.25)`, which instead drops `⌊n/4⌋` values at each end and
//! agrees with this one only when `n` is a multiple of 4. Values may be `+∞` (a run that
//! never reached its target): the IQM is finite exactly when every `+∞` falls in the top
//! quarter with zero weight, i.e. when at most a quarter of the values are infinite.
//!
//! **Bootstrap.** [`BOOTSTRAP_RESAMPLES`] resamples drawn with replacement by a
//! [`ChaCha8Rng`] seeded with [`BOOTSTRAP_SEED`] (every interval starts from the same seed,
//! so a report is reproducible and one cell does not depend on the others); the interval is
//! the percentile interval of the resampled IQMs, by nearest rank: the lower end is the
//! `⌈0.025·B⌉`-th smallest, the upper end the `⌈0.975·B⌉`-th smallest of the `B` resampled
//! values. The stratified bootstrap resamples within each stratum (task) as many values as
//! it has, then pools the strata.

use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

/// Bootstrap resamples per interval.
pub const BOOTSTRAP_RESAMPLES: usize = 2_000;

/// The seed of every bootstrap (the bytes of "gadrl").
pub const BOOTSTRAP_SEED: u64 = 0x67_61_64_72_6c;

/// Lower end of the interval, in per mille (2.5 %).
pub const INTERVAL_LOWER_PER_MILLE: usize = 25;

/// Upper end of the interval, in per mille (97.5 %).
pub const INTERVAL_UPPER_PER_MILLE: usize = 975;

/// A point estimate and its 95 % bootstrap interval (any of them may be `+∞`).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Interval {
    /// The statistic of the sample itself.
    pub estimate: f64,
    /// The 2.5 % percentile of the bootstrap distribution.
    pub lo: f64,
    /// The 97.5 % percentile of the bootstrap distribution.
    pub hi: f64,
}

/// The arithmetic mean; `None` for no values.
pub fn mean(x: &[f64]) -> Option<f64> {
    (!x.is_empty()).then(|| x.iter().sum::<f64>() / x.len() as f64)
}

/// The sample standard deviation (divisor `n − 1`); `None` for fewer than two values.
pub fn std_dev(x: &[f64]) -> Option<f64> {
    if x.len() < 2 {
        return None;
    }
    let m = mean(x)?;
    let ss: f64 = x.iter().map(|v| (v - m) * (v - m)).sum();
    Some((ss / (x.len() - 1) as f64).sqrt())
}

/// The values sorted ascending (`+∞` last).
pub fn sorted(x: &[f64]) -> Vec<f64> {
    let mut s = x.to_vec();
    s.sort_by(f64::total_cmp);
    s
}

/// The interquartile mean of `x` (see the module docs); `None` for no values or a NaN.
pub fn iqm(x: &[f64]) -> Option<f64> {
    if x.is_empty() || x.iter().any(|v| v.is_nan()) {
        return None;
    }
    Some(iqm_of_sorted(&sorted(x)))
}

/// The IQM of values already sorted ascending, none NaN, at least one.
///
/// In units of `1/(4n)`, value `i` owns `[4i, 4i + 4]` and the window is `[n, 3n]`: the
/// weights are exact integers summing to `2n`, and a value outside the window (an `+∞` in
/// the top quarter) is skipped rather than multiplied by zero.
fn iqm_of_sorted(s: &[f64]) -> f64 {
    let n = s.len();
    let mut sum = 0.0;
    for (i, v) in s.iter().enumerate() {
        let overlap = (4 * i + 4).min(3 * n).saturating_sub((4 * i).max(n));
        if overlap > 0 {
            sum += overlap as f64 * v;
        }
    }
    sum / (2 * n) as f64
}

/// The quantile `p` ∈ [0, 1] of values sorted ascending, by linear interpolation between
/// order statistics (numpy's default, Hyndman and Fan's type 7); `None` for no values.
pub fn quantile(sorted: &[f64], p: f64) -> Option<f64> {
    let last = sorted.len().checked_sub(1)?;
    let h = last as f64 * p.clamp(0.0, 1.0);
    let k = h.floor() as usize;
    let frac = h - k as f64;
    let lo = sorted[k];
    if k >= last || frac == 0.0 {
        return Some(lo);
    }
    let hi = sorted[k + 1];
    Some(if lo == hi { lo } else { lo + frac * (hi - lo) })
}

/// The nearest-rank percentile of values sorted ascending: the `⌈q·n/1000⌉`-th smallest
/// (the first one at least `q` per mille of the values are at or below); `None` for none.
pub fn nearest_rank(sorted: &[f64], per_mille: usize) -> Option<f64> {
    let n = sorted.len();
    let rank = (per_mille * n).div_ceil(1000).clamp(1, n.max(1));
    sorted.get(rank - 1).copied()
}

/// The bootstrap distribution of the IQM: `resamples` values, each the IQM of one
/// stratified resample of `strata` (every non-empty stratum resampled with replacement to
/// its own size, then pooled), drawn from `rng`. Empty strata are ignored; with no values
/// at all the distribution is empty.
pub fn bootstrap_iqm(strata: &[&[f64]], resamples: usize, rng: &mut ChaCha8Rng) -> Vec<f64> {
    let total: usize = strata.iter().map(|s| s.len()).sum();
    if total == 0 {
        return Vec::new();
    }
    let mut pooled = Vec::with_capacity(total);
    (0..resamples)
        .map(|_| {
            pooled.clear();
            for s in strata.iter().filter(|s| !s.is_empty()) {
                pooled.extend((0..s.len()).map(|_| s[rng.gen_range(0..s.len())]));
            }
            pooled.sort_by(f64::total_cmp);
            iqm_of_sorted(&pooled)
        })
        .collect()
}

/// The IQM of the pooled strata with its stratified 95 % percentile-bootstrap interval
/// ([`BOOTSTRAP_RESAMPLES`] resamples from [`BOOTSTRAP_SEED`]); `None` without values or
/// with a NaN.
pub fn stratified_iqm_interval(strata: &[&[f64]]) -> Option<Interval> {
    let pooled: Vec<f64> = strata.iter().flat_map(|s| s.iter().copied()).collect();
    let estimate = iqm(&pooled)?;
    let mut rng = ChaCha8Rng::seed_from_u64(BOOTSTRAP_SEED);
    let dist = sorted(&bootstrap_iqm(strata, BOOTSTRAP_RESAMPLES, &mut rng));
    Some(Interval {
        estimate,
        lo: nearest_rank(&dist, INTERVAL_LOWER_PER_MILLE)?,
        hi: nearest_rank(&dist, INTERVAL_UPPER_PER_MILLE)?,
    })
}

/// The IQM of `x` with its 95 % percentile-bootstrap interval (one stratum).
pub fn iqm_interval(x: &[f64]) -> Option<Interval> {
    stratified_iqm_interval(&[x])
}

#[cfg(test)]
mod tests {
    use super::*;

    const INF: f64 = f64::INFINITY;

    fn close(a: f64, b: f64) -> bool {
        (a - b).abs() <= 1e-12 * b.abs().max(1.0)
    }

    #[test]
    fn mean_and_sample_std() {
        // mean 5; squared deviations 9, 1, 1, 9 → 20 / (4 − 1).
        let x = [2.0, 4.0, 6.0, 8.0];
        assert_eq!(mean(&x), Some(5.0));
        assert!(close(std_dev(&x).unwrap(), (20.0f64 / 3.0).sqrt()));
        assert_eq!(std_dev(&[3.0]), None);
        assert_eq!(mean(&[]), None);
    }

    #[test]
    fn iqm_of_a_multiple_of_four_drops_each_quarter() {
        // 1..=8: drop 1, 2 and 7, 8 → mean(3, 4, 5, 6) = 4.5; the order does not matter.
        assert_eq!(iqm(&[8.0, 1.0, 7.0, 2.0, 6.0, 3.0, 5.0, 4.0]), Some(4.5));
        // n = 4: the middle two.
        assert_eq!(iqm(&[10.0, 1.0, 3.0, 5.0]), Some(4.0));
    }

    #[test]
    fn iqm_weights_straddling_values_in_part() {
        // n = 5: value i owns [i/5, (i+1)/5]. Overlaps with [0.25, 0.75]: x₀ 0, x₁
        // [0.25, 0.4] = 0.15, x₂ 0.2, x₃ [0.6, 0.75] = 0.15, x₄ 0. Divided by 0.5: weights
        // 0.3, 0.4, 0.3. For [0, 0, 1, 10, 10]: 0.3·0 + 0.4·1 + 0.3·10 = 3.4, where
        // scipy's trim_mean(x, 0.25) drops one value per end: mean(0, 1, 10) = 3.667.
        assert!(close(iqm(&[10.0, 0.0, 1.0, 10.0, 0.0]).unwrap(), 3.4));
        // n = 3: overlaps 1/12, 1/3, 1/12 → weights 1/6, 2/3, 1/6: (1 + 4·2 + 3)/6 = 2.
        assert!(close(iqm(&[1.0, 2.0, 3.0]).unwrap(), 2.0));
        assert!(close(
            iqm(&[1.0, 1.0, 4.0]).unwrap(),
            (1.0 + 4.0 + 4.0) / 6.0
        ));
        // n = 6: value i owns [i/6, (i+1)/6]; overlaps 0, 1/12, 1/6, 1/6, 1/12, 0 →
        // weights 1/6, 1/3, 1/3, 1/6 on x₁..x₄: (2 + 2·3 + 2·4 + 5)/6 = 3.5.
        assert!(close(iqm(&[1.0, 2.0, 3.0, 4.0, 5.0, 6.0]).unwrap(), 3.5));
        assert_eq!(iqm(&[7.0]), Some(7.0));
        assert_eq!(iqm(&[]), None);
        assert_eq!(iqm(&[1.0, f64::NAN]), None);
    }

    #[test]
    fn iqm_is_finite_while_at_most_a_quarter_never_reached() {
        // One ∞ in four lies in the top quarter, with zero weight.
        assert_eq!(iqm(&[1.0, 2.0, 3.0, INF]), Some(2.5));
        // One in three: the ∞ owns [2/3, 1], which overlaps [0.25, 0.75].
        assert_eq!(iqm(&[1.0, 2.0, INF]), Some(INF));
        // Two in eight: still zero weight; three in eight: infinite.
        assert_eq!(iqm(&[1.0, 2.0, 3.0, 4.0, 5.0, 6.0, INF, INF]), Some(4.5));
        assert_eq!(iqm(&[1.0, 2.0, 3.0, 4.0, 5.0, INF, INF, INF]), Some(INF));
    }

    #[test]
    fn quantiles_interpolate_and_nearest_rank_picks_a_value() {
        let s = [1.0, 2.0, 3.0, 4.0];
        assert_eq!(quantile(&s, 0.5), Some(2.5));
        assert_eq!(quantile(&s, 0.25), Some(1.75));
        assert_eq!(quantile(&s, 1.0), Some(4.0));
        assert_eq!(quantile(&[5.0], 0.3), Some(5.0));
        assert_eq!(quantile(&[1.0, INF], 0.5), Some(INF));
        assert_eq!(quantile(&[], 0.5), None);
        // 2000 values 1..=2000: the 50th and the 1950th.
        let big: Vec<f64> = (1..=2000).map(f64::from).collect();
        assert_eq!(nearest_rank(&big, 25), Some(50.0));
        assert_eq!(nearest_rank(&big, 975), Some(1950.0));
        // 10 values: ⌈0.25⌉ = 1st, ⌈9.75⌉ = 10th.
        assert_eq!(nearest_rank(&big[..10], 25), Some(1.0));
        assert_eq!(nearest_rank(&big[..10], 975), Some(10.0));
        assert_eq!(nearest_rank(&[], 25), None);
    }

    #[test]
    fn bootstrap_of_three_values_matches_its_enumeration() {
        // Resampling [1, 2, 3] gives 27 equally likely ordered triples. Their IQMs
        // (sorted triple a ≤ b ≤ c: (a + 4b + c)/6) by multiset and multiplicity:
        //   {1,1,1} 1 ×1   {1,1,2} 7/6 ×3   {1,1,3} 8/6 ×3   {1,2,2} 11/6 ×3
        //   {1,2,3} 2 ×6   {1,3,3} 16/6 ×3  {2,2,2} 2 ×1     {2,2,3} 13/6 ×3
        //   {2,3,3} 17/6 ×3  {3,3,3} 3 ×1
        // The smallest value, 1, has probability 1/27 = 3.7 % ≥ 2.5 %, so the 2.5 %
        // percentile is 1 whenever the 2000 draws hold ≥ 50 of them (expected 74, sd 8.4);
        // likewise the 97.5 % percentile is 3.
        let enumerated: [(f64, u32); 9] = [
            (1.0, 1),
            (7.0 / 6.0, 3),
            (8.0 / 6.0, 3),
            (11.0 / 6.0, 3),
            (2.0, 7),
            (13.0 / 6.0, 3),
            (16.0 / 6.0, 3),
            (17.0 / 6.0, 3),
            (3.0, 1),
        ];
        let x = [1.0, 2.0, 3.0];
        let mut rng = ChaCha8Rng::seed_from_u64(BOOTSTRAP_SEED);
        let dist = bootstrap_iqm(&[&x], BOOTSTRAP_RESAMPLES, &mut rng);
        assert_eq!(dist.len(), BOOTSTRAP_RESAMPLES);
        let mut counts = [0u32; 9];
        for v in &dist {
            let k = enumerated.iter().position(|(e, _)| close(*v, *e));
            counts[k.unwrap_or_else(|| panic!("{v} is no enumerated IQM"))] += 1;
        }
        // Each frequency within 5 binomial standard deviations of its probability.
        for ((_, m), c) in enumerated.iter().zip(counts) {
            let p = f64::from(*m) / 27.0;
            let expected = p * BOOTSTRAP_RESAMPLES as f64;
            let sd = (expected * (1.0 - p)).sqrt();
            assert!((f64::from(c) - expected).abs() < 5.0 * sd, "{counts:?}");
        }
        let ci = iqm_interval(&x).unwrap();
        assert_eq!((ci.estimate, ci.lo, ci.hi), (2.0, 1.0, 3.0));
    }

    #[test]
    fn bootstrap_of_two_values_and_its_bounds() {
        // [a, b]: IQMs a (1/4), (a + b)/2 (1/2), b (1/4): the interval is [a, b].
        let ci = iqm_interval(&[4.0, 10.0]).unwrap();
        assert_eq!((ci.estimate, ci.lo, ci.hi), (7.0, 4.0, 10.0));
        // Any resample's IQM lies within [min, max] of the sample.
        let x = [3.0, 9.0, 4.0, 12.0, 7.0];
        let mut rng = ChaCha8Rng::seed_from_u64(1);
        assert!(bootstrap_iqm(&[&x], 500, &mut rng)
            .iter()
            .all(|v| (3.0..=12.0).contains(v)));
        // A constant sample has a degenerate interval.
        let ci = iqm_interval(&[5.0; 6]).unwrap();
        assert_eq!((ci.lo, ci.hi), (5.0, 5.0));
        // Half never reached: the resampled IQM is often ∞, and so is the upper end.
        let ci = iqm_interval(&[1.0, 2.0, INF, INF]).unwrap();
        assert_eq!((ci.estimate, ci.hi), (INF, INF));
        assert!(ci.lo.is_finite());
        assert_eq!(iqm_interval(&[]), None);
    }

    #[test]
    fn the_stratified_bootstrap_keeps_each_stratum_size() {
        // Strata [0, 0] and [10, 10, 10, 10]: every resample holds exactly two 0s and four
        // 10s, so every resampled IQM is the IQM of [0, 0, 10, 10, 10, 10] (n = 6, weights
        // 1/6, 1/3, 1/3, 1/6 on x₁..x₄: (0 + 10/3 + 10/3 + 10/6) = 25/3); an unstratified
        // bootstrap of the pooled six would vary.
        let a = [0.0, 0.0];
        let b = [10.0; 4];
        let mut rng = ChaCha8Rng::seed_from_u64(BOOTSTRAP_SEED);
        let dist = bootstrap_iqm(&[&a, &b, &[]], 300, &mut rng);
        assert!(dist.iter().all(|v| close(*v, 25.0 / 3.0)));
        let ci = stratified_iqm_interval(&[&a, &b]).unwrap();
        assert!(close(ci.estimate, 25.0 / 3.0) && close(ci.lo, ci.estimate));
        let pooled = [0.0, 0.0, 10.0, 10.0, 10.0, 10.0];
        let plain = iqm_interval(&pooled).unwrap();
        assert!(plain.lo < ci.lo);
        // Reproducible: the same seed every time.
        assert_eq!(
            iqm_interval(&[1.0, 5.0, 2.0, 8.0]),
            iqm_interval(&[1.0, 5.0, 2.0, 8.0])
        );
    }
}
