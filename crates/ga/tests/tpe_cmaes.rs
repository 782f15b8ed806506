//! TPE and CMA-ES: better than random search where there is something to find, resumable to
//! the same records, and pruning exactly against the k-th best told.

mod common;
use common::CancelAfter;

use std::sync::Arc;

use gadrl_core::{
    CancelFlag, Encoding, Evaluation, MemoryRecorder, Optimizer, OptimizerConfig, OptimizerContext,
    Resumed,
};
use gadrl_ga::{
    paper6, synthetic_tuner, BinaryEncoding, CmaesConfig, Decoding, RandomSearchConfig, Sphere,
    SphereConfig, TpeConfig,
};

fn build(config: &dyn OptimizerConfig, seed: u64, keep: usize) -> Box<dyn Optimizer> {
    let space = paper6();
    let encoding: Arc<dyn Encoding> =
        Arc::new(BinaryEncoding::new(space.clone(), Decoding::Binary).unwrap());
    config
        .build(&OptimizerContext {
            space,
            encoding,
            seed,
            keep,
            initial: Vec::new(),
        })
        .unwrap()
}

fn tpe(evaluations: usize) -> TpeConfig {
    TpeConfig {
        evaluations,
        ..TpeConfig::default()
    }
}

fn cmaes(evaluations: usize) -> CmaesConfig {
    CmaesConfig {
        evaluations,
        ..CmaesConfig::default()
    }
}

fn random(evaluations: usize) -> RandomSearchConfig {
    RandomSearchConfig {
        evaluations,
        batch: 10,
    }
}

/// The best fitness (minus the distance to the sphere's centre) after the whole budget.
fn best_on_sphere(config: &dyn OptimizerConfig, seed: u64) -> f64 {
    let sphere = Sphere::from_config(&SphereConfig::default()).unwrap();
    let mut opt = build(config, seed, 1);
    while !opt.is_finished() {
        let batch = opt.ask().unwrap();
        let f: Vec<f64> = batch
            .iter()
            .map(|c| -sphere.distance(&c.hyperparams).unwrap())
            .collect();
        opt.tell(&f).unwrap();
    }
    opt.best().unwrap().fitness
}

fn median(mut v: Vec<f64>) -> f64 {
    v.sort_by(|a, b| a.total_cmp(b));
    (v[v.len() / 2] + v[(v.len() - 1) / 2]) / 2.0
}

#[test]
fn on_the_sphere_tpe_and_cmaes_beat_random_search_after_100_over_20_seeds() {
    let seeds = 0..20u64;
    let rs = median(
        seeds
            .clone()
            .map(|s| best_on_sphere(&random(100), s))
            .collect(),
    );
    let t = median(
        seeds
            .clone()
            .map(|s| best_on_sphere(&tpe(100), s))
            .collect(),
    );
    let c = median(
        seeds
            .clone()
            .map(|s| best_on_sphere(&cmaes(100), s))
            .collect(),
    );
    let multivariate = TpeConfig {
        multivariate: true,
        ..tpe(100)
    };
    let m = median(seeds.map(|s| best_on_sphere(&multivariate, s)).collect());
    eprintln!(
        "median best after 100: random {rs:.5}, tpe {t:.5}, multivariate tpe {m:.5}, cmaes {c:.5}"
    );
    assert!(t > rs, "tpe {t} vs random {rs}");
    assert!(m > rs, "multivariate tpe {m} vs random {rs}");
    assert!(c > rs, "cmaes {c} vs random {rs}");
}

/// The best fitness of a 330-evaluation tune of `config` on `synthetic_epochs`.
fn best_on_synthetic(config: &dyn OptimizerConfig, seed: u64) -> f64 {
    let mut rec = MemoryRecorder::default();
    synthetic_tuner(config, seed)
        .unwrap()
        .run(&mut rec, None, &mut (), &CancelFlag::new())
        .unwrap();
    rec.evaluations
        .iter()
        .map(|e| e.fitness)
        .fold(f64::NEG_INFINITY, f64::max)
}

#[test]
fn on_synthetic_epochs_each_finds_the_optimum_region() {
    // E = 5 + 4·Σ((x − optimum)/width)² + jitter: the region is within 10 epochs, where
    // random search's 330 points do not come (19–25 epochs on these seeds).
    for seed in 0..5 {
        let random = best_on_synthetic(&random(330), seed);
        for (name, config) in [
            ("tpe", Box::new(tpe(330)) as Box<dyn OptimizerConfig>),
            ("cmaes", Box::new(cmaes(330))),
        ] {
            let best = best_on_synthetic(config.as_ref(), seed);
            eprintln!(
                "seed {seed}: {name} {:.0} epochs, random {:.0}",
                1.0 / best,
                1.0 / random
            );
            assert!(
                best >= 0.1,
                "{name} seed {seed}: best {} epochs",
                1.0 / best
            );
            assert!(best > random, "{name} seed {seed}");
        }
    }
}

