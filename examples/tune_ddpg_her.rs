//! The whole paper loop through the library, no CLI and no TOML: the GA tunes DDPG+HER's
//! polyak and gamma on a task, then the best set trains on fresh seeds beside the defaults.
//!
//! `cargo run --release --example tune_ddpg_her`
//!
//! Every piece is a value you build: the search space and its encoding, the optimizer, the
//! objective (a `Trainer` run per candidate), the fitness, the driver and where its records
//! go. Swap any one for your own (see custom_env.rs and custom_optimizer.rs).

use std::sync::Arc;

use gadrl::core::seeds::derive_seed;
use gadrl::core::{
    AgentConfig, CancelFlag, EnvConfig, Fitness, InverseEpochs, MemoryRecorder, ObjectiveConfig,
    ObjectiveContext, OptimizerConfig, OptimizerContext, ParamSpec, SearchSpace, StopRule,
    TrainObjectiveConfig, Trainer, TrainerConfig, TuneSettings, Tuner,
};
use gadrl::ddpg_her::DdpgHerConfig;
use gadrl::ga::{BinaryEncoding, Decoding, GaConfig};
use gadrl::tasks::PointReachConfig;

struct Settings {
    population: usize,
    generations: usize,
    max_epochs: u32,
    final_seeds: u64,
}

fn agent() -> DdpgHerConfig {
    DdpgHerConfig {
        hidden: vec![64, 64],
        ..DdpgHerConfig::default()
    }
}

fn run(s: &Settings) -> Result<(), Box<dyn std::error::Error>> {
    let stop = StopRule::FirstReach { threshold: 0.85 };
    let space = SearchSpace::new(vec![
        ParamSpec::linear("polyak", 0.5, 0.99, 11, Some(0.01)),
        ParamSpec::linear("gamma", 0.9, 0.99, 11, Some(0.01)),
    ]);
    let encoding = Arc::new(BinaryEncoding::new(space.clone(), Decoding::Binary)?);
    let ga = GaConfig {
        population: s.population,
        generations: s.generations,
        ..GaConfig::default()
    };
    let optimizer = ga.build(&OptimizerContext {
        space: space.clone(),
        encoding,
        seed: 3,
        keep: 1,
        initial: Vec::new(),
    })?;
    let objective_config = TrainObjectiveConfig {
        task: Box::new(PointReachConfig::default()),
        agent: Box::new(agent()),
        n_test_episodes: 10,
    };
    objective_config.validate(&space)?;
    let objective = objective_config.build(&ObjectiveContext {
        max_epochs: s.max_epochs,
        stop,
        run_to_cap: false,
    })?;
    let fitness: Box<dyn Fitness> = Box::new(InverseEpochs {});
    let settings = TuneSettings {
        parallel: true,
        ..TuneSettings::in_code(3, s.max_epochs)
    };
    let max = ga.max_candidates(&space);
    let mut tuner = Tuner::new(settings, optimizer, objective, fitness, max);
    let mut recorder = MemoryRecorder::default();
    let summary = tuner.run(&mut recorder, None, &mut (), &CancelFlag::new())?;
    let best = summary.best.ok_or("no candidate was measured")?;
    println!(
        "GA: {} evaluations ({} cache hits, {} pruned); best {}",
        summary.cost.evaluations, summary.cost.cache_hits, summary.cost.pruned, best.hyperparams
    );

    // Final runs on seeds the tune never saw, tuned against default.
    let trainer = Trainer::new(TrainerConfig {
        n_test_episodes: 10,
        max_epochs: s.max_epochs,
        stop,
        run_to_cap: false,
    });
    let tuned: Box<dyn AgentConfig> = best
        .hyperparams
        .apply(&(Box::new(agent()) as Box<dyn AgentConfig>))?;
    let task: Box<dyn EnvConfig> = Box::new(PointReachConfig::default());
    for (name, config) in [
        ("default", Box::new(agent()) as Box<dyn AgentConfig>),
        ("GA", tuned),
    ] {
        let mut epochs = Vec::new();
        for k in 0..s.final_seeds {
            let seed = derive_seed(99, "final", k);
            let outcome = trainer.run(task.as_ref(), config.as_ref(), seed, None, &mut |_| {})?;
            epochs.push(outcome.epochs_to_target);
        }
        println!("{name:>8}: epochs to 0.85 per fresh seed {epochs:?}");
    }
    Ok(())
}

fn main() -> Result<(), Box<dyn std::error::Error>> {
    run(&Settings {
        population: 8,
        generations: 3,
        max_epochs: 10,
        final_seeds: 3,
    })
}

#[cfg(test)]
mod tests {
    #[test]
    fn tunes_then_trains_on_fresh_seeds() {
        super::run(&super::Settings {
            population: 2,
            generations: 1,
            max_epochs: 2,
            final_seeds: 1,
        })
        .unwrap();
    }
}
