//! `synthetic_epochs`: a deterministic model of "epochs until test success ≥ 0.85" as a
//! function of the hyperparameters, so tuning (and pruning, and resume) can be exercised in
//! milliseconds before any RL exists.

use std::sync::Arc;
use std::time::{Duration, Instant};

use gadrl_core::seeds::derive_seed;
use gadrl_core::{
    run_epochs, ConfigError, Encoding, EpochLimits, EpochRecord, Hyperparams, InverseEpochs,
    Objective, ObjectiveConfig, ObjectiveContext, ObjectiveError, OptimizerConfig,
    OptimizerContext, OptimizerError, Outcome, SearchSpace, StopRule, TuneSettings, Tuner,
};
use serde::{Deserialize, Serialize};

/// One modelled hyperparameter: its best value and how fast epochs grow away from it.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SyntheticParam {
    /// Key path.
    pub key: String,
    /// The value that trains fastest.
    pub optimum: f64,
    /// Distance (in log10 units when `log`) that costs `epochs_per_unit` epochs.
    pub width: f64,
    /// Measure distance in log10 (learning rates).
    #[serde(default)]
    pub log: bool,
}

/// `[objective] type = "synthetic_epochs"`. The modelled run needs
/// E = base_epochs + epochs_per_unit · Σ((x − optimum)/width)² + noise · u epochs (u in
/// [−1, 1) drawn from the seed and the point), rounded, at least 1. Its test success climbs
/// linearly to 0.85 at epoch E and on towards 1 after; it honours the stop rule, the epoch cap
/// and the epoch bound exactly as the trainer does.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct SyntheticEpochsConfig {
    /// The modelled parameters (default: the paper's six).
    pub params: Vec<SyntheticParam>,
    /// Epochs at the optimum.
    pub base_epochs: f64,
    /// Epochs added per unit of squared normalised distance.
    pub epochs_per_unit: f64,
    /// Amplitude of the seeded jitter, in epochs.
    pub noise: f64,
    /// Wall milliseconds each modelled epoch sleeps (to test kills and progress bars).
    pub epoch_ms: u64,
    /// A point modelled to need more epochs than this fails, as a diverging run does (to
    /// test what failed evaluations do); none by default.
    pub fail_above: Option<f64>,
}

impl Default for SyntheticEpochsConfig {
    fn default() -> Self {
        let p = |key: &str, optimum, width, log| SyntheticParam {
            key: key.into(),
            optimum,
            width,
            log,
        };
        Self {
            params: vec![
                p("polyak", 0.9, 0.3, false),
                p("gamma", 0.95, 0.3, false),
                p("critic_lr", 0.001, 1.5, true),
                p("actor_lr", 0.001, 1.5, true),
                p("random_eps", 0.2, 0.5, false),
                p("noise_eps", 0.3, 0.5, false),
            ],
            base_epochs: 5.0,
            epochs_per_unit: 4.0,
            noise: 1.0,
            epoch_ms: 0,
            fail_above: None,
        }
    }
}

/// The built model.
#[derive(Debug, Clone)]
pub struct SyntheticEpochs {
    config: SyntheticEpochsConfig,
    context: ObjectiveContext,
}

const EPISODES_PER_EPOCH: u64 = 20;
const T: u64 = 50;

impl SyntheticEpochs {
    /// The model of `config` without its seeded jitter (`noise` 0): a set's expected epochs,
    /// to judge what a tune chose.
    pub fn noise_free(config: &SyntheticEpochsConfig, context: &ObjectiveContext) -> Self {
        Self {
            config: SyntheticEpochsConfig {
                noise: 0.0,
                ..config.clone()
            },
            context: *context,
        }
    }

    /// The epochs the modelled run needs to reach success 0.85 with `seed`.
    pub fn epochs_needed(&self, hp: &Hyperparams, seed: u64) -> Result<u32, ObjectiveError> {
        let mut d2 = 0.0;
        for p in &self.config.params {
            let Some(x) = hp.get_f64(&p.key) else {
                continue;
            };
            let dist = if p.log {
                x.max(1e-12).log10() - p.optimum.log10()
            } else {
                x - p.optimum
            };
            d2 += (dist / p.width).powi(2);
        }
        let u = (derive_seed(seed, &hp.to_string(), 0) >> 11) as f64 / (1u64 << 53) as f64;
        let e = self.config.base_epochs
            + self.config.epochs_per_unit * d2
            + self.config.noise * (2.0 * u - 1.0);
        if !e.is_finite() {
            return Err(ObjectiveError::candidate(
                "the modelled epochs are not finite",
            ));
        }
        Ok(e.round().clamp(1.0, 1e6) as u32)
    }

