//! CMA-ES (Hansen's (μ/μ_w, λ) with cumulative step-size adaptation, rank-one and rank-μ
//! updates) on the space's unit cube ([`crate::unit_cube`]): a batch is one generation of λ
//! = 4 + ⌊3 ln d⌋ points from the mean 0.5, step 0.3. A point outside the cube is drawn again
//! (up to 20 times, then clipped). It restarts with twice the population (IPOP) from a random
//! mean when it stalls: the step below a tenth of the grid's resolution, the best fitness of
//! 10 + ⌈30 d / λ⌉ generations flat, or the covariance's condition above 1e14. Maximises the
//! fitness; failed points rank last.
//!
//! Pruning is opt-in (`prune = true`): a candidate is then bounded by the k-th best told
//! (`keep`), which keeps the study's top k exact, but every candidate pruned is told its bar —
//! a tie — so the generation's ranking, all CMA-ES learns from, is lost for them. Unlike the
//! GA's and TPE's, this pruning changes what CMA-ES asks next.

use gadrl_core::{
    Candidate, ConfigError, Optimizer, OptimizerConfig, OptimizerContext, OptimizerError, Scored,
    SearchSpace,
};
use nalgebra::{DMatrix, DVector};
use rand::Rng;
use rand_chacha::ChaCha8Rng;
use serde::{Deserialize, Serialize};

use crate::common::{check_evaluations, initial_points, load_state, save_state, seeded_rng};
use crate::tpe::standard_normal;
use crate::unit_cube::Ledger;

/// `optimizer = { type = "cmaes", evaluations = 330 }`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct CmaesConfig {
    /// Candidates in all (330: the default GA's budget).
    pub evaluations: usize,
    /// λ, the points of a generation (a batch); none: 4 + ⌊3 ln d⌋.
    pub population: Option<usize>,
    /// The first step size, in the unit cube.
    pub sigma0: f64,
    /// Restart when stalled, doubling λ each time.
    pub restarts: bool,
    /// Bound each candidate by the k-th best told (see the module docs); off by default.
    pub prune: bool,
}

impl Default for CmaesConfig {
    fn default() -> Self {
        Self {
            evaluations: 330,
            population: None,
            sigma0: 0.3,
            restarts: true,
            prune: false,
        }
    }
}

#[typetag::serde(name = "cmaes")]
impl OptimizerConfig for CmaesConfig {
    fn build(&self, context: &OptimizerContext) -> Result<Box<dyn Optimizer>, OptimizerError> {
        self.validate()?;
        let d = context.space.params.len();
        let lambda = self
            .population
            .unwrap_or(4 + (3.0 * (d.max(1) as f64).ln()).floor() as usize);
        let rng = seeded_rng(context.seed, "cmaes");
        let run = Run::new(d, lambda, self.sigma0, vec![0.5; d]);
        Ok(Box::new(Cmaes {
            config: self.clone(),
            space: context.space.clone(),
            keep: context.keep.max(1),
            initial: initial_points(
                &context.space,
                &context.initial,
                self.evaluations,
                "the evaluations",
            )?,
            state: CmaesState {
                rng,
                ledger: Ledger::default(),
                run,
                drawn: Vec::new(),
                restarts: 0,
            },
        }))
    }

    fn validate(&self) -> Result<(), ConfigError> {
        check_evaluations(self.evaluations)?;
        if let Some(p) = self.population {
            if p < 2 {
                return Err(ConfigError::new("population", "must be at least 2"));
            }
            ConfigError::count("population", p as u64, crate::MAX_BATCH)?;
        }
        ConfigError::within("sigma0", self.sigma0, 1e-6, 1.0)
    }

    fn max_candidates(&self, _space: &SearchSpace) -> Option<u64> {
        Some(self.evaluations as u64)
    }
}

/// One CMA-ES run (between restarts). Matrices row-major.
#[derive(Debug, Clone, Serialize, Deserialize)]
struct Run {
    lambda: usize,
    mean: Vec<f64>,
    sigma: f64,
    cov: Vec<f64>,
    p_sigma: Vec<f64>,
    p_c: Vec<f64>,
    generation: u64,
    /// The best fitness of each generation, for the stall rule.
    history: Vec<f64>,
}

