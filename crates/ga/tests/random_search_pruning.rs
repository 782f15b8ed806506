//! Random search prunes exactly: a candidate stops once it can no longer enter the top k the
//! tune must return (a study's `reevaluate_top`, else 1), so the top k — indices and
//! fitnesses, ranked as a study's choice ranks them — is that of the unpruned search, for
//! fewer epochs.

mod common;
use common::CancelAfter;

use std::sync::Arc;

use gadrl_core::{
    CancelFlag, Encoding, Evaluation, Fitness, InverseEpochs, MemoryRecorder, ObjectiveConfig,
    ObjectiveContext, Optimizer, OptimizerConfig, OptimizerContext, Resumed, StopRule,
    TrainOutcome, TuneSettings, TuneSummary, Tuner,
};
use gadrl_ga::{paper6, BinaryEncoding, Decoding, RandomSearchConfig, SyntheticEpochsConfig};
use serde::{Deserialize, Serialize};

const MAX_EPOCHS: u32 = 50;

/// `inverse_epochs` without its epoch bound: the same scores, no pruning.
#[derive(Debug, Serialize, Deserialize)]
struct Unpruned {}

#[typetag::serde(name = "test_unpruned_inverse_epochs")]
impl Fitness for Unpruned {
    fn score(&self, outcomes: &[TrainOutcome]) -> f64 {
        InverseEpochs {}.score(outcomes)
    }
}

fn random_search(evaluations: usize, batch: usize, keep: usize, seed: u64) -> Box<dyn Optimizer> {
    let space = paper6();
    let encoding: Arc<dyn Encoding> =
        Arc::new(BinaryEncoding::new(space.clone(), Decoding::Binary).unwrap());
    RandomSearchConfig { evaluations, batch }
        .build(&OptimizerContext {
            space,
            encoding,
            seed,
            keep,
            initial: Vec::new(),
        })
        .unwrap()
}

fn tuner(evaluations: usize, batch: usize, keep: usize, prune: bool, seed: u64) -> Tuner {
    let objective = SyntheticEpochsConfig::default()
        .build(&ObjectiveContext {
            max_epochs: MAX_EPOCHS,
            stop: StopRule::default(),
            run_to_cap: false,
        })
        .unwrap();
    let fitness: Box<dyn Fitness> = if prune {
        Box::new(InverseEpochs {})
    } else {
        Box::new(Unpruned {})
    };
    Tuner::new(
        TuneSettings::in_code(seed, MAX_EPOCHS),
        random_search(evaluations, batch, keep, seed),
        objective,
        fitness,
        None,
    )
}

struct Run {
    summary: TuneSummary,
    records: Vec<Evaluation>,
}

fn run(evaluations: usize, batch: usize, keep: usize, prune: bool, seed: u64) -> Run {
    let mut tuner = tuner(evaluations, batch, keep, prune, seed);
    let mut recorder = MemoryRecorder::default();
    let summary = tuner
        .run(&mut recorder, None, &mut (), &CancelFlag::new())
        .unwrap();
    Run {
        summary,
        records: recorder.evaluations,
    }
}

/// The top k as a study chooses them (crates/study/src/tune_units.rs): records with a measured
/// fitness that are not cache copies, by fitness, ties to the earlier index.
fn top_k(records: &[Evaluation], k: usize) -> Vec<(u64, f64)> {
    let mut top: Vec<&Evaluation> = records
        .iter()
        .filter(|e| e.cached_of.is_none() && e.has_measured_fitness())
        .collect();
    top.sort_by(|a, b| b.fitness.total_cmp(&a.fitness).then(a.index.cmp(&b.index)));
    top.iter().take(k).map(|e| (e.index, e.fitness)).collect()
}

/// Runs the search with and without pruning; checks the results agree and returns the epochs
/// trained (pruned, unpruned).
fn compare(evaluations: usize, batch: usize, k: usize, seed: u64) -> (u64, u64) {
    let pruned = run(evaluations, batch, k, true, seed);
    let full = run(evaluations, batch, k, false, seed);
    assert_eq!(full.summary.cost.pruned, 0);
    assert_eq!(pruned.summary.cost.evaluations, evaluations as u64);
    // The same candidates were asked.
    let points = |r: &Run| -> Vec<(u64, String)> {
        r.records
            .iter()
            .map(|e| (e.index, e.genome.as_ref().unwrap().to_string()))
            .collect()
    };
    assert_eq!(points(&pruned), points(&full));
    let top = top_k(&pruned.records, k);
    assert_eq!(top.len(), k);
    assert_eq!(top, top_k(&full.records, k), "k = {k}, seed {seed}");
    let best = |r: &Run| r.summary.best.as_ref().map(|b| (b.index, b.fitness));
    assert_eq!(best(&pruned), best(&full));
    assert_eq!(best(&pruned), Some(top[0]));
    // Every record the pruned run kept unpruned measured what the full run measured.
    for (p, f) in pruned.records.iter().zip(&full.records) {
        if p.has_measured_fitness() {
            assert_eq!((p.fitness, p.epochs_trained), (f.fitness, f.epochs_trained));
        }
    }
    let (p, f) = (
        pruned.summary.cost.epochs_trained,
        full.summary.cost.epochs_trained,
    );
    assert!(
        pruned.summary.cost.pruned > 0,
        "k = {k}, seed {seed}: nothing pruned"
    );
    assert!(
        p < f,
        "k = {k}, seed {seed}: {p} epochs pruned vs {f} unpruned"
    );
    (p, f)
}

#[test]
fn pruning_keeps_the_best_exactly_with_fewer_epochs() {
    for seed in 0..3 {
        compare(120, 10, 1, seed);
    }
}

