//! How busy a cluster stays under each GA scheme: the paper's 30 × 30 GA on a simulated
//! 32-slot cluster, evaluations lasting their epochs × 60 s (±50 %), on the synthetic
//! epochs-to-target model — the synchronous steady state (10 children a generation, then 30)
//! beside `steady_state_async`.
//!
//! `cargo run --release --example slot_utilisation [-- SLOTS SEEDS]`
//!
//! Each evaluation's duration is simulated, so a run of 330 evaluations takes milliseconds;
//! the table gives the simulated makespan, the share of slot-time busy, and the slot-hours
//! that idled while evaluations remained.

use gadrl::core::{CancelFlag, Evaluation, MemoryRecorder, SimulatedExecutor};
use gadrl::ga::{synthetic_tuner, GaConfig, Scheme};

/// An evaluation's simulated seconds: 60 per epoch trained, ×0.5–1.5 by a hash of its index.
fn duration(e: &Evaluation) -> f64 {
    let jitter = (gadrl::core::seeds::derive_seed(9, "duration", e.index) % 1000) as f64 / 1000.0;
    f64::from(e.epochs_trained.max(1)) * 60.0 * (0.5 + jitter)
}

/// (makespan h, utilisation, idle slot-hours while work remained, evaluations).
fn simulate(ga: &GaConfig, slots: usize, seed: u64) -> anyhow::Result<(f64, f64, f64, u64)> {
    let mut tuner = synthetic_tuner(ga, seed)?;
    let simulator = SimulatedExecutor::new(tuner.evaluator(), slots, Box::new(duration));
    let timeline = simulator.timeline();
    tuner.set_executor(Box::new(simulator));
    let summary = tuner.run(
        &mut MemoryRecorder::default(),
        None,
        &mut (),
        &CancelFlag::new(),
    )?;
    Ok((
        timeline.makespan() / 3600.0,
        timeline.utilisation(),
        timeline.idle_while_work_remained() / 3600.0,
        summary.cost.evaluations,
    ))
}

fn main() -> anyhow::Result<()> {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let slots: usize = args.first().map_or(Ok(32), |a| a.parse())?;
    let seeds: u64 = args.get(1).map_or(Ok(5), |a| a.parse())?;
    let schemes = [
        (
            "steady_state, 10 children/generation",
            Scheme::SteadyState,
            10,
        ),
        (
            "steady_state, 30 children/generation",
            Scheme::SteadyState,
            30,
        ),
        ("steady_state_async", Scheme::SteadyStateAsync, 10),
    ];
    println!("{slots} simulated slots, GA 30 × 30, mean over {seeds} seeds");
    println!("| scheme | evaluations | makespan (h) | slot utilisation | idle slot-hours while work remained |");
    println!("|---|---|---|---|---|");
    for (name, scheme, children) in schemes {
        // The same number of evaluations for every scheme: 30 + 300.
        let generations = 300 / children;
        let ga = GaConfig {
            scheme,
            children_per_generation: children,
            generations,
            ..GaConfig::default()
        };
        let mut sums = (0.0, 0.0, 0.0, 0);
        for seed in 0..seeds {
            let (m, u, i, n) = simulate(&ga, slots, seed)?;
            sums = (sums.0 + m, sums.1 + u, sums.2 + i, sums.3 + n);
        }
        let k = seeds as f64;
        println!(
            "| {name} | {} | {:.1} | {:.0} % | {:.0} |",
            sums.3 / seeds,
            sums.0 / k,
            100.0 * sums.1 / k,
            sums.2 / k
        );
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_asynchronous_scheme_keeps_every_slot_busy_while_work_remains() {
        let sync = simulate(&GaConfig::default(), 32, 0).unwrap();
        let ga = GaConfig {
            scheme: Scheme::SteadyStateAsync,
            ..GaConfig::default()
        };
        let asynchronous = simulate(&ga, 32, 0).unwrap();
        assert_eq!((sync.3, asynchronous.3), (330, 330));
        assert!(asynchronous.2 < 1e-9, "{asynchronous:?}");
        assert!(asynchronous.1 > sync.1, "{asynchronous:?} vs {sync:?}");
        assert!(asynchronous.0 < sync.0, "{asynchronous:?} vs {sync:?}");
    }
}
