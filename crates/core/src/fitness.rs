//! How training outcomes become one number the optimizer maximises.

use serde::{Deserialize, Serialize};

use crate::TrainOutcome;

/// A fitness (typetag plugin, `fitness = { type = "..." }`).
#[typetag::serde(tag = "type")]
pub trait Fitness: Send + Sync + std::fmt::Debug {
    /// The fitness of one candidate from its runs (one per evaluation seed).
    fn score(&self, outcomes: &[TrainOutcome]) -> f64;

    /// Whether runs must go on to the epoch cap after reaching the target.
    fn needs_full_curve(&self) -> bool {
        false
    }

    /// The epoch bound that keeps a run from wasting epochs once it can no longer strictly
    /// beat `must_beat`, if this fitness allows exact pruning.
    fn epoch_bound(&self, _must_beat: f64, _max_epochs: u32, _seeds: usize) -> Option<u32> {
        None
    }
}

/// The paper's fitness: 1 / (epochs until the stop rule first holds), averaged over seeds. A
/// run that never reaches it within its epochs gets 1 / (epochs run + 1): so 1 / (max + 1) at
/// the cap — worse than reaching it exactly at the cap, which the original's 1 / max tied with.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct InverseEpochs {}

#[typetag::serde(name = "inverse_epochs")]
impl Fitness for InverseEpochs {
    fn score(&self, outcomes: &[TrainOutcome]) -> f64 {
        if outcomes.is_empty() {
            return f64::NEG_INFINITY;
        }
        let sum: f64 = outcomes
            .iter()
            .map(|o| match o.epochs_to_target {
                Some(e) => 1.0 / f64::from(e),
                None => 1.0 / f64::from(o.pruned_at.unwrap_or(o.max_epochs) + 1),
            })
            .sum();
        sum / outcomes.len() as f64
    }

    /// Exact for one seed: a fitness 1/E is beaten only by reaching the target within E − 1
    /// epochs, so training may stop there; the pruned run scores 1/E, a tie, which never
    /// replaces anything.
    fn epoch_bound(&self, must_beat: f64, max_epochs: u32, seeds: usize) -> Option<u32> {
        if seeds != 1 || !must_beat.is_finite() || must_beat <= 1.0 / f64::from(max_epochs + 1) {
            return None;
        }
        let epochs = (1.0 / must_beat).round() as u32;
        let bound = epochs.saturating_sub(1);
        (bound < max_epochs).then_some(bound)
    }
}

/// The area under the success curve: mean test success over all epochs to the cap, averaged
/// over seeds (needs full curves).
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct MeanSuccess {}

#[typetag::serde(name = "mean_success")]
impl Fitness for MeanSuccess {
    fn score(&self, outcomes: &[TrainOutcome]) -> f64 {
        if outcomes.is_empty() {
            return f64::NEG_INFINITY;
        }
        let per_run = outcomes.iter().map(|o| {
            let n = o.max_epochs.max(1) as f64;
            o.records.iter().map(|r| r.test_success_rate).sum::<f64>() / n
        });
        per_run.sum::<f64>() / outcomes.len() as f64
    }

    fn needs_full_curve(&self) -> bool {
        true
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn outcome(target: Option<u32>, pruned: Option<u32>) -> TrainOutcome {
        TrainOutcome {
            epochs_to_target: target,
            pruned_at: pruned,
            max_epochs: 50,
            ..Default::default()
        }
    }

    #[test]
    fn never_reached_is_worse_than_reached_at_the_cap() {
        let f = InverseEpochs {};
        let at_cap = f.score(&[outcome(Some(50), None)]);
        let never = f.score(&[outcome(None, None)]);
        assert_eq!(never, 1.0 / 51.0);
        assert!(never < at_cap);
        assert_eq!(
            f.score(&[outcome(Some(4), None), outcome(Some(2), None)]),
            0.375
        );
    }

    #[test]
    fn pruned_run_ties_the_bar_it_had_to_beat() {
        let f = InverseEpochs {};
        let must_beat = 1.0 / 12.0;
        let bound = f.epoch_bound(must_beat, 50, 1).unwrap();
        assert_eq!(bound, 11);
        assert_eq!(f.score(&[outcome(None, Some(bound))]), must_beat);
        assert_eq!(f.epoch_bound(1.0 / 51.0, 50, 1), None);
        assert_eq!(f.epoch_bound(must_beat, 50, 2), None);
        assert_eq!(f.epoch_bound(f64::NEG_INFINITY, 50, 1), None);
    }
}
