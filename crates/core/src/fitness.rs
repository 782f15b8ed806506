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

/// The paper's fitness above the target, graded below it: a run that reaches the target
/// scores 1 / (epochs to it), exactly as [`InverseEpochs`], so the order among reaching
/// candidates is the paper's; a run that never reaches it scores its best test success ÷
/// (cap + 1), below every reaching run (whose least is 1 / cap) and ordered by how close it
/// came. Where few candidates reach the target, the paper's fitness ties every other one at
/// 1 / (cap + 1), so a GA ranks ties, TPE has nothing to split and CMA-ES no direction; this
/// one still has an order to climb.
///
/// Below the target it reads the *best* epoch's success, not the last epochs': it can only
/// rise as a run trains, a late dip does not undo what a set showed it can do, and it needs
/// no window to choose. A candidate's fitness is the mean over its seeds' runs, as the
/// paper's: a set that reached the target on every seed is above one that reached it on
/// none, mixed sets lie between.
///
/// Pruning stays exact. A run pruned at the bar of a reaching candidate (1 / E) stops at
/// E − 1 epochs and scores 1 / E, a tie that never replaces, as under [`InverseEpochs`]; a
/// bar of a candidate that never reached it (at most 1 / (cap + 1)) can be beaten by any run
/// whose success still rises, at any epoch up to the cap, so no run is stopped early then.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct GradedEpochs {}

impl GradedEpochs {
    /// One run's score.
    pub fn run_score(outcome: &TrainOutcome) -> f64 {
        match (outcome.epochs_to_target, outcome.pruned_at) {
            (Some(e), _) => 1.0 / f64::from(e.max(1)),
            (None, Some(p)) => 1.0 / f64::from(p + 1),
            (None, None) => {
                let best = outcome
                    .records
                    .iter()
                    .map(|r| r.test_success_rate)
                    .filter(|s| s.is_finite())
                    .fold(0.0_f64, f64::max)
                    .clamp(0.0, 1.0);
                best / f64::from(outcome.max_epochs.max(1) + 1)
            }
        }
    }
}

#[typetag::serde(name = "graded_epochs")]
impl Fitness for GradedEpochs {
    fn score(&self, outcomes: &[TrainOutcome]) -> f64 {
        if outcomes.is_empty() {
            return f64::NEG_INFINITY;
        }
        outcomes.iter().map(Self::run_score).sum::<f64>() / outcomes.len() as f64
    }

    /// [`InverseEpochs`]'s bound where the bar is a reaching run's; none below the target.
    fn epoch_bound(&self, must_beat: f64, max_epochs: u32, seeds: usize) -> Option<u32> {
        InverseEpochs {}.epoch_bound(must_beat, max_epochs, seeds)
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

    fn run(target: Option<u32>, best: f64) -> TrainOutcome {
        TrainOutcome {
            records: [0.1 * best, best, 0.5 * best]
                .iter()
                .map(|&s| crate::EpochRecord {
                    test_success_rate: s,
                    ..Default::default()
                })
                .collect(),
            ..outcome(target, None)
        }
    }

    #[test]
    fn graded_puts_every_reaching_run_above_every_other_in_the_papers_order() {
        let (graded, paper) = (GradedEpochs {}, InverseEpochs {});
        // Reaching runs score as the paper's, whatever their success curves.
        for e in [1, 2, 7, 49, 50] {
            let r = [run(Some(e), 0.3)];
            assert_eq!(graded.score(&r), paper.score(&r), "epoch {e}");
        }
        // The least reaching run (at the cap) above the closest run that never reached.
        let at_cap = graded.score(&[run(Some(50), 0.9)]);
        let best_never = graded.score(&[run(None, 1.0)]);
        assert!(best_never < at_cap, "{best_never} vs {at_cap}");
        assert_eq!(best_never, 1.0 / 51.0);
        // Below the target: closer (a higher best success) scores higher, never above 0.
        let never: Vec<f64> = [0.0, 0.2, 0.5, 0.84]
            .iter()
            .map(|&b| graded.score(&[run(None, b)]))
            .collect();
        assert!(never.windows(2).all(|w| w[0] < w[1]), "{never:?}");
        assert_eq!(never[0], 0.0);
        // Over seeds, the mean: two reaching seeds above one reaching and one not, above none.
        let both = graded.score(&[run(Some(20), 0.9), run(Some(30), 0.9)]);
        let one = graded.score(&[run(Some(20), 0.9), run(None, 0.8)]);
        let none = graded.score(&[run(None, 0.8), run(None, 0.8)]);
        assert!(both > one && one > none, "{both} {one} {none}");
        assert_eq!(graded.score(&[]), f64::NEG_INFINITY);
    }

    /// A deterministic test success curve of `n` epochs from `seed`: a noisy climb whose
    /// rate varies with the seed (some curves never reach 0.85).
    fn curve(seed: u64, n: u32) -> Vec<f64> {
        let mut x = seed.wrapping_mul(0x9E37_79B9_7F4A_7C15) | 1;
        let mut next = move || {
            x ^= x << 13;
            x ^= x >> 7;
            x ^= x << 17;
            (x >> 11) as f64 / (1u64 << 53) as f64
        };
        let rate = 0.005 + 0.08 * next();
        (1..=n)
            .map(|e| (rate * f64::from(e) + 0.2 * (next() - 0.5)).clamp(0.0, 1.0))
            .collect()
    }

    fn train(curve: &[f64], bound: Option<u32>, stop: &crate::StopRule) -> TrainOutcome {
        let limits = crate::EpochLimits {
            max_epochs: curve.len() as u32,
            bound,
            run_to_cap: false,
        };
        crate::run_epochs(limits, stop, |e| {
            Ok::<_, ()>(crate::EpochRecord {
                epoch: e,
                test_success_rate: curve[(e - 1) as usize],
                ..Default::default()
            })
        })
        .unwrap()
    }

    #[test]
    fn graded_pruning_changes_no_comparison_with_the_bar_by_brute_force() {
        let f = GradedEpochs {};
        let cap = 30;
        for stop in [
            crate::StopRule::FirstReach { threshold: 0.85 },
            crate::StopRule::Consecutive {
                n: 3,
                threshold: 0.85,
            },
        ] {
            let curves: Vec<Vec<f64>> = (0..60).map(|s| curve(s, cap)).collect();
            let (mut pruned, mut unbounded_bars, mut reached) = (0, 0, 0);
            for bar_curve in &curves {
                let bar = f.score(&[train(bar_curve, None, &stop)]);
                let bound = f.epoch_bound(bar, cap, 1);
                unbounded_bars += usize::from(bound.is_none());
                for c in &curves {
                    let full = f.score(&[train(c, None, &stop)]);
                    let cut = train(c, bound, &stop);
                    let score = f.score(std::slice::from_ref(&cut));
                    assert_eq!(score > bar, full > bar, "bar {bar}, {stop:?}");
                    if cut.pruned_at.is_some() {
                        pruned += 1;
                        assert!(score <= bar);
                    } else {
                        assert_eq!(score, full);
                    }
                    reached += usize::from(cut.epochs_to_target.is_some());
                }
            }
            // Not vacuous: bars of both kinds, pruned runs and reaching runs.
            assert!(
                pruned > 0 && unbounded_bars > 0 && reached > 0,
                "{pruned} {unbounded_bars} {reached}"
            );
        }
    }
}
