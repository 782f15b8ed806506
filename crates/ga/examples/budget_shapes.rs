//! Which GA shape a small budget wants, measured on modelled tunes (milliseconds each).
//!
//!     cargo run -p gadrl-ga --release --example budget_shapes
//!
//! For budgets of 50 and 100 evaluations, steady-state GAs whose populations are about
//! 6 … 34 (each shape of exactly the budget, a third of the population bred per round, as
//! `GaShape::around` builds it) tune two models of "epochs to the target" over the paper's
//! four searched keys (`paper4`, binary decoding, one seed per evaluation, exact pruning):
//! `smooth` (the default synthetic model, cap 50: most candidates reach the target) and
//! `plateau` (12 epochs at the optimum, 45 more per unit of squared distance, cap 30: few
//! do). Each is run with the paper's fitness (`inverse_epochs`) and the graded one
//! (`graded_epochs`), over 60 tune seeds. A tune is judged by its chosen set's epochs on
//! the noise-free model, the cap + 1 where it never reaches the target: the mean with its 95 %
//! normal-approximation interval (± 1.96 s/√n) and how many tunes chose a reaching set.
//! The row marked `*` is the shape `GaShape::for_budget` picks.

use gadrl_core::{
    Fitness, GradedEpochs, Hyperparams, InverseEpochs, ObjectiveConfig, ObjectiveContext,
    OptimizerConfig, OptimizerContext, StopRule, TuneRecorder, TuneSettings, Tuner,
};
use gadrl_ga::{paper4, BinaryEncoding, Decoding, GaConfig, GaShape, SyntheticEpochsConfig};
use std::sync::Arc;

struct Model {
    name: &'static str,
    config: SyntheticEpochsConfig,
    cap: u32,
}

fn models() -> Vec<Model> {
    vec![
        Model {
            name: "smooth",
            config: SyntheticEpochsConfig::default(),
            cap: 50,
        },
        Model {
            name: "plateau",
            config: SyntheticEpochsConfig {
                base_epochs: 12.0,
                epochs_per_unit: 45.0,
                ..SyntheticEpochsConfig::default()
            },
            cap: 30,
        },
    ]
}

/// The chosen set's noise-free epochs (cap + 1 when it never reaches the target).
fn tune(model: &Model, shape: GaShape, fitness: Box<dyn Fitness>, seed: u64) -> f64 {
    let space = paper4();
    let encoding = Arc::new(BinaryEncoding::new(space.clone(), Decoding::Binary).unwrap());
    let ga = GaConfig {
        population: shape.population,
        generations: shape.generations,
        children_per_generation: shape.children,
        ..GaConfig::default()
    };
    let optimizer = ga
        .build(&OptimizerContext {
            space,
            encoding,
            seed,
            keep: 1,
        })
        .unwrap();
    let context = ObjectiveContext {
        max_epochs: model.cap,
        stop: StopRule::default(),
        run_to_cap: false,
    };
    let objective = model.config.build(&context).unwrap();
    let dir = tempfile::tempdir().unwrap();
    let mut recorder = TuneRecorder::create(dir.path()).unwrap();
    let mut tuner = Tuner::new(
        TuneSettings::in_code(seed, model.cap),
        optimizer,
        objective,
        fitness,
        None,
    );
    tuner
        .run(&mut recorder, None, &mut (), &gadrl_core::CancelFlag::new())
        .unwrap();
    let best: Hyperparams = tuner.optimizer().best().unwrap().hyperparams;
    let exact = gadrl_ga::SyntheticEpochs::noise_free(&model.config, &context);
    let e = exact.epochs_needed(&best, 0).unwrap();
    if e > model.cap {
        f64::from(model.cap + 1)
    } else {
        f64::from(e)
    }
}

fn main() {
    const SEEDS: u64 = 60;
    println!("| budget | model | fitness | population | shape | mean epochs [95 % CI] | tunes reaching |");
    println!("|---|---|---|---:|---|---|---:|");
    for budget in [50, 100] {
        let rule = GaShape::for_budget(budget);
        for model in models() {
            for fitness in ["inverse_epochs", "graded_epochs"] {
                for target in [6, 8, 10, 14, 20, 26, 34] {
                    let shape = GaShape::around(budget, target);
                    let values: Vec<f64> = (0..SEEDS)
                        .map(|s| {
                            let f: Box<dyn Fitness> = if fitness == "graded_epochs" {
                                Box::new(GradedEpochs {})
                            } else {
                                Box::new(InverseEpochs {})
                            };
                            tune(&model, shape, f, 1_000 + s)
                        })
                        .collect();
                    let n = values.len() as f64;
                    let mean = values.iter().sum::<f64>() / n;
                    let var = values.iter().map(|v| (v - mean).powi(2)).sum::<f64>() / (n - 1.0);
                    let half = 1.96 * (var / n).sqrt();
                    let reaching = values
                        .iter()
                        .filter(|&&v| v <= f64::from(model.cap))
                        .count();
                    println!(
                        "| {budget} | {} | {fitness} | {}{} | {} + {} × {} | {mean:.2} [{:.2}, {:.2}] | {reaching}/{SEEDS} |",
                        model.name,
                        shape.population,
                        if shape == rule { " *" } else { "" },
                        shape.population,
                        shape.generations,
                        shape.children,
                        mean - half,
                        mean + half,
                    );
                }
            }
        }
    }
}
