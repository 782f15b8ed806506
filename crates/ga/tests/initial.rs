//! Initial sets (`OptimizerContext::initial`): every optimizer asks them first, on the
//! space's grid and inside its budget, and a tune that starts from a set reaching the target
//! never chooses one that does not.

mod common;

use std::collections::HashMap;
use std::sync::Arc;

use common::drive_all as drive;

use gadrl_core::seeds::derive_seed;
use gadrl_core::{
    Encoding, Fitness, GradedEpochs, Hyperparams, InverseEpochs, ObjectiveConfig, ObjectiveContext,
    Optimizer, OptimizerConfig, OptimizerContext, Outcome, StopRule,
};
use gadrl_ga::{
    paper4, BinaryEncoding, CmaesConfig, Decoding, GaConfig, RandomSearchConfig, Scheme,
    SyntheticEpochsConfig, TpeConfig,
};

fn optimizers(evaluations: usize) -> Vec<(&'static str, Box<dyn OptimizerConfig>)> {
    vec![
        (
            "ga",
            Box::new(GaConfig {
                evaluations: Some(evaluations),
                ..GaConfig::default()
            }),
        ),
        (
            "ga async",
            Box::new(GaConfig {
                scheme: Scheme::SteadyStateAsync,
                evaluations: Some(evaluations),
                ..GaConfig::default()
            }),
        ),
        (
            "random search",
            Box::new(RandomSearchConfig {
                evaluations,
                batch: 4,
            }),
        ),
        (
            "tpe",
            Box::new(TpeConfig {
                evaluations,
                batch: 4,
                ..TpeConfig::default()
            }),
        ),
        (
            "cmaes",
            Box::new(CmaesConfig {
                evaluations,
                ..CmaesConfig::default()
            }),
        ),
    ]
}

fn build(config: &dyn OptimizerConfig, initial: Vec<Hyperparams>, seed: u64) -> Box<dyn Optimizer> {
    let space = paper4();
    let encoding = Arc::new(BinaryEncoding::new(space.clone(), Decoding::Binary).unwrap());
    config
        .build(&OptimizerContext {
            space,
            encoding,
            seed,
            keep: 1,
            initial,
        })
        .unwrap()
}

fn set(polyak: f64, gamma: f64, random_eps: f64, noise_eps: f64) -> Hyperparams {
    [
        ("polyak", polyak),
        ("gamma", gamma),
        ("random_eps", random_eps),
        ("noise_eps", noise_eps),
    ]
    .into_iter()
    .collect()
}

#[test]
fn every_optimizer_asks_the_initial_sets_first_on_the_grid_within_its_budget() {
    let space = paper4();
    let encoding = BinaryEncoding::new(space.clone(), Decoding::Binary).unwrap();
    // Between the grid's values (and one above a range): put on the grid as encode does.
    let initial = vec![
        set(0.95, 0.98, 0.3, 0.2),
        set(0.123_456, 1.5, 0.000_3, 0.777_77),
    ];
    let on_grid: Vec<Hyperparams> = initial
        .iter()
        .map(|hp| encoding.decode(&encoding.encode(hp).unwrap()).unwrap())
        .collect();
    assert_ne!(on_grid[1], initial[1], "the second set lies off the grid");
    for (name, config) in optimizers(30) {
        let (asked, _) = drive(build(config.as_ref(), initial.clone(), 5), |c| {
            c.hyperparams.get_f64("gamma").unwrap()
        });
        assert_eq!(
            asked.len(),
            30,
            "{name}: the initial sets count in the budget"
        );
        for (c, want) in asked.iter().zip(&on_grid) {
            for key in ["polyak", "gamma", "random_eps", "noise_eps"] {
                let (got, want) = (
                    c.hyperparams.get_f64(key).unwrap(),
                    want.get_f64(key).unwrap(),
                );
                assert!(
                    (got - want).abs() < 1e-9,
                    "{name} #{}: {key} {got} vs {want}",
                    c.index
                );
            }
        }
        // Without them the first asks are the optimizer's own.
        let (plain, _) = drive(build(config.as_ref(), Vec::new(), 5), |c| {
            c.hyperparams.get_f64("gamma").unwrap()
        });
        assert_ne!(plain[0].hyperparams, asked[0].hyperparams, "{name}");
    }
    // More sets than the GA's population is an error naming the key.
    let many = vec![set(0.5, 0.5, 0.5, 0.5); 7];
    let ga = GaConfig {
        evaluations: Some(50),
        ..GaConfig::default()
    };
    let err = ga
        .build(&OptimizerContext {
            space: space.clone(),
            encoding: Arc::new(encoding),
            seed: 0,
            keep: 1,
            initial: many,
        })
        .err()
        .unwrap();
    assert!(err.to_string().contains("initial"), "{err}");
}

#[test]
fn a_tune_started_from_a_reaching_set_never_chooses_one_that_does_not() {
    // A plateau where few sets reach the target in 30 epochs; the start reaches it.
    let model = SyntheticEpochsConfig {
        base_epochs: 12.0,
        epochs_per_unit: 45.0,
        ..SyntheticEpochsConfig::default()
    };
    let context = ObjectiveContext {
        max_epochs: 30,
        stop: StopRule::default(),
        run_to_cap: false,
    };
    let objective = model.build(&context).unwrap();
    let start = set(0.9, 0.95, 0.2, 0.3);
    let fitnesses: [(&str, &dyn Fitness); 2] = [
        ("inverse_epochs", &InverseEpochs {}),
        ("graded_epochs", &GradedEpochs {}),
    ];
    for (fname, fitness) in fitnesses {
        for (name, config) in optimizers(20) {
            for seed in 0..5 {
                let mut reached: HashMap<String, bool> = HashMap::new();
                let (asked, opt) = drive(build(config.as_ref(), vec![start.clone()], seed), |c| {
                    let run = derive_seed(seed, "evaluation", c.index);
                    let Outcome::Train(o) = objective.evaluate(&c.hyperparams, run, None).unwrap()
                    else {
                        unreachable!()
                    };
                    reached.insert(c.hyperparams.to_string(), o.epochs_to_target.is_some());
                    fitness.score(&[o])
                });
                assert!(
                    reached[&asked[0].hyperparams.to_string()],
                    "the start reaches"
                );
                let best = opt.best().unwrap();
                assert!(
                    reached[&best.hyperparams.to_string()],
                    "{name}, {fname}, seed {seed}: chose {} that never reached",
                    best.hyperparams
                );
            }
        }
    }
}