    fn success(needed: u32, epoch: u32) -> f64 {
        let (e, n) = (f64::from(epoch), f64::from(needed));
        if epoch <= needed {
            0.85 * e / n
        } else {
            0.85 + 0.15 * (1.0 - (-(e - n) / 3.0).exp())
        }
    }
}

impl Objective for SyntheticEpochs {
    fn evaluate(
        &self,
        hyperparams: &Hyperparams,
        seed: u64,
        epoch_bound: Option<u32>,
    ) -> Result<Outcome, ObjectiveError> {
        let needed = self.epochs_needed(hyperparams, seed)?;
        if let Some(limit) = self.config.fail_above.filter(|&l| f64::from(needed) > l) {
            return Err(ObjectiveError::candidate(format!(
                "diverged (modelled: {needed} epochs needed, above fail_above = {limit})"
            )));
        }
        let start = Instant::now();
        let limits = EpochLimits {
            max_epochs: self.context.max_epochs,
            bound: epoch_bound,
            run_to_cap: self.context.run_to_cap,
        };
        let outcome = run_epochs::<ObjectiveError>(limits, &self.context.stop, |epoch| {
            if self.config.epoch_ms > 0 {
                std::thread::sleep(Duration::from_millis(self.config.epoch_ms));
            }
            let s = Self::success(needed, epoch);
            let episodes = u64::from(epoch) * EPISODES_PER_EPOCH;
            Ok(EpochRecord {
                epoch,
                env_steps: episodes * T,
                episodes,
                gradient_steps: u64::from(epoch) * 400,
                wall_s: start.elapsed().as_secs_f64(),
                test_success_rate: s,
                test_mean_return: -(T as f64) * (1.0 - s),
                ..EpochRecord::default()
            })
        })?;
        Ok(Outcome::Train(outcome))
    }
}

#[typetag::serde(name = "synthetic_epochs")]
impl ObjectiveConfig for SyntheticEpochsConfig {
    fn build(&self, context: &ObjectiveContext) -> Result<Box<dyn Objective>, ConfigError> {
        Ok(Box::new(SyntheticEpochs {
            config: self.clone(),
            context: *context,
        }))
    }

    fn validate(&self, space: &SearchSpace) -> Result<(), ConfigError> {
        for (i, p) in self.params.iter().enumerate() {
            if !(p.width > 0.0 && p.width.is_finite()) {
                return Err(ConfigError::new(
                    format!("params[{i}].width"),
                    format!("must be > 0, got {}", p.width),
                ));
            }
            if p.log && p.optimum <= 0.0 {
                return Err(ConfigError::new(
                    format!("params[{i}].optimum"),
                    "must be > 0 for a log parameter",
                ));
            }
        }
        for (name, v) in [
            ("base_epochs", self.base_epochs),
            ("epochs_per_unit", self.epochs_per_unit),
            ("noise", self.noise),
        ] {
            if !(v >= 0.0 && v.is_finite()) {
                return Err(ConfigError::new(name, format!("must be ≥ 0, got {v}")));
            }
        }
        if let Some(v) = self.fail_above.filter(|v| !(*v >= 0.0 && v.is_finite())) {
            return Err(ConfigError::new(
                "fail_above",
                format!("must be ≥ 0, got {v}"),
            ));
        }
        for key in space.keys() {
            if !self.params.iter().any(|p| p.key == key) {
                return Err(ConfigError::new(
                    "params",
                    format!("does not model the searched key `{key}`"),
                ));
            }
        }
        Ok(())
    }
}

/// A whole tune of `optimizer` on the default synthetic model over the paper's six
/// hyperparameters (binary decoding, epoch cap 50, one seed per evaluation, no pruning bound
/// beyond the optimizer's own): 330 evaluations in milliseconds, for tests and for simulating
/// schemes and executors (`gadrl_core::SimulatedExecutor`).
pub fn synthetic_tuner(
    optimizer: &dyn OptimizerConfig,
    seed: u64,
) -> Result<Tuner, OptimizerError> {
    let space = crate::paper6();
    let encoding: Arc<dyn Encoding> = Arc::new(crate::BinaryEncoding::new(
        space.clone(),
        crate::Decoding::Binary,
    )?);
    let optimizer = optimizer.build(&OptimizerContext {
        space,
        encoding,
        seed,
        keep: 1,
        initial: Vec::new(),
    })?;
    let max_epochs = 50;
    let objective = SyntheticEpochsConfig::default().build(&ObjectiveContext {
        max_epochs,
        stop: StopRule::default(),
        run_to_cap: false,
    })?;
    let settings = TuneSettings::in_code(seed, max_epochs);
    Ok(Tuner::new(
        settings,
        optimizer,
        objective,
        Box::new(InverseEpochs {}),
        None,
    ))
}