impl Run {
    fn new(d: usize, lambda: usize, sigma: f64, mean: Vec<f64>) -> Self {
        let mut cov = vec![0.0; d * d];
        for i in 0..d {
            cov[i * d + i] = 1.0;
        }
        Self {
            lambda,
            mean,
            sigma,
            cov,
            p_sigma: vec![0.0; d],
            p_c: vec![0.0; d],
            generation: 0,
            history: Vec::new(),
        }
    }
}

#[derive(Debug, Clone, Serialize, Deserialize)]
struct CmaesState {
    rng: ChaCha8Rng,
    ledger: Ledger,
    run: Run,
    /// The pending batch's draws before any clipping (what the update uses).
    drawn: Vec<Vec<f64>>,
    restarts: u32,
}

/// The CMA-ES optimizer (see the module docs).
#[derive(Debug)]
pub struct Cmaes {
    config: CmaesConfig,
    space: SearchSpace,
    keep: usize,
    /// Asked first as a batch of their own; the first mean is the best of them
    /// ([`OptimizerContext::initial`]).
    initial: Vec<Vec<f64>>,
    state: CmaesState,
}

/// The strategy's constants for dimension `d` and population `lambda`.
struct Constants {
    mu: usize,
    weights: Vec<f64>,
    mu_eff: f64,
    c_sigma: f64,
    d_sigma: f64,
    c_c: f64,
    c_1: f64,
    c_mu: f64,
    chi_n: f64,
}

impl Constants {
    fn new(d: usize, lambda: usize) -> Self {
        let n = d as f64;
        let mu = (lambda / 2).max(1);
        let raw: Vec<f64> = (1..=mu)
            .map(|i| ((mu as f64) + 0.5).ln() - (i as f64).ln())
            .collect();
        let sum: f64 = raw.iter().sum();
        let weights: Vec<f64> = raw.iter().map(|w| w / sum).collect();
        let mu_eff = 1.0 / weights.iter().map(|w| w * w).sum::<f64>();
        let c_sigma = (mu_eff + 2.0) / (n + mu_eff + 5.0);
        let d_sigma = 1.0 + 2.0 * (((mu_eff - 1.0) / (n + 1.0)).sqrt() - 1.0).max(0.0) + c_sigma;
        let c_c = (4.0 + mu_eff / n) / (n + 4.0 + 2.0 * mu_eff / n);
        let c_1 = 2.0 / ((n + 1.3).powi(2) + mu_eff);
        let c_mu =
            (1.0 - c_1).min(2.0 * (mu_eff - 2.0 + 1.0 / mu_eff) / ((n + 2.0).powi(2) + mu_eff));
        let chi_n = n.sqrt() * (1.0 - 1.0 / (4.0 * n) + 1.0 / (21.0 * n * n));
        Self {
            mu,
            weights,
            mu_eff,
            c_sigma,
            d_sigma,
            c_c,
            c_1,
            c_mu,
            chi_n,
        }
    }
}

impl Cmaes {
    fn dim(&self) -> usize {
        self.space.params.len()
    }

    /// B·diag(√eigenvalues) of the run's covariance, and its condition number.
    fn factor(&self) -> (DMatrix<f64>, DVector<f64>, f64) {
        let d = self.dim();
        let c = DMatrix::from_row_slice(d, d, &self.state.run.cov);
        let eig = c.symmetric_eigen();
        let values = eig.eigenvalues.map(|v| v.max(1e-20));
        let cond = values.max() / values.min();
        (eig.eigenvectors, values, cond)
    }

