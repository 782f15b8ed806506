//! The statistics of a report: mean and sample standard deviation, the interquartile mean
//! (IQM), quantiles, and percentile-bootstrap intervals of the IQM — plain and stratified.
//!
//! **IQM.** rliable's own (Agarwal et al., 2021): `scipy.stats.trim_mean(x, 0.25)` — sort
//! the `n` values, drop `⌊n/4⌋` whole values at each end, take the mean of the rest (IQM of
//! 1..=8 is the mean of 3, 4, 5, 6; of five values, the mean of the middle three). Values may
//! be `+∞` (a run that never reached its target): the IQM is finite exactly when at most
//! `⌊n/4⌋` values are infinite (all of them dropped with the top end).
//!
//! **The paper's statistic.** [`capped_mean_interval`]: the plain mean over all finished
//! runs with a never-reached run entered at the cap (what the paper's tables did), with a
//! percentile-bootstrap interval drawn the same way as the IQM's.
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

/// The IQM of values already sorted ascending, none NaN, at least one: `⌊n/4⌋` dropped at
/// each end, the mean of the rest (an `+∞` among the dropped never enters the sum).
fn iqm_of_sorted(s: &[f64]) -> f64 {
    let cut = s.len() / 4;
    let kept = &s[cut..s.len() - cut];
    kept.iter().sum::<f64>() / kept.len() as f64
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
    bootstrap(strata, resamples, rng, iqm_of_sorted)
}

/// The bootstrap distribution of `statistic` (given each pooled resample sorted ascending).
fn bootstrap(
    strata: &[&[f64]],
    resamples: usize,
    rng: &mut ChaCha8Rng,
    statistic: fn(&[f64]) -> f64,
) -> Vec<f64> {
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
            statistic(&pooled)
        })
        .collect()
}

/// `estimate` with the nearest-rank 95 % interval of `statistic`'s bootstrap distribution
/// ([`BOOTSTRAP_RESAMPLES`] resamples from [`BOOTSTRAP_SEED`]).
fn interval(strata: &[&[f64]], estimate: f64, statistic: fn(&[f64]) -> f64) -> Option<Interval> {
    let mut rng = ChaCha8Rng::seed_from_u64(BOOTSTRAP_SEED);
    let dist = sorted(&bootstrap(strata, BOOTSTRAP_RESAMPLES, &mut rng, statistic));
    Some(Interval {
        estimate,
        lo: nearest_rank(&dist, INTERVAL_LOWER_PER_MILLE)?,
        hi: nearest_rank(&dist, INTERVAL_UPPER_PER_MILLE)?,
    })
}

/// The IQM of the pooled strata with its stratified 95 % percentile-bootstrap interval
/// ([`BOOTSTRAP_RESAMPLES`] resamples from [`BOOTSTRAP_SEED`]); `None` without values or
/// with a NaN.
pub fn stratified_iqm_interval(strata: &[&[f64]]) -> Option<Interval> {
    let pooled: Vec<f64> = strata.iter().flat_map(|s| s.iter().copied()).collect();
    let estimate = iqm(&pooled)?;
    interval(strata, estimate, iqm_of_sorted)
}

/// The IQM of `x` with its 95 % percentile-bootstrap interval (one stratum).
pub fn iqm_interval(x: &[f64]) -> Option<Interval> {
    stratified_iqm_interval(&[x])
}

/// The paper's statistic: the mean of `x`, in which the caller has entered every run that
/// never reached the target at the cap, with its 95 % percentile-bootstrap interval (the
/// same resampling as the IQM's); `None` without values or with a non-finite one.
pub fn capped_mean_interval(x: &[f64]) -> Option<Interval> {
    if x.iter().any(|v| !v.is_finite()) {
        return None;
    }
    interval(&[x], mean(x)?, |s| s.iter().sum::<f64>() / s.len() as f64)
}

