//! Stop rules and the epoch loop they drive, shared by the [`crate::Trainer`] and the
//! function objectives that model training.

use serde::{Deserialize, Serialize};

use crate::ConfigError;

/// When a run counts as having reached its target.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(tag = "rule", rename_all = "snake_case", deny_unknown_fields)]
pub enum StopRule {
    /// The first epoch whose test success rate is ≥ `threshold` (the paper: 0.85).
    FirstReach {
        /// Success rate to reach, in [0, 1].
        threshold: f64,
    },
    /// The epoch that completes `n` consecutive epochs with success ≥ `threshold` (the
    /// paper's AuboReach: 1.0 ten times in a row).
    Consecutive {
        /// How many epochs in a row.
        n: u32,
        /// Success rate to hold, in [0, 1].
        threshold: f64,
    },
}

impl Default for StopRule {
    fn default() -> Self {
        StopRule::FirstReach { threshold: 0.85 }
    }
}

impl StopRule {
    /// Whether the rule holds at the last epoch of `success` (test success rates, in order).
    pub fn holds(&self, success: &[f64]) -> bool {
        match *self {
            StopRule::FirstReach { threshold } => success.last().is_some_and(|s| *s >= threshold),
            StopRule::Consecutive { n, threshold } => {
                let n = n as usize;
                success.len() >= n && success[success.len() - n..].iter().all(|s| *s >= threshold)
            }
        }
    }

    /// Checks the rule's fields.
    pub fn validate(&self) -> Result<(), ConfigError> {
        let threshold = match *self {
            StopRule::FirstReach { threshold } => threshold,
            StopRule::Consecutive { n, threshold } => {
                if n == 0 {
                    return Err(ConfigError::new("n", "must be at least 1"));
                }
                threshold
            }
        };
        if !(0.0..=1.0).contains(&threshold) {
            return Err(ConfigError::new(
                "threshold",
                format!("must be a success rate in [0, 1], got {threshold}"),
            ));
        }
        Ok(())
    }
}

impl std::str::FromStr for StopRule {
    type Err = ConfigError;

    /// `first_reach:0.85` or `consecutive:10:1.0` (n, then threshold), checked.
    fn from_str(text: &str) -> Result<Self, ConfigError> {
        let parts: Vec<&str> = text.trim().split(':').collect();
        let number = |s: &str, what: &str| {
            s.trim().parse::<f64>().map_err(|_| {
                ConfigError::new(
                    "stop",
                    format!("{what} must be a number, got `{s}` in `{text}`"),
                )
            })
        };
        let rule = match parts.as_slice() {
            ["first_reach", t] => StopRule::FirstReach {
                threshold: number(t, "the threshold")?,
            },
            ["consecutive", n, t] => StopRule::Consecutive {
                n: n.trim().parse().map_err(|_| {
                    ConfigError::new("stop", format!("n must be a whole number, got `{n}`"))
                })?,
                threshold: number(t, "the threshold")?,
            },
            _ => {
                return Err(ConfigError::new(
                    "stop",
                    format!(
                    "expected `first_reach:THRESHOLD` or `consecutive:N:THRESHOLD`, got `{text}`"
                ),
                ))
            }
        };
        rule.validate().map_err(|e| e.under("stop"))?;
        Ok(rule)
    }
}

impl std::fmt::Display for StopRule {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            StopRule::FirstReach { threshold } => write!(f, "first_reach:{threshold}"),
            StopRule::Consecutive { n, threshold } => write!(f, "consecutive:{n}:{threshold}"),
        }
    }
}

/// One epoch's record: the columns of `progress.csv`. Counts are cumulative.
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
pub struct EpochRecord {
    /// 1-based epoch number.
    pub epoch: u32,
    /// Training environment steps so far.
    pub env_steps: u64,
    /// Training episodes so far.
    pub episodes: u64,
    /// Gradient steps so far.
    pub gradient_steps: u64,
    /// Wall seconds of training and test since the first epoch began (setup excluded).
    pub wall_s: f64,
    /// Of `wall_s`, the seconds spent inside the environments' resets and steps (training
    /// and test episodes); the rest is the agent's (acting, sampling, updates).
    #[serde(default)]
    pub env_s: f64,
    /// Test success rate after this epoch.
    pub test_success_rate: f64,
    /// Mean test episode return after this epoch.
    pub test_mean_return: f64,
    /// Stable-Baselines3's `rollout/success_rate`: the share of successes (`is_success` at
    /// the last step) among the last 100 *training* episodes that ended up to the end of this
    /// epoch's training, across epochs (see [`EpisodeLog`](crate::EpisodeLog)); `None` until
    /// the first training episode ended (and in records that predate it).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub train_success_rate: Option<f64>,
    /// The agent's losses and diagnostics of this epoch's training, by name.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub diagnostics: Vec<(String, f64)>,
}

/// How many epochs a run may take.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct EpochLimits {
    /// The cap.
    pub max_epochs: u32,
    /// Pruning: stop once this many epochs passed without reaching the target.
    pub bound: Option<u32>,
    /// Keep training after the target was reached (final runs: full curves).
    pub run_to_cap: bool,
}

