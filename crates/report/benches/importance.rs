//! fANOVA importances over a random forest at a large tune's size: 900 evaluations of 6
//! parameters (the paper's 30 × 30 GA), 64 trees.
//!
//! `cargo bench -p gadrl-report --bench importance`

use criterion::{criterion_group, criterion_main, Criterion};
use gadrl_report::importances;
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

fn bench(c: &mut Criterion) {
    let mut rng = ChaCha8Rng::seed_from_u64(4);
    let points: Vec<Vec<f64>> = (0..900)
        .map(|_| (0..6).map(|_| rng.gen::<f64>()).collect())
        .collect();
    let fitness: Vec<f64> = points
        .iter()
        .map(|p| (5.0 * p[0]).sin() + p[1] * p[2])
        .collect();
    let keys: Vec<String> = (0..6).map(|j| format!("x{j}")).collect();
    c.bench_function("importances 900 x 6, 64 trees", |b| {
        b.iter(|| importances(&keys, &points, &fitness, 1).expect("importances"));
    });
}

criterion_group! {
    name = benches;
    config = Criterion::default().sample_size(10);
    targets = bench
}
criterion_main!(benches);