/// Two independent samples' ratio of means, `mean(x) ÷ mean(y)`, with its 95 % percentile
/// bootstrap interval: each of [`BOOTSTRAP_RESAMPLES`] resamples draws `x` with replacement
/// to its size, then `y` to its size (one [`ChaCha8Rng`] seeded with [`BOOTSTRAP_SEED`]), and
/// divides the two means; the interval is by nearest rank, as every other. `None` when either
/// sample is empty, a value is not finite, an `x` is negative or a `y` is not positive (so
/// no resample divides by 0).
pub fn ratio_of_means_interval(x: &[f64], y: &[f64]) -> Option<Interval> {
    let finite = |s: &[f64]| s.iter().all(|v| v.is_finite());
    if !(finite(x) && finite(y) && x.iter().all(|&v| v >= 0.0) && y.iter().all(|&v| v > 0.0)) {
        return None;
    }
    let estimate = mean(x)? / mean(y)?;
    let mut rng = ChaCha8Rng::seed_from_u64(BOOTSTRAP_SEED);
    let mut draw = |s: &[f64]| -> f64 {
        (0..s.len())
            .map(|_| s[rng.gen_range(0..s.len())])
            .sum::<f64>()
            / s.len() as f64
    };
    let dist: Vec<f64> = (0..BOOTSTRAP_RESAMPLES)
        .map(|_| {
            let top = draw(x);
            top / draw(y)
        })
        .collect();
    let dist = sorted(&dist);
    Some(Interval {
        estimate,
        lo: nearest_rank(&dist, INTERVAL_LOWER_PER_MILLE)?,
        hi: nearest_rank(&dist, INTERVAL_UPPER_PER_MILLE)?,
    })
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
    fn iqm_drops_whole_values_as_scipy_trim_mean() {
        // n = 5: ⌊5/4⌋ = 1 dropped per end: mean(0, 1, 10) = 11/3, as
        // `scipy.stats.trim_mean([10, 0, 1, 10, 0], 0.25)`.
        assert!(close(
            iqm(&[10.0, 0.0, 1.0, 10.0, 0.0]).unwrap(),
            11.0 / 3.0
        ));
        // n = 3: nothing dropped, the plain mean.
        assert!(close(iqm(&[1.0, 2.0, 3.0]).unwrap(), 2.0));
        assert!(close(iqm(&[1.0, 1.0, 4.0]).unwrap(), 2.0));
        // n = 6: one per end: mean(2, 3, 4, 5).
        assert!(close(iqm(&[1.0, 2.0, 3.0, 4.0, 5.0, 6.0]).unwrap(), 3.5));
        // n = 10 (the paper's seeds): two per end.
        let ten: Vec<f64> = (1..=10).map(f64::from).collect();
        assert!(close(iqm(&ten).unwrap(), 5.5));
        assert!(close(
            iqm(&[100.0, 1.0, 2.0, 3.0, 4.0, 5.0, 6.0, 7.0, 8.0, 9.0]).unwrap(),
            (3.0 + 4.0 + 5.0 + 6.0 + 7.0 + 8.0) / 6.0
        ));
        assert_eq!(iqm(&[7.0]), Some(7.0));
        assert_eq!(iqm(&[]), None);
        assert_eq!(iqm(&[1.0, f64::NAN]), None);
    }

    #[test]
    fn the_capped_mean_is_the_plain_mean_with_its_bootstrap_interval() {
        let ci = capped_mean_interval(&[4.0, 10.0]).unwrap();
        assert_eq!((ci.estimate, ci.lo, ci.hi), (7.0, 4.0, 10.0));
        let ci = capped_mean_interval(&[2.0, 60.0, 60.0, 6.0]).unwrap();
        assert_eq!(ci.estimate, 32.0);
        assert!(2.0 <= ci.lo && ci.lo < 32.0 && 32.0 < ci.hi && ci.hi <= 60.0);
        // The caller enters never-reached runs at the cap: an ∞ is refused.
        assert_eq!(capped_mean_interval(&[1.0, INF]), None);
        assert_eq!(capped_mean_interval(&[]), None);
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
        // Resampling [1, 2, 3] gives 27 equally likely ordered triples; with n = 3 nothing is
        // trimmed, so a triple's IQM is its mean. By value and multiplicity:
        //   1 ×1 {1,1,1}   4/3 ×3 {1,1,2}   5/3 ×6 {1,1,3} {1,2,2}   2 ×7 {1,2,3} {2,2,2}
        //   7/3 ×6 {1,3,3} {2,2,3}   8/3 ×3 {2,3,3}   3 ×1 {3,3,3}
        // The smallest value, 1, has probability 1/27 = 3.7 % ≥ 2.5 %, so the 2.5 %
        // percentile is 1 whenever the 2000 draws hold ≥ 50 of them (expected 74, sd 8.4);
        // likewise the 97.5 % percentile is 3.
        let enumerated: [(f64, u32); 7] = [
            (1.0, 1),
            (4.0 / 3.0, 3),
            (5.0 / 3.0, 6),
            (2.0, 7),
            (7.0 / 3.0, 6),
            (8.0 / 3.0, 3),
            (3.0, 1),
        ];
        let x = [1.0, 2.0, 3.0];
        let mut rng = ChaCha8Rng::seed_from_u64(BOOTSTRAP_SEED);
        let dist = bootstrap_iqm(&[&x], BOOTSTRAP_RESAMPLES, &mut rng);
        assert_eq!(dist.len(), BOOTSTRAP_RESAMPLES);
        let mut counts = [0u32; 7];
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
        // 10s, so every resampled IQM is the IQM of [0, 0, 10, 10, 10, 10] (n = 6, one value
        // dropped per end: mean(0, 10, 10, 10) = 7.5); an unstratified bootstrap of the
        // pooled six would vary.
        let a = [0.0, 0.0];
        let b = [10.0; 4];
        let mut rng = ChaCha8Rng::seed_from_u64(BOOTSTRAP_SEED);
        let dist = bootstrap_iqm(&[&a, &b, &[]], 300, &mut rng);
        assert!(dist.iter().all(|v| close(*v, 7.5)));
        let ci = stratified_iqm_interval(&[&a, &b]).unwrap();
        assert!(close(ci.estimate, 7.5) && close(ci.lo, ci.estimate));
        let pooled = [0.0, 0.0, 10.0, 10.0, 10.0, 10.0];
        let plain = iqm_interval(&pooled).unwrap();
        assert!(plain.lo < ci.lo);
        // Reproducible: the same seed every time.
        assert_eq!(
            iqm_interval(&[1.0, 5.0, 2.0, 8.0]),
            iqm_interval(&[1.0, 5.0, 2.0, 8.0])
        );
    }

    #[test]
    fn the_ratio_of_means_of_two_samples_and_its_bootstrap() {
        // Identical samples: the ratio is 1; a constant y divides x's resampled means.
        let x = [2.0, 4.0, 6.0, 8.0];
        let ci = ratio_of_means_interval(&x, &x).unwrap();
        assert_eq!(ci.estimate, 1.0);
        assert!(ci.lo < 1.0 && 1.0 < ci.hi);
        // x = [1, 3], y = [2]: y's resamples are all 2, x's means 1 (¼), 2 (½), 3 (¼), so
        // the ratios are 0.5, 1, 1.5 and the interval [0.5, 1.5] (2.5 % ≪ ¼).
        let ci = ratio_of_means_interval(&[1.0, 3.0], &[2.0]).unwrap();
        assert_eq!((ci.estimate, ci.lo, ci.hi), (1.0, 0.5, 1.5));
        // Constant samples: a degenerate interval at the ratio.
        let ci = ratio_of_means_interval(&[3.0; 5], &[12.0; 7]).unwrap();
        assert_eq!((ci.estimate, ci.lo, ci.hi), (0.25, 0.25, 0.25));
        // The same draws by hand: x's resample, then y's, from one generator.
        let (x, y) = ([5.0, 1.0, 9.0], [2.0, 7.0, 3.0, 4.0]);
        let mut rng = ChaCha8Rng::seed_from_u64(BOOTSTRAP_SEED);
        let mut by_hand = Vec::new();
        for _ in 0..BOOTSTRAP_RESAMPLES {
            let mut a = 0.0;
            for _ in 0..x.len() {
                a += x[rng.gen_range(0..x.len())];
            }
            let mut b = 0.0;
            for _ in 0..y.len() {
                b += y[rng.gen_range(0..y.len())];
            }
            by_hand.push((a / 3.0) / (b / 4.0));
        }
        by_hand.sort_by(f64::total_cmp);
        let ci = ratio_of_means_interval(&x, &y).unwrap();
        assert_eq!(ci.estimate, 5.0 / 4.0);
        assert_eq!((ci.lo, ci.hi), (by_hand[49], by_hand[1949]));
        // Refused: an empty sample, a y of 0, a non-finite value.
        assert_eq!(ratio_of_means_interval(&[], &[1.0]), None);
        assert_eq!(ratio_of_means_interval(&[1.0], &[0.0, 1.0]), None);
        assert_eq!(ratio_of_means_interval(&[INF], &[1.0]), None);
    }
}
