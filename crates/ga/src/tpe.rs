//! Tree-structured Parzen estimators (Bergstra et al. 2011) with Optuna's defaults: random
//! points for the first `startup_trials`, then per parameter the told points split into the
//! best γ(n) = min(⌈0.1 n⌉, 25) and the rest, each a mixture of truncated Gaussians (Optuna's
//! bandwidths: the larger gap to a sorted neighbour, clipped to [range / min(100, n + 2),
//! range], plus a prior at the centre with the range as its width, older points weighted
//! down past 25), and of `ei_candidates` draws from the good mixture the one with the
//! largest log l(x) − log g(x). Univariate by default (Optuna's default before 5.0);
//! `multivariate = true` takes one product kernel per point over all parameters, as Optuna 5
//! does by default. A batch is asked with the
//! constant liar: each point already asked in it counts as one of the worst.
//! Works on the space's unit cube ([`crate::unit_cube`]); maximises the fitness.
//!
//! Exact pruning: a candidate is bounded by the r-th best told when its batch is asked, r =
//! max(keep, γ(evaluations)). What TPE asks depends on which told points are among the best
//! γ(n) ≤ r, never on how bad the others are, and the r-th best only improves; so a
//! candidate that cannot beat it never enters the good group, and a pruned run (told its
//! bar: a tie, ranked after the earlier point) changes nothing TPE asks, as the GA's pruning
//! changes nothing it breeds. The study's top `keep` stays exact too.

use gadrl_core::{
    Candidate, ConfigError, Optimizer, OptimizerConfig, OptimizerContext, OptimizerError, Scored,
    SearchSpace,
};
use rand::Rng;
use rand_chacha::ChaCha8Rng;
use serde::{Deserialize, Serialize};

use crate::common::{check_evaluations, initial_points, load_state, save_state, seeded_rng};
use crate::unit_cube::{Ledger, Observation};

/// `optimizer = { type = "tpe", evaluations = 330, batch = 10 }`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct TpeConfig {
    /// Candidates in all (330: the default GA's budget).
    pub evaluations: usize,
    /// Candidates per batch (run in parallel).
    pub batch: usize,
    /// Random candidates before the estimators take over (Optuna: 10).
    pub startup_trials: usize,
    /// Draws from the good points' mixture scored per parameter (Optuna: 24).
    pub ei_candidates: usize,
    /// Weight of the prior component in each mixture (Optuna: 1.0).
    pub prior_weight: f64,
    /// One estimator over all parameters together (Optuna's `multivariate = True`, its
    /// default since 5.0); false (the default here): one per parameter, Optuna's default
    /// before 5.0 and the variant these tests and benchmarks measured best on this space.
    pub multivariate: bool,
}

impl Default for TpeConfig {
    fn default() -> Self {
        Self {
            evaluations: 330,
            batch: 10,
            startup_trials: 10,
            ei_candidates: 24,
            prior_weight: 1.0,
            multivariate: false,
        }
    }
}

#[typetag::serde(name = "tpe")]
impl OptimizerConfig for TpeConfig {
    fn build(&self, context: &OptimizerContext) -> Result<Box<dyn Optimizer>, OptimizerError> {
        self.validate()?;
        Ok(Box::new(Tpe {
            config: self.clone(),
            space: context.space.clone(),
            keep: context.keep.max(1),
            initial: initial_points(
                &context.space,
                &context.initial,
                self.evaluations,
                "the evaluations",
            )?,
            state: TpeState {
                rng: seeded_rng(context.seed, "tpe"),
                ledger: Ledger::default(),
            },
        }))
    }

    fn validate(&self) -> Result<(), ConfigError> {
        check_evaluations(self.evaluations)?;
        ConfigError::count("batch", self.batch as u64, crate::MAX_BATCH)?;
        ConfigError::count("ei_candidates", self.ei_candidates as u64, 100_000)?;
        if self.startup_trials > crate::MAX_EVALUATIONS as usize {
            return Err(ConfigError::new(
                "startup_trials",
                "is more than any budget",
            ));
        }
        ConfigError::positive("prior_weight", self.prior_weight)
    }

    fn max_candidates(&self, _space: &SearchSpace) -> Option<u64> {
        Some(self.evaluations as u64)
    }
}

#[derive(Debug, Clone, Serialize, Deserialize)]
struct TpeState {
    rng: ChaCha8Rng,
    ledger: Ledger,
}