#[test]
fn pruning_keeps_the_top_3_exactly_with_fewer_epochs() {
    for seed in 0..3 {
        compare(120, 10, 3, seed);
    }
}

/// The paper's random search (330 evaluations, batches of 10) choosing among its top 3, as
/// `configs/paper.toml` does: the epochs pruning saves (`--nocapture` prints them).
#[test]
fn paper_shaped_random_search_saves_epochs_and_keeps_its_top_3() {
    let (mut pruned, mut full) = (0, 0);
    for seed in 0..5 {
        let (p, f) = compare(330, 10, 3, seed);
        let k1 = compare(330, 10, 1, seed);
        println!(
            "seed {seed}: k = 3 trains {p} of {f} epochs ({} saved, {:.1}%); k = 1 trains {} ({} saved, {:.1}%)",
            f - p,
            100.0 * (f - p) as f64 / f as f64,
            k1.0,
            k1.1 - k1.0,
            100.0 * (k1.1 - k1.0) as f64 / k1.1 as f64,
        );
        pruned += p;
        full += f;
    }
    println!(
        "5 seeds, k = 3: {pruned} of {full} epochs ({} saved, {:.1}%)",
        full - pruned,
        100.0 * (full - pruned) as f64 / full as f64
    );
}

/// Asks and tells `batches` batches with a fitness of the genome; returns what was asked.
fn drive(optimizer: &mut dyn Optimizer, batches: usize) -> Vec<gadrl_core::Candidate> {
    let mut asked = Vec::new();
    for _ in 0..batches {
        let batch = optimizer.ask().unwrap();
        if batch.is_empty() {
            break;
        }
        let f: Vec<f64> = batch
            .iter()
            .map(|c| {
                let ones = c.genome.as_ref().unwrap().count_ones() as f64;
                // Coarse, so ties occur; every 7th fails.
                if c.index % 7 == 3 {
                    f64::NEG_INFINITY
                } else {
                    1.0 / (70.0 - ones).div_euclid(4.0).max(1.0)
                }
            })
            .collect();
        optimizer.tell(&f).unwrap();
        asked.extend(batch);
    }
    asked
}

#[test]
fn the_bound_is_the_kth_best_told_and_the_same_for_the_whole_batch() {
    let k = 3;
    let mut rs = random_search(60, 4, k, 5);
    let mut told: Vec<f64> = Vec::new();
    loop {
        let batch = rs.ask().unwrap();
        if batch.is_empty() {
            break;
        }
        let mut sorted = told.clone();
        sorted.sort_by(|a, b| b.total_cmp(a));
        let expected = sorted.get(k - 1).copied();
        for c in &batch {
            assert_eq!(c.must_beat, expected, "candidate {}", c.index);
        }
        // One finite result in the first batch: the second still has no bound.
        let f: Vec<f64> = batch
            .iter()
            .map(|c| match c.index {
                0..=2 => f64::NEG_INFINITY,
                _ => (c.index % 5) as f64,
            })
            .collect();
        rs.tell(&f).unwrap();
        told.extend(f.into_iter().filter(|v| v.is_finite()));
    }
    assert_eq!(told.len(), 57);
}

#[test]
fn a_restored_state_asks_the_same_candidates_with_the_same_bounds() {
    let mut a = random_search(100, 7, 3, 11);
    drive(a.as_mut(), 6);
    let asked = a.ask().unwrap();
    // A checkpoint between ask and tell (a kill mid-batch), through JSON as state.json holds it.
    let saved = serde_json::to_string(&a.save_state().unwrap()).unwrap();
    let mut b = random_search(100, 7, 3, 11);
    b.load_state(serde_json::from_str(&saved).unwrap()).unwrap();
    assert_eq!(b.ask().unwrap(), asked);
    assert!(asked.iter().all(|c| c.must_beat.is_some()));
    // Below every bound: the state's top k, not this batch, sets the next bounds.
    let f = vec![0.01; asked.len()];
    a.tell(&f).unwrap();
    b.tell(&f).unwrap();
    assert_eq!(drive(a.as_mut(), 100), drive(b.as_mut(), 100));
    assert!(a.is_finished() && b.is_finished());
}

#[test]
fn a_resumed_pruned_tune_records_what_an_uninterrupted_one_does() {
    let key = |e: &Evaluation| {
        (
            e.index,
            e.genome.clone(),
            e.status.clone(),
            e.fitness,
            e.epochs_trained,
            e.cached_of,
        )
    };
    let whole = run(90, 10, 3, true, 4);
    assert!(whole.summary.cost.pruned > 0);
    for after in [35, 40] {
        let flag = CancelFlag::new();
        let mut observer = CancelAfter {
            after,
            seen: 0,
            flag: flag.clone(),
        };
        let mut first = MemoryRecorder::default();
        let mut t = tuner(90, 10, 3, true, 4);
        assert!(t.run(&mut first, None, &mut observer, &flag).is_err());
        assert!(first.evaluations.len() < 90);
        let resumed: Resumed = (first.state.clone(), first.evaluations.clone());
        let mut second = MemoryRecorder {
            evaluations: first.evaluations.clone(),
            ..MemoryRecorder::default()
        };
        let mut t = tuner(90, 10, 3, true, 4);
        let summary = t
            .run(&mut second, Some(resumed), &mut (), &CancelFlag::new())
            .unwrap();
        assert_eq!(summary.cost, whole.summary.cost, "cancelled after {after}");
        let mut got: Vec<_> = second.evaluations.iter().map(key).collect();
        got.sort_by_key(|k| k.0);
        let want: Vec<_> = whole.records.iter().map(key).collect();
        assert_eq!(got, want, "cancelled after {after}");
    }
}
