//! `sphere`: the distance of the decoded point to a target, for testing optimizers.

use gadrl_core::{
    ConfigError, Hyperparams, Objective, ObjectiveConfig, ObjectiveContext, ObjectiveError,
    Outcome, SearchSpace,
};
use serde::{Deserialize, Serialize};

/// `[objective] type = "sphere"`: fitness = −(Euclidean distance to `target`) over the target's
/// keys, so the optimum is 0.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct SphereConfig {
    /// The optimum: key → value (default: the baselines defaults of the paper's six).
    pub target: Hyperparams,
}

/// The DDPG+HER defaults of the six paper hyperparameters.
fn baselines_point() -> Hyperparams {
    [
        ("polyak", 0.95),
        ("gamma", 0.98),
        ("critic_lr", 0.001),
        ("actor_lr", 0.001),
        ("random_eps", 0.3),
        ("noise_eps", 0.2),
    ]
    .into_iter()
    .collect()
}

impl Default for SphereConfig {
    fn default() -> Self {
        Self {
            target: baselines_point(),
        }
    }
}

/// The built sphere objective.
#[derive(Debug, Clone)]
pub struct Sphere {
    target: Vec<(String, f64)>,
}

impl Sphere {
    /// The objective of `config`.
    pub fn from_config(config: &SphereConfig) -> Result<Self, ConfigError> {
        Ok(Self {
            target: numeric_target(&config.target)?,
        })
    }

    /// Distance of `hyperparams` to the target over the target's keys.
    pub fn distance(&self, hyperparams: &Hyperparams) -> Result<f64, ObjectiveError> {
        let mut sum = 0.0;
        for (key, t) in &self.target {
            let v = hyperparams.get_f64(key).ok_or_else(|| {
                ObjectiveError::candidate(format!("no numeric value for `{key}`"))
            })?;
            sum += (v - t) * (v - t);
        }
        Ok(sum.sqrt())
    }
}

impl Objective for Sphere {
    fn evaluate(
        &self,
        hyperparams: &Hyperparams,
        _seed: u64,
        _epoch_bound: Option<u32>,
    ) -> Result<Outcome, ObjectiveError> {
        Ok(Outcome::Value(-self.distance(hyperparams)?))
    }
}

fn numeric_target(target: &Hyperparams) -> Result<Vec<(String, f64)>, ConfigError> {
    target
        .iter()
        .map(|(k, v)| {
            v.as_f64()
                .map(|f| (k.to_string(), f))
                .ok_or_else(|| ConfigError::new(format!("target.{k}"), "must be a number"))
        })
        .collect()
}

#[typetag::serde(name = "sphere")]
impl ObjectiveConfig for SphereConfig {
    fn build(&self, _context: &ObjectiveContext) -> Result<Box<dyn Objective>, ConfigError> {
        Ok(Box::new(Sphere::from_config(self)?))
    }

    fn validate(&self, space: &SearchSpace) -> Result<(), ConfigError> {
        numeric_target(&self.target)?;
        let keys = space
            .keys()
            .into_iter()
            .chain(space.fixed.iter().map(|(k, _)| k));
        for key in keys {
            if self.target.get(key).is_none() {
                return Err(ConfigError::new(
                    "target",
                    format!("has no value for the searched key `{key}`"),
                ));
            }
        }
        Ok(())
    }
}
