//! One GA generation's operators on the paper's 66-bit genome: a steady-state generation
//! (select 5 pairs, cross, mutate, decode 10 children, replace), a generational one (29
//! children), and the three operators alone.

use std::sync::Arc;

use criterion::{black_box, criterion_group, criterion_main, Criterion};
use gadrl_core::{Encoding, Optimizer, OptimizerConfig, OptimizerContext};
use gadrl_ga::operators::{
    cumulative, flip_mutation, random_genome, select, slot_probabilities, uniform_crossover,
};
use gadrl_ga::{paper6, BinaryEncoding, Decoding, GaConfig, Scheme};
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;

fn fitness(c: &gadrl_core::Candidate) -> f64 {
    c.genome.as_ref().map_or(0.0, |g| g.count_ones() as f64)
}

fn ga_after_initial_population(scheme: Scheme) -> Box<dyn Optimizer> {
    let encoding: Arc<dyn Encoding> =
        Arc::new(BinaryEncoding::new(paper6(), Decoding::Binary).expect("paper6 is valid"));
    let config = GaConfig {
        scheme,
        generations: usize::MAX / 64,
        ..GaConfig::default()
    };
    let mut ga = config
        .build(&OptimizerContext {
            space: paper6(),
            encoding,
            seed: 0,
            keep: 1,
            initial: Vec::new(),
        })
        .expect("default GA builds");
    let initial = ga.ask().expect("ask");
    let f: Vec<f64> = initial.iter().map(fitness).collect();
    ga.tell(&f).expect("tell");
    ga
}

fn generation(c: &mut Criterion) {
    for (name, scheme) in [
        ("steady_state_generation", Scheme::SteadyState),
        ("generational_generation", Scheme::Generational),
    ] {
        let mut ga = ga_after_initial_population(scheme);
        c.bench_function(name, |b| {
            b.iter(|| {
                let children = ga.ask().expect("ask");
                let f: Vec<f64> = children.iter().map(fitness).collect();
                ga.tell(black_box(&f)).expect("tell");
            })
        });
    }
}

fn operators(c: &mut Criterion) {
    let mut rng = ChaCha8Rng::seed_from_u64(1);
    let population: Vec<_> = (0..30).map(|_| random_genome(&mut rng, 66)).collect();
    let fit: Vec<f64> = population.iter().map(|g| g.count_ones() as f64).collect();
    c.bench_function("rank_select_10_parents", |b| {
        b.iter(|| {
            let cum = cumulative(&slot_probabilities(&fit, 1.5));
            (0..10).map(|_| select(&mut rng, &cum)).sum::<usize>()
        })
    });
    c.bench_function("uniform_crossover_66", |b| {
        b.iter(|| uniform_crossover(&mut rng, &population[0], &population[1]))
    });
    let mut g = population[2].clone();
    c.bench_function("flip_mutation_66", |b| {
        b.iter(|| flip_mutation(&mut rng, black_box(&mut g), 0.1))
    });
}

criterion_group!(benches, generation, operators);
criterion_main!(benches);