    /// Updates the run from the told generation `drawn` (unclipped) with `fitness`.
    fn update(&mut self, drawn: &[Vec<f64>], fitness: &[f64]) {
        let d = self.dim();
        let run = &self.state.run;
        if drawn.len() < run.lambda || d == 0 {
            // A generation cut short by the budget: the last, nothing to learn for.
            return;
        }
        let k = Constants::new(d, run.lambda);
        let mut order: Vec<usize> = (0..drawn.len()).collect();
        order.sort_by(|&a, &b| fitness[b].total_cmp(&fitness[a]).then(a.cmp(&b)));
        let (b, values, _) = self.factor();
        let run = &mut self.state.run;
        let old = DVector::from_vec(run.mean.clone());
        let ys: Vec<DVector<f64>> = order[..k.mu]
            .iter()
            .map(|&i| (DVector::from_vec(drawn[i].clone()) - &old) / run.sigma)
            .collect();
        let mut y_w = DVector::zeros(d);
        for (w, y) in k.weights.iter().zip(&ys) {
            y_w += y * *w;
        }
        let mean = &old + &y_w * run.sigma;
        // C^(-1/2) y_w = B D^-1 Bᵀ y_w.
        let inv_sqrt = &b * DMatrix::from_diagonal(&values.map(|v| 1.0 / v.sqrt())) * b.transpose();
        let p_sigma = DVector::from_vec(run.p_sigma.clone()) * (1.0 - k.c_sigma)
            + inv_sqrt * &y_w * (k.c_sigma * (2.0 - k.c_sigma) * k.mu_eff).sqrt();
        let g = (run.generation + 1) as f64;
        let norm = p_sigma.norm() / (1.0 - (1.0 - k.c_sigma).powf(2.0 * g)).sqrt();
        let h_sigma = if norm < (1.4 + 2.0 / (d as f64 + 1.0)) * k.chi_n {
            1.0
        } else {
            0.0
        };
        let p_c = DVector::from_vec(run.p_c.clone()) * (1.0 - k.c_c)
            + &y_w * (h_sigma * (k.c_c * (2.0 - k.c_c) * k.mu_eff).sqrt());
        let mut cov = DMatrix::from_row_slice(d, d, &run.cov)
            * (1.0 - k.c_1 - k.c_mu + (1.0 - h_sigma) * k.c_1 * k.c_c * (2.0 - k.c_c))
            + &p_c * p_c.transpose() * k.c_1;
        for (w, y) in k.weights.iter().zip(&ys) {
            cov += y * y.transpose() * (k.c_mu * w);
        }
        let cov = (&cov + cov.transpose()) * 0.5;
        run.sigma *= ((k.c_sigma / k.d_sigma) * (p_sigma.norm() / k.chi_n - 1.0)).exp();
        run.sigma = run.sigma.min(1e3);
        run.mean = mean.iter().copied().collect();
        run.p_sigma = p_sigma.iter().copied().collect();
        run.p_c = p_c.iter().copied().collect();
        run.cov = cov.transpose().iter().copied().collect();
        run.generation += 1;
        let best = order.first().map_or(f64::NEG_INFINITY, |&i| fitness[i]);
        run.history.push(best);
    }

    /// Whether the run has stalled (see the module docs).
    fn stalled(&self) -> bool {
        let run = &self.state.run;
        let d = self.dim();
        let (_, values, cond) = self.factor();
        let finest = self
            .space
            .params
            .iter()
            .map(|p| 1.0 / ((1u64 << p.bits.min(52)) - 1) as f64)
            .fold(f64::INFINITY, f64::min);
        let spread = run.sigma * values.max().sqrt();
        let window = 10 + (30 * d).div_ceil(run.lambda.max(1));
        let flat = run.history.len() >= window && {
            let last = &run.history[run.history.len() - window..];
            last.iter().all(|&f| f == last[0])
        };
        spread < 0.1 * finest || flat || cond > 1e14
    }
}