/// The TPE optimizer (see the module docs).
#[derive(Debug)]
pub struct Tpe {
    config: TpeConfig,
    space: SearchSpace,
    keep: usize,
    /// Asked first, in place of its first proposals ([`OptimizerContext::initial`]).
    initial: Vec<Vec<f64>>,
    state: TpeState,
}

/// Optuna's γ: how many of `n` told points count as good.
fn gamma(n: usize) -> usize {
    (n.div_ceil(10)).min(25)
}

/// Optuna's weights of `n` points in the order they were told: 1, older ones past the
/// latest 25 ramped down to 1/n.
fn weights(n: usize) -> Vec<f64> {
    if n < 25 {
        return vec![1.0; n];
    }
    let ramp = n - 25;
    let mut w: Vec<f64> = (0..ramp)
        .map(|i| {
            if ramp == 1 {
                1.0 / n as f64
            } else {
                1.0 / n as f64 + (1.0 - 1.0 / n as f64) * i as f64 / (ramp - 1) as f64
            }
        })
        .collect();
    w.extend(std::iter::repeat_n(1.0, 25));
    w
}

/// A mixture of Gaussians truncated to [0, 1].
struct Mixture {
    mus: Vec<f64>,
    sigmas: Vec<f64>,
    weights: Vec<f64>,
}

/// erf to 1.5e-7 (Abramowitz and Stegun 7.1.26).
fn erf(x: f64) -> f64 {
    let t = 1.0 / (1.0 + 0.327_591_1 * x.abs());
    let poly = t
        * (0.254_829_592
            + t * (-0.284_496_736
                + t * (1.421_413_741 + t * (-1.453_152_027 + t * 1.061_405_429))));
    let y = 1.0 - poly * (-x * x).exp();
    if x >= 0.0 {
        y
    } else {
        -y
    }
}

fn normal_cdf(z: f64) -> f64 {
    0.5 * (1.0 + erf(z / std::f64::consts::SQRT_2))
}

impl Mixture {
    /// Optuna's univariate Parzen estimator of points `points` (in [0, 1]) weighted `w`:
    /// each point's width the larger gap to its sorted neighbours (the outermost: their inner
    /// gap), clipped to [1 / min(100, n + 2), 1]; then the prior, at the centre with the
    /// whole range as its width.
    fn new(points: &[f64], w: &[f64], prior_weight: f64) -> Self {
        let n = points.len();
        let mut order: Vec<usize> = (0..n).collect();
        order.sort_by(|&a, &b| points[a].total_cmp(&points[b]));
        let mut with_ends = vec![0.0];
        with_ends.extend(order.iter().map(|&i| points[i]));
        with_ends.push(1.0);
        let mut sorted_sigmas: Vec<f64> = (0..n)
            .map(|k| (with_ends[k + 1] - with_ends[k]).max(with_ends[k + 2] - with_ends[k + 1]))
            .collect();
        // Optuna's consider_endpoints = False: the outermost take their inner gap only.
        if n >= 2 {
            sorted_sigmas[0] = with_ends[2] - with_ends[1];
            sorted_sigmas[n - 1] = with_ends[n] - with_ends[n - 1];
        }
        // The prior is a kernel too.
        let min_sigma = 1.0 / (100.0f64).min(2.0 + n as f64);
        let mut sigmas = vec![0.0; n];
        for (k, &i) in order.iter().enumerate() {
            sigmas[i] = sorted_sigmas[k].clamp(min_sigma, 1.0);
        }
        let mut mus = points.to_vec();
        mus.push(0.5);
        sigmas.push(1.0);
        let mut weights: Vec<f64> = w.to_vec();
        weights.push(if n == 0 { 1.0 } else { prior_weight });
        let total: f64 = weights.iter().sum();
        for x in &mut weights {
            *x /= total;
        }
        Self {
            mus,
            sigmas,
            weights,
        }
    }

    /// The log density of component `k` alone at `x` (truncated to [0, 1]).
    fn component_log_pdf(&self, k: usize, x: f64) -> f64 {
        let (mu, s) = (self.mus[k], self.sigmas[k]);
        let z = (x - mu) / s;
        let mass = (normal_cdf((1.0 - mu) / s) - normal_cdf(-mu / s)).max(1e-300);
        -0.5 * z * z - (s * (2.0 * std::f64::consts::PI).sqrt() * mass).ln()
    }

