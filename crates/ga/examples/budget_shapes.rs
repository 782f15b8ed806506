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
//! (`graded_epochs`), over 200 tune seeds. A tune is judged by its chosen set's epochs on
//! the noise-free model, the cap + 1 where it never reaches the target: the mean with its 95 %
//! normal-approximation interval (± 1.96 s/√n) and how many tunes chose a reaching set.
//! The row marked `*` is the shape `GaShape::for_budget` picks.

mod common;

use common::{models, noise_free_epochs, Model};
use gadrl_core::seeds::derive_seed;
use gadrl_core::{
    Fitness, GradedEpochs, Hyperparams, InverseEpochs, ObjectiveConfig, ObjectiveContext,
    OptimizerConfig, OptimizerContext, Outcome, StopRule,
};
use gadrl_ga::{paper4, BinaryEncoding, Decoding, GaConfig, GaShape};
use std::collections::HashMap;
use std::sync::Arc;

/// The chosen set's noise-free epochs (cap + 1 when it never reaches the target). The tune
/// runs in memory (asks, the model, the fitness and its exact epoch bound, a repeated
/// genome scored once), so thousands of tunes take seconds.
fn tune(model: &Model, shape: GaShape, fitness: &dyn Fitness, seed: u64) -> f64 {
    let space = paper4();
    let encoding = Arc::new(BinaryEncoding::new(space.clone(), Decoding::Binary).unwrap());
    let ga = GaConfig {
        population: shape.population,
        generations: shape.generations,
        children_per_generation: shape.children,
        ..GaConfig::default()
    };
    let mut optimizer = ga
        .build(&OptimizerContext {
            space,
            encoding,
            seed,
            keep: 1,
            initial: Vec::new(),
        })
        .unwrap();
    let context = ObjectiveContext {
        max_epochs: model.cap,
        stop: StopRule::default(),
        run_to_cap: false,
    };
    let objective = model.config.build(&context).unwrap();
    let mut seen: HashMap<String, f64> = HashMap::new();
    while !optimizer.is_finished() {
        let batch = optimizer.ask().unwrap();
        let scores: Vec<f64> = batch
            .iter()
            .map(|c| {
                let key = c.hyperparams.to_string();
                if let Some(&f) = seen.get(&key) {
                    return f;
                }
                let bound = c
                    .must_beat
                    .and_then(|b| fitness.epoch_bound(b, model.cap, 1));
                let run_seed = derive_seed(seed, "evaluation", c.index);
                let f = match objective.evaluate(&c.hyperparams, run_seed, bound) {
                    Ok(Outcome::Train(o)) => fitness.score(&[o]),
                    Ok(Outcome::Value(v)) => v,
                    Err(_) => f64::NEG_INFINITY,
                };
                seen.insert(key, f);
                f
            })
            .collect();
        optimizer.tell(&scores).unwrap();
    }
    let best: Hyperparams = optimizer.best().unwrap().hyperparams;
    noise_free_epochs(model, &context, &best)
}

fn main() {
    const SEEDS: u64 = 200;
    println!("| budget | model | fitness | population | shape | mean epochs [95 % CI] | tunes reaching |");
    println!("|---|---|---|---:|---|---|---:|");
    for budget in [30, 50, 100] {
        let rule = GaShape::for_budget(budget);
        for model in models() {
            for fitness in ["inverse_epochs", "graded_epochs"] {
                for target in [4, 6, 8, 12, 16, 22, 30] {
                    let shape = GaShape::around(budget, target);
                    let values: Vec<f64> = (0..SEEDS)
                        .map(|s| {
                            let f: &dyn Fitness = if fitness == "graded_epochs" {
                                &GradedEpochs {}
                            } else {
                                &InverseEpochs {}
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
