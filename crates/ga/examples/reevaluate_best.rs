//! Should a tune re-evaluate a candidate on a second seed when it becomes the best so far,
//! before the GA breeds from it? Measured on modelled tunes at equal total epochs.
//!
//!     cargo run -p gadrl-ga --release --example reevaluate_best
//!
//! The GA is sized to 50 evaluations (`GaShape::for_budget`) and tunes `paper4` with one seed
//! per evaluation and exact pruning, on four models of "epochs to the target": `smooth`,
//! `plateau` (few candidates reach the target) and the plateau with a seed's jitter of ±6 and
//! ±12 epochs (`noise`: a seed's luck, as a real run's). `once` is the tune as it runs
//! today. `re-evaluated`: whenever a candidate's score beats the best so far, it trains again
//! on a second seed (unpruned) and the GA is told the mean of the two; that tune stops when it
//! has trained as many epochs as `once` did on the same tune seed, so both spend the same.
//! A tune is judged by its chosen set's noise-free epochs (the cap + 1 where it never
//! reaches the target) over 200 tune seeds: the mean with its 95 % normal-approximation
//! interval, how many tunes chose a reaching set, and P(re-evaluated chooses better than
//! once) over the paired tune seeds, ties half, with its normal-approximation interval.

mod common;

use common::{models, noise_free_epochs, Model};
use gadrl_core::seeds::derive_seed;
use gadrl_core::{
    Fitness, GradedEpochs, Hyperparams, InverseEpochs, ObjectiveConfig, ObjectiveContext,
    OptimizerConfig, OptimizerContext, Outcome, StopRule, TrainOutcome,
};
use gadrl_ga::{paper4, BinaryEncoding, Decoding, GaConfig, GaShape};
use std::collections::HashMap;
use std::sync::Arc;

const BUDGET: usize = 50;
const SEEDS: u64 = 200;

/// One tune: the chosen set's noise-free epochs and the epochs it trained. With
/// `reevaluate`, a new best is trained again on a second seed, and the tune stops once it has
/// trained `epoch_budget` epochs.
fn tune(
    model: &Model,
    fitness: &dyn Fitness,
    seed: u64,
    reevaluate: bool,
    epoch_budget: u64,
) -> (f64, u64) {
    let space = paper4();
    let encoding = Arc::new(BinaryEncoding::new(space.clone(), Decoding::Binary).unwrap());
    let shape = GaShape::for_budget(BUDGET);
    let ga = GaConfig {
        population: shape.population,
        generations: shape.generations,
        children_per_generation: shape.children,
        ..GaConfig::default()
    };
    let context = OptimizerContext {
        space,
        encoding,
        seed,
        keep: 1,
        initial: Vec::new(),
    };
    let mut optimizer = ga.build(&context).unwrap();
    let objective_context = ObjectiveContext {
        max_epochs: model.cap,
        stop: StopRule::default(),
        run_to_cap: false,
    };
    let objective = model.config.build(&objective_context).unwrap();
    let train = |hp: &Hyperparams, run_seed: u64, bound: Option<u32>| -> TrainOutcome {
        match objective.evaluate(hp, run_seed, bound) {
            Ok(Outcome::Train(o)) => o,
            _ => TrainOutcome {
                max_epochs: model.cap,
                ..TrainOutcome::default()
            },
        }
    };
    let mut seen: HashMap<String, f64> = HashMap::new();
    let mut best: Option<(f64, Hyperparams)> = None;
    let mut epochs = 0u64;
    'tune: while !optimizer.is_finished() {
        let batch = optimizer.ask().unwrap();
        let mut scores = Vec::with_capacity(batch.len());
        for c in &batch {
            if reevaluate && epochs >= epoch_budget {
                break 'tune;
            }
            let key = c.hyperparams.to_string();
            if let Some(&f) = seen.get(&key) {
                scores.push(f);
                continue;
            }
            let bound = c
                .must_beat
                .and_then(|b| fitness.epoch_bound(b, model.cap, 1));
            let first = train(
                &c.hyperparams,
                derive_seed(seed, "evaluation", c.index),
                bound,
            );
            epochs += u64::from(first.epochs_run());
            let mut f = fitness.score(std::slice::from_ref(&first));
            if reevaluate && best.as_ref().is_none_or(|(b, _)| f > *b) {
                let second = train(
                    &c.hyperparams,
                    derive_seed(seed, "second seed", c.index),
                    None,
                );
                epochs += u64::from(second.epochs_run());
                f = fitness.score(&[first, second]);
            }
            if best.as_ref().is_none_or(|(b, _)| f > *b) {
                best = Some((f, c.hyperparams.clone()));
            }
            seen.insert(key, f);
            scores.push(f);
        }
        optimizer.tell(&scores).unwrap();
    }
    let chosen = best.expect("a tune evaluates at least one candidate").1;
    (
        noise_free_epochs(model, &objective_context, &chosen),
        epochs,
    )
}

fn mean_interval(values: &[f64]) -> (f64, f64, f64) {
    let n = values.len() as f64;
    let mean = values.iter().sum::<f64>() / n;
    let var = values.iter().map(|v| (v - mean).powi(2)).sum::<f64>() / (n - 1.0);
    let half = 1.96 * (var / n).sqrt();
    (mean, mean - half, mean + half)
}

fn main() {
    println!("| model | fitness | tune | mean epochs [95 % CI] | tunes reaching | epochs trained per tune | P(re-evaluated better) |");
    println!("|---|---|---|---|---:|---:|---|");
    let fitnesses: [(&str, &dyn Fitness); 2] = [
        ("inverse_epochs", &InverseEpochs {}),
        ("graded_epochs", &GradedEpochs {}),
    ];
    for model in models() {
        for (name, fitness) in fitnesses {
            let once: Vec<(f64, u64)> = (0..SEEDS)
                .map(|s| tune(&model, fitness, 1_000 + s, false, 0))
                .collect();
            let again: Vec<(f64, u64)> = once
                .iter()
                .zip(0..SEEDS)
                .map(|(&(_, spent), s)| tune(&model, fitness, 1_000 + s, true, spent))
                .collect();
            let wins: Vec<f64> = once
                .iter()
                .zip(&again)
                .map(|(a, b)| match b.0.total_cmp(&a.0) {
                    std::cmp::Ordering::Less => 1.0,
                    std::cmp::Ordering::Equal => 0.5,
                    std::cmp::Ordering::Greater => 0.0,
                })
                .collect();
            let (p_win, p_low, p_high) = mean_interval(&wins);
            for (label, rows) in [("once", &once), ("re-evaluated", &again)] {
                let values: Vec<f64> = rows.iter().map(|r| r.0).collect();
                let (mean, low, high) = mean_interval(&values);
                let reaching = values
                    .iter()
                    .filter(|&&v| v <= f64::from(model.cap))
                    .count();
                let spent = rows.iter().map(|r| r.1).sum::<u64>() as f64 / SEEDS as f64;
                let p = if label == "once" {
                    String::new()
                } else {
                    format!("{p_win:.2} [{p_low:.2}, {p_high:.2}]")
                };
                println!(
                    "| {} | {name} | {label} | {mean:.2} [{low:.2}, {high:.2}] | {reaching}/{SEEDS} | {spent:.0} | {p} |",
                    model.name
                );
            }
        }
    }
}