    fn log_pdf(&self, x: f64) -> f64 {
        let terms: Vec<f64> = (0..self.mus.len())
            .map(|k| self.weights[k].max(1e-300).ln() + self.component_log_pdf(k, x))
            .collect();
        log_sum_exp(&terms)
    }

    /// A component drawn by weight.
    fn pick<R: Rng>(&self, rng: &mut R) -> usize {
        let r: f64 = rng.gen();
        let mut acc = 0.0;
        for (i, &w) in self.weights.iter().enumerate() {
            acc += w;
            if r < acc {
                return i;
            }
        }
        self.weights.len() - 1
    }

    /// A draw from component `k`.
    fn sample_component<R: Rng>(&self, k: usize, rng: &mut R) -> f64 {
        let (mu, s) = (self.mus[k], self.sigmas[k]);
        for _ in 0..100 {
            let x = mu + s * standard_normal(rng);
            if (0.0..=1.0).contains(&x) {
                return x;
            }
        }
        mu.clamp(0.0, 1.0)
    }

    fn sample<R: Rng>(&self, rng: &mut R) -> f64 {
        let k = self.pick(rng);
        self.sample_component(k, rng)
    }
}

/// log Σ exp(terms), stably.
fn log_sum_exp(terms: &[f64]) -> f64 {
    let top = terms.iter().copied().fold(f64::NEG_INFINITY, f64::max);
    if !top.is_finite() {
        return top;
    }
    top + terms.iter().map(|t| (t - top).exp()).sum::<f64>().ln()
}

/// The multivariate estimator: one product kernel per point, its per-parameter widths those
/// of the univariate ones (Optuna's `multivariate = True`, its default since 5.0).
struct ProductMixture {
    dims: Vec<Mixture>,
}

impl ProductMixture {
    fn log_pdf(&self, x: &[f64]) -> f64 {
        let first = &self.dims[0];
        let terms: Vec<f64> = (0..first.mus.len())
            .map(|k| {
                first.weights[k].max(1e-300).ln()
                    + self
                        .dims
                        .iter()
                        .zip(x)
                        .map(|(m, &v)| m.component_log_pdf(k, v))
                        .sum::<f64>()
            })
            .collect();
        log_sum_exp(&terms)
    }

    fn sample<R: Rng>(&self, rng: &mut R) -> Vec<f64> {
        let k = self.dims[0].pick(rng);
        self.dims
            .iter()
            .map(|m| m.sample_component(k, rng))
            .collect()
    }
}

/// A standard normal draw (Box–Muller).
pub(crate) fn standard_normal<R: Rng>(rng: &mut R) -> f64 {
    let u1: f64 = rng.gen_range(f64::MIN_POSITIVE..1.0);
    let u2: f64 = rng.gen();
    (-2.0 * u1.ln()).sqrt() * (2.0 * std::f64::consts::PI * u2).cos()
}

impl Tpe {
    /// The rank of the told fitness a candidate must beat (see the module docs).
    fn rank(&self) -> usize {
        self.keep.max(gamma(self.config.evaluations))
    }

    /// The next point given the told `observations` and the `liars` asked in this batch.
    fn propose(&mut self, observations: &[Observation], liars: &[Vec<f64>]) -> Vec<f64> {
        let d = self.space.params.len();
        let rng = &mut self.state.rng;
        if observations.len() < self.config.startup_trials.max(1) {
            return (0..d).map(|_| rng.gen::<f64>()).collect();
        }
        // Best first (ties to the earlier told), failed ones last.
        let mut ranked: Vec<usize> = (0..observations.len()).collect();
        ranked.sort_by(|&a, &b| {
            observations[b]
                .fitness
                .total_cmp(&observations[a].fitness)
                .then(a.cmp(&b))
        });
        let n_below = gamma(observations.len() + liars.len()).min(observations.len());
        let mut below: Vec<usize> = ranked[..n_below].to_vec();
        let mut above: Vec<usize> = ranked[n_below..].to_vec();
        // Weighted in the order told.
        below.sort_unstable();
        above.sort_unstable();
        let (wb, wa) = (weights(below.len()), weights(above.len() + liars.len()));
        let estimators = |j: usize| {
            let good: Vec<f64> = below.iter().map(|&i| observations[i].u[j]).collect();
            let mut bad: Vec<f64> = above.iter().map(|&i| observations[i].u[j]).collect();
            bad.extend(liars.iter().map(|l| l[j]));
            (
                Mixture::new(&good, &wb, self.config.prior_weight),
                Mixture::new(&bad, &wa, self.config.prior_weight),
            )
        };
        if self.config.multivariate {
            let (l, g): (Vec<Mixture>, Vec<Mixture>) = (0..d).map(estimators).unzip();
            let (l, g) = (ProductMixture { dims: l }, ProductMixture { dims: g });
            let mut best = (f64::NEG_INFINITY, vec![0.5; d]);
            for _ in 0..self.config.ei_candidates {
                let x = l.sample(rng);
                let score = l.log_pdf(&x) - g.log_pdf(&x);
                if score > best.0 {
                    best = (score, x);
                }
            }
            return best.1;
        }
        (0..d)
            .map(|j| {
                let (l, g) = estimators(j);
                let mut best = (f64::NEG_INFINITY, 0.5);
                for _ in 0..self.config.ei_candidates {
                    let x = l.sample(rng);
                    let score = l.log_pdf(x) - g.log_pdf(x);
                    if score > best.0 {
                        best = (score, x);
                    }
                }
                best.1
            })
            .collect()
    }
}

