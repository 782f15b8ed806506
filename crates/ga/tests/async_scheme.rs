//! `steady_state_async` on a simulated cluster: slots never idle while work remains, a child
//! enters only by beating the current worst, and exact pruning changes nothing.

use gadrl_core::{CancelFlag, Evaluation, MemoryRecorder, Scored, SimulatedExecutor, TuneSummary};
use gadrl_ga::{synthetic_tuner, GaConfig, Scheme};

/// A run's duration: its epochs at 60 s each, ×0.5–1.5 by a hash of its index (evaluations
/// of equal length would hide what waiting for the slowest costs).
fn realistic(e: &Evaluation) -> f64 {
    let jitter = (gadrl_core::seeds::derive_seed(9, "duration", e.index) % 1000) as f64 / 1000.0;
    f64::from(e.epochs_trained.max(1)) * 60.0 * (0.5 + jitter)
}

/// The same duration whatever the run trained: arrival order independent of pruning.
fn by_index(e: &Evaluation) -> f64 {
    100.0 + (gadrl_core::seeds::derive_seed(9, "duration", e.index) % 1000) as f64
}

struct Simulated {
    summary: TuneSummary,
    records: Vec<Evaluation>,
    population: Vec<Scored>,
    idle: f64,
    utilisation: f64,
}

fn simulate(ga: &GaConfig, slots: usize, seed: u64, duration: fn(&Evaluation) -> f64) -> Simulated {
    let mut tuner = synthetic_tuner(ga, seed).unwrap();
    let simulator = SimulatedExecutor::new(tuner.evaluator(), slots, Box::new(duration));
    let timeline = simulator.timeline();
    tuner.set_executor(Box::new(simulator));
    let mut recorder = MemoryRecorder::default();
    let summary = tuner
        .run(&mut recorder, None, &mut (), &CancelFlag::new())
        .unwrap();
    Simulated {
        summary,
        records: recorder.evaluations,
        population: tuner.optimizer().population(),
        idle: timeline.idle_while_work_remained(),
        utilisation: timeline.utilisation(),
    }
}

fn asynchronous(prune: bool) -> GaConfig {
    GaConfig {
        scheme: Scheme::SteadyStateAsync,
        prune,
        ..GaConfig::default()
    }
}

#[test]
fn no_slot_idles_while_evaluations_remain() {
    for (slots, seed) in [(8, 0), (32, 1), (45, 2)] {
        let run = simulate(&asynchronous(true), slots, seed, realistic);
        assert_eq!(run.summary.cost.evaluations, 330);
        assert!(
            run.idle < 1e-6,
            "{slots} slots: {} idle slot-seconds before the last start",
            run.idle
        );
    }
    // The synchronous steady state does idle: each generation waits for its slowest child.
    let sync = simulate(&GaConfig::default(), 8, 0, realistic);
    assert!(sync.idle > 0.0);
    let run = simulate(&asynchronous(true), 8, 0, realistic);
    assert!(run.utilisation > sync.utilisation);
}

/// Replays the log: the first `population` results fill the population; each later one
/// replaces the worst (the first slot among the least fit) only if strictly fitter. Returns
/// the members' indices, sorted.
fn replay(records: &[Evaluation], population: usize) -> Vec<u64> {
    let mut members: Vec<(u64, f64)> = Vec::new();
    for r in records {
        if members.len() < population {
            members.push((r.index, r.fitness));
            continue;
        }
        let worst = (0..members.len())
            .min_by(|&a, &b| members[a].1.total_cmp(&members[b].1).then(a.cmp(&b)))
            .unwrap();
        if r.fitness > members[worst].1 {
            members[worst] = (r.index, r.fitness);
        }
    }
    let mut indices: Vec<u64> = members.into_iter().map(|(i, _)| i).collect();
    indices.sort_unstable();
    indices
}

#[test]
fn a_child_enters_only_by_beating_the_current_worst() {
    for seed in 0..3 {
        let run = simulate(&asynchronous(true), 12, seed, realistic);
        let mut members: Vec<u64> = run.population.iter().map(|m| m.index).collect();
        members.sort_unstable();
        assert_eq!(members, replay(&run.records, 30), "seed {seed}");
        // Arrival order is not ask order, so the replay is a real check.
        assert!(run.records.windows(2).any(|w| w[0].index > w[1].index));
    }
}

#[test]
fn a_pruned_child_could_not_have_entered() {
    for seed in 0..3 {
        let pruned = simulate(&asynchronous(true), 16, seed, by_index);
        let full = simulate(&asynchronous(false), 16, seed, by_index);
        assert!(
            pruned.summary.cost.pruned > 0,
            "seed {seed}: nothing pruned"
        );
        assert_eq!(full.summary.cost.pruned, 0);
        assert!(pruned.summary.cost.epochs_trained < full.summary.cost.epochs_trained);
        // The same candidates in the same arrival order, the same population at the end.
        let strip = |r: &[Evaluation]| {
            r.iter()
                .map(|e| (e.index, e.genome.clone()))
                .collect::<Vec<_>>()
        };
        assert_eq!(strip(&pruned.records), strip(&full.records), "seed {seed}");
        let entered = replay(&full.records, 30);
        for r in &pruned.records {
            if matches!(r.status, gadrl_core::EvalStatus::Pruned { .. }) {
                assert!(
                    !entered.contains(&r.index),
                    "seed {seed}: pruned #{} is in the unpruned run's population",
                    r.index
                );
            }
        }
        let key = |p: &[Scored]| {
            let mut k: Vec<(u64, String)> = p
                .iter()
                .map(|m| (m.index, m.genome.as_ref().unwrap().to_string()))
                .collect();
            k.sort();
            k
        };
        assert_eq!(
            key(&pruned.population),
            key(&full.population),
            "seed {seed}"
        );
    }
}