/// What a training run came to.
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
pub struct TrainOutcome {
    /// One record per epoch run.
    pub records: Vec<EpochRecord>,
    /// The epoch at which the stop rule first held, if it did.
    pub epochs_to_target: Option<u32>,
    /// Set when the epoch bound stopped the run: the epochs run.
    pub pruned_at: Option<u32>,
    /// The cap the run had.
    pub max_epochs: u32,
    /// Seconds spent building the envs and the agent, before the first epoch (not part of
    /// any record's `wall_s`).
    #[serde(default)]
    pub setup_s: f64,
}

impl TrainOutcome {
    /// Epochs actually run.
    pub fn epochs_run(&self) -> u32 {
        self.records.len() as u32
    }

    /// The test success rates in order.
    pub fn success_curve(&self) -> Vec<f64> {
        self.records.iter().map(|r| r.test_success_rate).collect()
    }

    /// The mean test returns in order.
    pub fn return_curve(&self) -> Vec<f64> {
        self.records.iter().map(|r| r.test_mean_return).collect()
    }
}

/// Runs epochs 1, 2, … through `epoch` until the stop rule holds (or, with `run_to_cap`, to
/// the cap), the cap is hit, or `bound` epochs passed without the target (pruned).
pub fn run_epochs<E>(
    limits: EpochLimits,
    stop: &StopRule,
    mut epoch: impl FnMut(u32) -> Result<EpochRecord, E>,
) -> Result<TrainOutcome, E> {
    let mut outcome = TrainOutcome {
        max_epochs: limits.max_epochs,
        ..TrainOutcome::default()
    };
    let mut success = Vec::new();
    for e in 1..=limits.max_epochs {
        if outcome.epochs_to_target.is_none() && limits.bound.is_some_and(|b| e > b) {
            outcome.pruned_at = Some(e - 1);
            break;
        }
        let record = epoch(e)?;
        success.push(record.test_success_rate);
        outcome.records.push(record);
        if outcome.epochs_to_target.is_none() && stop.holds(&success) {
            outcome.epochs_to_target = Some(e);
            if !limits.run_to_cap {
                break;
            }
        }
    }
    Ok(outcome)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn run(curve: &[f64], limits: EpochLimits, stop: StopRule) -> TrainOutcome {
        run_epochs::<()>(limits, &stop, |e| {
            Ok(EpochRecord {
                epoch: e,
                test_success_rate: curve[(e - 1) as usize],
                ..Default::default()
            })
        })
        .unwrap()
    }

    const CURVE: [f64; 8] = [0.0, 0.5, 0.9, 0.7, 1.0, 1.0, 1.0, 0.2];

    fn limits(bound: Option<u32>, run_to_cap: bool) -> EpochLimits {
        EpochLimits {
            max_epochs: 8,
            bound,
            run_to_cap,
        }
    }

    #[test]
    fn first_reach_stops_at_first_epoch_over_threshold() {
        let o = run(&CURVE, limits(None, false), StopRule::default());
        assert_eq!(o.epochs_to_target, Some(3));
        assert_eq!(o.epochs_run(), 3);
    }

    #[test]
    fn run_to_cap_keeps_the_first_target_epoch() {
        let o = run(&CURVE, limits(None, true), StopRule::default());
        assert_eq!(o.epochs_to_target, Some(3));
        assert_eq!(o.epochs_run(), 8);
    }

    #[test]
    fn consecutive_needs_n_in_a_row() {
        let stop = StopRule::Consecutive {
            n: 3,
            threshold: 1.0,
        };
        assert_eq!(
            run(&CURVE, limits(None, false), stop).epochs_to_target,
            Some(7)
        );
        let stop = StopRule::Consecutive {
            n: 4,
            threshold: 1.0,
        };
        let o = run(&CURVE, limits(None, false), stop);
        assert_eq!((o.epochs_to_target, o.epochs_run()), (None, 8));
    }

    #[test]
    fn bound_prunes_only_before_the_target() {
        let o = run(&CURVE, limits(Some(2), false), StopRule::default());
        assert_eq!(
            (o.pruned_at, o.epochs_run(), o.epochs_to_target),
            (Some(2), 2, None)
        );
        let o = run(&CURVE, limits(Some(3), false), StopRule::default());
        assert_eq!((o.pruned_at, o.epochs_to_target), (None, Some(3)));
        let o = run(&CURVE, limits(Some(0), false), StopRule::default());
        assert_eq!((o.pruned_at, o.epochs_run()), (Some(0), 0));
    }

    #[test]
    fn rules_parse_from_the_command_line_form() {
        assert_eq!(
            "first_reach:0.85".parse::<StopRule>().unwrap(),
            StopRule::FirstReach { threshold: 0.85 }
        );
        let rule: StopRule = "consecutive:10:1.0".parse().unwrap();
        assert_eq!(
            rule,
            StopRule::Consecutive {
                n: 10,
                threshold: 1.0
            }
        );
        assert_eq!(rule.to_string().parse::<StopRule>().unwrap(), rule);
        for bad in [
            "",
            "first_reach",
            "first_reach:x",
            "first_reach:1.5",
            "consecutive:0:1.0",
            "consecutive:2.5:1.0",
            "consecutive:3",
            "last:0.5",
        ] {
            assert!(bad.parse::<StopRule>().is_err(), "{bad:?} parsed");
        }
    }

    #[test]
    fn thresholds_outside_unit_interval_are_rejected() {
        assert!(StopRule::FirstReach { threshold: 1.5 }.validate().is_err());
        assert!(StopRule::Consecutive {
            n: 0,
            threshold: 0.5
        }
        .validate()
        .is_err());
        assert!(StopRule::default().validate().is_ok());
    }
}