impl Optimizer for Tpe {
    fn ask(&mut self) -> Result<Vec<Candidate>, OptimizerError> {
        if !self.state.ledger.pending.is_empty() {
            return Ok(self.state.ledger.asked());
        }
        let left = self.config.evaluations as u64 - self.state.ledger.next_index;
        let n = left.min(self.config.batch as u64) as usize;
        let observations = self.state.ledger.observations.clone();
        let mut liars: Vec<Vec<f64>> = Vec::with_capacity(n);
        let mut batch = Vec::with_capacity(n);
        for _ in 0..n {
            let mut u = self.propose(&observations, &liars);
            if let Some(start) = self.initial.get(self.state.ledger.next_index as usize) {
                u = start.clone();
            }
            liars.push(u.clone());
            batch.push(self.state.ledger.candidate(&self.space, u, self.rank()));
        }
        Ok(batch)
    }

    fn tell(&mut self, fitness: &[f64]) -> Result<(), OptimizerError> {
        let rank = self.rank();
        self.state.ledger.tell(fitness, rank).map(|_| ())
    }

    fn best(&self) -> Option<Scored> {
        self.state.ledger.best.clone()
    }

    fn is_finished(&self) -> bool {
        self.state.ledger.finished(self.config.evaluations)
    }

    fn save_state(&self) -> Result<serde_json::Value, OptimizerError> {
        save_state(&self.state)
    }

    fn load_state(&mut self, state: serde_json::Value) -> Result<(), OptimizerError> {
        let state: TpeState = load_state(state)?;
        if state
            .ledger
            .observations
            .iter()
            .any(|o| o.u.len() != self.space.params.len())
        {
            return Err(OptimizerError::State(
                "the saved points have another number of parameters".into(),
            ));
        }
        self.state = state;
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::SeedableRng;

    #[test]
    fn optunas_gamma_and_weights() {
        assert_eq!((gamma(1), gamma(10), gamma(11), gamma(300)), (1, 1, 2, 25));
        assert_eq!(weights(3), vec![1.0; 3]);
        let w = weights(30);
        assert_eq!(w.len(), 30);
        assert!((w[0] - 1.0 / 30.0).abs() < 1e-12 && w[4] == 1.0 && w[29] == 1.0);
        assert!(w.windows(2).all(|p| p[0] <= p[1]));
    }

    #[test]
    fn the_mixture_is_a_density_on_the_unit_interval() {
        let m = Mixture::new(&[0.1, 0.15, 0.8], &[1.0, 1.0, 1.0], 1.0);
        let n = 20_000;
        let integral: f64 = (0..n)
            .map(|i| m.log_pdf((i as f64 + 0.5) / n as f64).exp())
            .sum::<f64>()
            / n as f64;
        assert!((integral - 1.0).abs() < 1e-3, "{integral}");
        let mut rng = ChaCha8Rng::seed_from_u64(1);
        let near: usize = (0..4000)
            .filter(|_| (m.sample(&mut rng) - 0.125).abs() < 0.1)
            .count();
        assert!(near > 1000, "{near}: the draws follow the points");
        assert!((erf(0.5) - 0.520_499_877_8).abs() < 2e-7);
    }
}
