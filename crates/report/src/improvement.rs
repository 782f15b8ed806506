//! The probability of improvement between tuned methods (rliable's, Agarwal et al. 2021):
//! P(X > Y) is the chance that a final run of X, drawn at random, beats a final run of Y on
//! the same task — fewer epochs to the target, a run that never reached it counting as ∞,
//! ties counting half — averaged over the tasks both have runs on. Its 95 % interval is the
//! percentile bootstrap of that average with the runs of each method resampled within each
//! task ([`crate::stats::BOOTSTRAP_RESAMPLES`] resamples from the report's seed).

use std::collections::BTreeMap;

use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

use crate::stats::{
    nearest_rank, sorted, Interval, BOOTSTRAP_RESAMPLES, BOOTSTRAP_SEED, INTERVAL_LOWER_PER_MILLE,
    INTERVAL_UPPER_PER_MILLE,
};
use crate::study::Study;
use crate::tables::{RunResult, Tables};

/// P(x beats y) on one task from the two samples of epochs (lower is better; ties half);
/// `None` if either is empty.
pub fn beat_probability(x: &[f64], y: &[f64]) -> Option<f64> {
    if x.is_empty() || y.is_empty() {
        return None;
    }
    let mut wins = 0.0;
    for a in x {
        for b in y {
            wins += if a < b {
                1.0
            } else if a == b {
                0.5
            } else {
                0.0
            };
        }
    }
    Some(wins / (x.len() * y.len()) as f64)
}

/// The mean over tasks of [`beat_probability`]; `tasks` pairs each task's samples of X
/// and Y (tasks where either is empty are left out); `None` with no task left.
pub fn probability_of_improvement(tasks: &[(&[f64], &[f64])]) -> Option<f64> {
    let per: Vec<f64> = tasks
        .iter()
        .filter_map(|(x, y)| beat_probability(x, y))
        .collect();
    (!per.is_empty()).then(|| per.iter().sum::<f64>() / per.len() as f64)
}

/// [`probability_of_improvement`] with its stratified percentile-bootstrap interval.
pub fn improvement_interval(tasks: &[(&[f64], &[f64])]) -> Option<Interval> {
    let estimate = probability_of_improvement(tasks)?;
    let mut rng = ChaCha8Rng::seed_from_u64(BOOTSTRAP_SEED);
    let resample = |s: &[f64], rng: &mut ChaCha8Rng| -> Vec<f64> {
        (0..s.len()).map(|_| s[rng.gen_range(0..s.len())]).collect()
    };
    let mut dist = Vec::with_capacity(BOOTSTRAP_RESAMPLES);
    for _ in 0..BOOTSTRAP_RESAMPLES {
        let drawn: Vec<(Vec<f64>, Vec<f64>)> = tasks
            .iter()
            .filter(|(x, y)| !x.is_empty() && !y.is_empty())
            .map(|(x, y)| (resample(x, &mut rng), resample(y, &mut rng)))
            .collect();
        let pairs: Vec<(&[f64], &[f64])> = drawn
            .iter()
            .map(|(x, y)| (x.as_slice(), y.as_slice()))
            .collect();
        dist.extend(probability_of_improvement(&pairs));
    }
    let dist = sorted(&dist);
    Some(Interval {
        estimate,
        lo: nearest_rank(&dist, INTERVAL_LOWER_PER_MILLE)?,
        hi: nearest_rank(&dist, INTERVAL_UPPER_PER_MILLE)?,
    })
}

/// One ordered pair of tuned methods.
#[derive(Debug, Clone, PartialEq)]
pub struct ImprovementRow {
    /// The method whose runs must beat.
    pub x: String,
    /// The method they are set against.
    pub y: String,
    /// Tasks both have finished runs on.
    pub tasks: usize,
    /// P(X > Y) with its interval.
    pub p: Interval,
}

/// Every pair of the study's tuned methods, each once (X before Y in the study's order;
/// P(Y > X) is 1 − P(X > Y)). Finished runs only: failed and missing ones are left out.
pub fn improvement_rows(study: &Study, tables: &Tables) -> Vec<ImprovementRow> {
    let tuned: Vec<&str> = study
        .manifest
        .methods
        .iter()
        .filter(|m| m.tune.is_some())
        .map(|m| m.name.as_str())
        .collect();
    // (method, task) → epochs of its finished runs.
    let mut epochs: BTreeMap<(&str, &str), Vec<f64>> = BTreeMap::new();
    for r in &tables.runs {
        let e = match &r.result {
            RunResult::Reached(at) => f64::from(at.epochs),
            RunResult::Never { .. } => f64::INFINITY,
            RunResult::Failed(_) | RunResult::Missing => continue,
        };
        epochs
            .entry((r.method.as_str(), r.task.as_str()))
            .or_default()
            .push(e);
    }
    let tasks: Vec<&str> = study
        .manifest
        .tasks
        .iter()
        .map(|t| t.name.as_str())
        .collect();
    let mut rows = Vec::new();
    for (i, x) in tuned.iter().enumerate() {
        for y in &tuned[i + 1..] {
            let pairs: Vec<(&[f64], &[f64])> = tasks
                .iter()
                .filter_map(|t| {
                    Some((
                        epochs.get(&(*x, *t))?.as_slice(),
                        epochs.get(&(*y, *t))?.as_slice(),
                    ))
                })
                .collect();
            if let Some(p) = improvement_interval(&pairs) {
                rows.push(ImprovementRow {
                    x: (*x).to_string(),
                    y: (*y).to_string(),
                    tasks: pairs.len(),
                    p,
                });
            }
        }
    }
    rows
}

#[cfg(test)]
mod tests {
    use super::*;

    const INF: f64 = f64::INFINITY;

    #[test]
    fn the_probability_of_improvement_is_the_hand_computation() {
        // Task 1: x = {2, 3}, y = {3, 5}: (2<3) 1 + (2<5) 1 + (3=3) ½ + (3<5) 1 = 3.5 / 4.
        // Task 2: x = {∞}, y = {4, ∞}: (∞>4) 0 + (∞=∞) ½ = 0.5 / 2.
        let t1 = ([2.0, 3.0], [3.0, 5.0]);
        let t2 = ([INF], [4.0, INF]);
        assert_eq!(beat_probability(&t1.0, &t1.1), Some(0.875));
        assert_eq!(beat_probability(&t2.0, &t2.1), Some(0.25));
        let tasks: Vec<(&[f64], &[f64])> = vec![(&t1.0, &t1.1), (&t2.0, &t2.1), (&[], &[1.0])];
        assert_eq!(
            probability_of_improvement(&tasks),
            Some((0.875 + 0.25) / 2.0)
        );
        let i = improvement_interval(&tasks).unwrap();
        assert_eq!(i.estimate, 0.5625);
        assert!(
            i.lo <= i.estimate && i.estimate <= i.hi && 0.0 <= i.lo && i.hi <= 1.0,
            "{i:?}"
        );
        // Symmetric: the other way round is the complement.
        let back: Vec<(&[f64], &[f64])> = tasks.iter().map(|(x, y)| (*y, *x)).collect();
        assert_eq!(probability_of_improvement(&back), Some(1.0 - 0.5625));
        assert_eq!(probability_of_improvement(&[(&[], &[])]), None);
    }

    #[test]
    fn identical_samples_tie_at_one_half_with_a_degenerate_interval() {
        let x = [3.0, 3.0, 3.0];
        let i = improvement_interval(&[(&x, &x)]).unwrap();
        assert_eq!((i.estimate, i.lo, i.hi), (0.5, 0.5, 0.5));
    }
}
