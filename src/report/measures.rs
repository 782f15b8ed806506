//! The paper's four measures of one final run, recomputed from its `progress.csv` rows and
//! the task's stop rule.

use gadrl_core::{ProgressRow, StopRule};

/// A run's measures at the first epoch its task's stop rule held.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct AtTarget {
    /// The epoch (1-based).
    pub epochs: u32,
    /// Training episodes up to and including it.
    pub episodes: u64,
    /// Training env steps up to and including it.
    pub env_steps: u64,
    /// Training and test seconds up to and including it (setup excluded).
    pub wall_s: f64,
}

/// One of the paper's four measures.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Measure {
    /// Training episodes to the target.
    Episodes,
    /// Training and test seconds to the target.
    WallS,
    /// Training env steps to the target.
    EnvSteps,
    /// Epochs to the target.
    Epochs,
}

impl Measure {
    /// The four, in the paper's order.
    pub const ALL: [Measure; 4] = [
        Measure::Episodes,
        Measure::WallS,
        Measure::EnvSteps,
        Measure::Epochs,
    ];

    /// The measure's value at the target.
    pub fn of(self, t: &AtTarget) -> f64 {
        match self {
            Measure::Episodes => t.episodes as f64,
            Measure::WallS => t.wall_s,
            Measure::EnvSteps => t.env_steps as f64,
            Measure::Epochs => f64::from(t.epochs),
        }
    }

    /// Its short name: the stem of its CSV file.
    pub fn key(self) -> &'static str {
        match self {
            Measure::Episodes => "episodes",
            Measure::WallS => "wall_s",
            Measure::EnvSteps => "env_steps",
            Measure::Epochs => "epochs",
        }
    }

    /// Its table title.
    pub fn title(self) -> &'static str {
        match self {
            Measure::Episodes => "Training episodes to the target",
            Measure::WallS => "Running time to the target (s)",
            Measure::EnvSteps => "Training env steps to the target",
            Measure::Epochs => "Epochs to the target",
        }
    }

    /// Whether its values are counts (printed as integers).
    pub fn is_count(self) -> bool {
        matches!(self, Measure::Episodes | Measure::EnvSteps)
    }
}

/// The measures at the first row where `stop` holds over the success rates so far, or
/// `None` if it never does. Rows are taken in file order.
pub fn at_target(rows: &[ProgressRow], stop: &StopRule) -> Option<AtTarget> {
    let mut success = Vec::with_capacity(rows.len());
    for r in rows {
        success.push(r.test_success_rate);
        if stop.holds(&success) {
            return Some(AtTarget {
                epochs: r.epoch,
                episodes: r.episodes,
                env_steps: r.env_steps,
                wall_s: r.wall_s,
            });
        }
    }
    None
}

#[cfg(test)]
mod tests {
    use super::*;

    fn row(epoch: u32, s: f64) -> ProgressRow {
        ProgressRow {
            epoch,
            env_steps: u64::from(epoch) * 100,
            episodes: u64::from(epoch) * 2,
            gradient_steps: 0,
            wall_s: f64::from(epoch) * 1.5,
            env_s: 0.0,
            test_success_rate: s,
            test_mean_return: 0.0,
        }
    }

    #[test]
    fn the_first_epoch_meeting_the_rule_gives_every_measure() {
        let rows: Vec<_> = [0.1, 0.9, 1.0, 1.0, 0.2]
            .iter()
            .enumerate()
            .map(|(i, s)| row(i as u32 + 1, *s))
            .collect();
        let t = at_target(&rows, &StopRule::default()).unwrap();
        assert_eq!(
            (t.epochs, t.episodes, t.env_steps, t.wall_s),
            (2, 4, 200, 3.0)
        );
        let two = StopRule::Consecutive {
            n: 2,
            threshold: 1.0,
        };
        assert_eq!(at_target(&rows, &two).map(|t| t.epochs), Some(4));
        let three = StopRule::Consecutive {
            n: 3,
            threshold: 1.0,
        };
        assert_eq!(at_target(&rows, &three), None);
        assert_eq!(Measure::Epochs.of(&t), 2.0);
    }
}