#[test]
fn a_killed_and_resumed_tune_records_what_an_uninterrupted_one_does() {
    let key = |e: &Evaluation| {
        (
            e.index,
            e.hyperparams.to_string(),
            e.status.clone(),
            e.fitness,
            e.epochs_trained,
            e.cached_of,
        )
    };
    for config in [
        Box::new(tpe(80)) as Box<dyn OptimizerConfig>,
        Box::new(cmaes(80)),
    ] {
        let mut whole = MemoryRecorder::default();
        synthetic_tuner(config.as_ref(), 3)
            .unwrap()
            .run(&mut whole, None, &mut (), &CancelFlag::new())
            .unwrap();
        assert_eq!(whole.evaluations.len(), 80);
        for after in [17, 43] {
            let flag = CancelFlag::new();
            let mut observer = CancelAfter {
                after,
                seen: 0,
                flag: flag.clone(),
            };
            let mut first = MemoryRecorder::default();
            let mut t = synthetic_tuner(config.as_ref(), 3).unwrap();
            assert!(t.run(&mut first, None, &mut observer, &flag).is_err());
            // Through JSON, as state.json holds it.
            let state =
                serde_json::from_str(&serde_json::to_string(&first.state).unwrap()).unwrap();
            let resumed: Resumed = (state, first.evaluations.clone());
            let mut second = MemoryRecorder {
                evaluations: first.evaluations.clone(),
                ..MemoryRecorder::default()
            };
            synthetic_tuner(config.as_ref(), 3)
                .unwrap()
                .run(&mut second, Some(resumed), &mut (), &CancelFlag::new())
                .unwrap();
            let a: Vec<_> = whole.evaluations.iter().map(key).collect();
            let b: Vec<_> = second.evaluations.iter().map(key).collect();
            assert_eq!(a, b, "{config:?} cancelled after {after}");
        }
    }
}

#[test]
fn the_bound_of_each_is_its_ranks_best_told_recomputed_by_brute_force() {
    for keep in [1, 3, 15] {
        // TPE: the max(keep, γ(120) = 12)-th best; CMA-ES with pruning: the keep-th.
        for (config, rank) in [
            (Box::new(tpe(120)) as Box<dyn OptimizerConfig>, keep.max(12)),
            (
                Box::new(CmaesConfig {
                    prune: true,
                    ..cmaes(120)
                }),
                keep,
            ),
        ] {
            let mut opt = build(config.as_ref(), 8, keep);
            // Every point told with its fitness, first told first (a repeated point counts once).
            let mut told: Vec<(String, f64)> = Vec::new();
            let mut bounded = 0;
            while !opt.is_finished() {
                let batch = opt.ask().unwrap();
                let mut distinct: Vec<f64> = Vec::new();
                let mut seen = std::collections::BTreeSet::new();
                for (point, f) in &told {
                    if f.is_finite() && seen.insert(point.clone()) {
                        distinct.push(*f);
                    }
                }
                distinct.sort_by(|a, b| b.total_cmp(a));
                let expected = distinct.get(rank - 1).copied();
                for c in &batch {
                    assert_eq!(c.must_beat, expected, "{config:?} keep {keep} #{}", c.index);
                    bounded += usize::from(c.must_beat.is_some());
                }
                // Coarse (ties) and every 9th failed.
                let f: Vec<f64> = batch
                    .iter()
                    .map(|c| {
                        if c.index % 9 == 4 {
                            f64::NEG_INFINITY
                        } else {
                            let g = c.hyperparams.get_f64("gamma").unwrap();
                            1.0 / (1.0 + (20.0 * (g - 0.95).abs()).round())
                        }
                    })
                    .collect();
                opt.tell(&f).unwrap();
                told.extend(batch.iter().map(|c| c.hyperparams.to_string()).zip(f));
            }
            assert!(bounded > 40, "{config:?}: {bounded} bounded");
        }
    }
    // Without `prune`, CMA-ES bounds nothing.
    let mut opt = build(&cmaes(30), 8, 1);
    while !opt.is_finished() {
        let batch = opt.ask().unwrap();
        assert!(batch.iter().all(|c| c.must_beat.is_none()));
        opt.tell(&vec![0.5; batch.len()]).unwrap();
    }
}

/// Asks and tells to the end; `pruned` tells a candidate that does not beat its bar the bar
/// itself, as a pruned run scores. Returns every asked point.
fn points_asked(config: &dyn OptimizerConfig, seed: u64, pruned: bool) -> (Vec<String>, usize) {
    let sphere = Sphere::from_config(&SphereConfig::default()).unwrap();
    let mut opt = build(config, seed, 1);
    let mut asked = Vec::new();
    let mut cut = 0;
    while !opt.is_finished() {
        let batch = opt.ask().unwrap();
        let f: Vec<f64> = batch
            .iter()
            .map(|c| {
                let f = -sphere.distance(&c.hyperparams).unwrap();
                match c.must_beat {
                    Some(bar) if pruned && f <= bar => {
                        cut += 1;
                        bar
                    }
                    _ => f,
                }
            })
            .collect();
        opt.tell(&f).unwrap();
        asked.extend(batch.iter().map(|c| c.hyperparams.to_string()));
    }
    (asked, cut)
}

#[test]
fn tpes_pruning_changes_nothing_it_asks() {
    for seed in 0..3 {
        let (whole, _) = points_asked(&tpe(150), seed, false);
        let (pruned, cut) = points_asked(&tpe(150), seed, true);
        assert!(cut > 20, "seed {seed}: only {cut} pruned");
        assert_eq!(whole, pruned, "seed {seed}");
    }
}