impl Optimizer for Cmaes {
    fn ask(&mut self) -> Result<Vec<Candidate>, OptimizerError> {
        if !self.state.ledger.pending.is_empty() {
            return Ok(self.state.ledger.asked());
        }
        if self.config.restarts && self.state.run.generation > 0 && self.stalled() {
            let d = self.dim();
            let mean: Vec<f64> = (0..d).map(|_| self.state.rng.gen::<f64>()).collect();
            let lambda = (self.state.run.lambda * 2).min(crate::MAX_BATCH as usize);
            self.state.run = Run::new(d, lambda, self.config.sigma0, mean);
            self.state.restarts += 1;
        }
        let rank = if self.config.prune { self.keep } else { 0 };
        if (self.state.ledger.next_index as usize) < self.initial.len() {
            // The initial sets first, a batch of their own (no draw: `drawn` stays empty).
            let from = self.state.ledger.next_index as usize;
            let starts = self.initial[from..].to_vec();
            return Ok(starts
                .into_iter()
                .map(|u| self.state.ledger.candidate(&self.space, u, rank))
                .collect());
        }
        let left = self.config.evaluations as u64 - self.state.ledger.next_index;
        let n = left.min(self.state.run.lambda as u64) as usize;
        let (b, values, _) = self.factor();
        let scale = &b * DMatrix::from_diagonal(&values.map(f64::sqrt));
        let d = self.dim();
        let mean = DVector::from_vec(self.state.run.mean.clone());
        let sigma = self.state.run.sigma;
        let mut drawn = Vec::with_capacity(n);
        let mut batch = Vec::with_capacity(n);
        for _ in 0..n {
            let mut x = mean.clone();
            for _ in 0..20 {
                let z = DVector::from_fn(d, |_, _| standard_normal(&mut self.state.rng));
                x = &mean + &scale * z * sigma;
                if x.iter().all(|v| (0.0..=1.0).contains(v)) {
                    break;
                }
            }
            let x: Vec<f64> = x.iter().copied().collect();
            let u: Vec<f64> = x.iter().map(|v| v.clamp(0.0, 1.0)).collect();
            drawn.push(x);
            batch.push(self.state.ledger.candidate(&self.space, u, rank));
        }
        self.state.drawn = drawn;
        Ok(batch)
    }

    fn tell(&mut self, fitness: &[f64]) -> Result<(), OptimizerError> {
        let told = self.state.ledger.tell(fitness, self.keep)?;
        let drawn = std::mem::take(&mut self.state.drawn);
        if drawn.is_empty() {
            // The initial sets' batch: the search starts at the best of them (none finite:
            // the centre stays).
            if let Some(best) = told
                .iter()
                .filter(|o| o.fitness.is_finite())
                .max_by(|a, b| a.fitness.total_cmp(&b.fitness))
            {
                self.state.run.mean = best.u.clone();
            }
            return Ok(());
        }
        self.update(&drawn, fitness);
        Ok(())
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
        let state: CmaesState = load_state(state)?;
        let d = self.dim();
        if state.run.mean.len() != d || state.run.cov.len() != d * d {
            return Err(OptimizerError::State(
                "the saved run has another number of parameters".into(),
            ));
        }
        self.state = state;
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use gadrl_core::ParamSpec;

    #[test]
    fn converges_on_a_quadratic_in_the_cube() {
        let params = (0..6)
            .map(|i| ParamSpec::linear(&format!("x{i}"), 0.0, 1.0, 20, None))
            .collect();
        let space = SearchSpace::new(params);
        let encoding: std::sync::Arc<dyn gadrl_core::Encoding> = std::sync::Arc::new(
            crate::BinaryEncoding::new(space.clone(), crate::Decoding::Binary).unwrap(),
        );
        let config = CmaesConfig {
            evaluations: 1500,
            restarts: false,
            ..CmaesConfig::default()
        };
        let mut opt = config
            .build(&OptimizerContext {
                space,
                encoding,
                seed: 1,
                keep: 1,
                initial: Vec::new(),
            })
            .unwrap();
        while !opt.is_finished() {
            let batch = opt.ask().unwrap();
            let f: Vec<f64> = batch
                .iter()
                .map(|c| {
                    -(0..6)
                        .map(|i| (c.hyperparams.get_f64(&format!("x{i}")).unwrap() - 0.3).powi(2))
                        .sum::<f64>()
                })
                .collect();
            opt.tell(&f).unwrap();
        }
        let best = opt.best().unwrap().fitness;
        assert!(best > -1e-6, "{best}");
    }
}
