//! The GA searches: OneMax, and the sphere against random search.

mod common;

use common::{bits_space, context, drive};
use gadrl_core::OptimizerConfig;
use gadrl_ga::{paper6, Decoding, GaConfig, RandomSearchConfig, Sphere, SphereConfig};

fn ones(c: &gadrl_core::Candidate) -> f64 {
    c.genome.as_ref().unwrap().count_ones() as f64
}

/// With the standard 1/L mutation rate. The paper's per-bit 0.1 flips ~6.6 of 66 bits per
/// child, which breaks near-optimal genomes faster than selection repairs them: measured, it
/// stalls at 62–65 ones after 3,000 evaluations on every seed.
#[test]
fn onemax_66_is_solved_within_1000_evaluations_on_4_of_5_seeds() {
    let ga = GaConfig {
        generations: 10_000,
        mutation_rate: 1.0 / 66.0,
        ..GaConfig::default()
    };
    let mut solved = 0;
    let mut used = Vec::new();
    for seed in 0..5 {
        let mut opt = ga
            .build(&context(bits_space(66), Decoding::Binary, seed))
            .unwrap();
        let (evaluations, best) = drive(opt.as_mut(), 1000, ones, |b| b >= 66.0);
        used.push((evaluations, best));
        if best >= 66.0 {
            solved += 1;
        }
    }
    assert!(solved >= 4, "solved {solved}/5: {used:?}");
}

#[test]
fn ga_beats_random_search_on_the_sphere() {
    let sphere = SphereConfig::default();
    let objective = Sphere::from_config(&sphere).unwrap();
    let f = |c: &gadrl_core::Candidate| -objective.distance(&c.hyperparams).unwrap();
    let (mut ga_total, mut rs_total) = (0.0, 0.0);
    for seed in 0..5 {
        let mut ga = GaConfig::default()
            .build(&context(paper6(), Decoding::Binary, seed))
            .unwrap();
        let (n, best) = drive(ga.as_mut(), 330, f, |_| false);
        assert!(n <= 330);
        ga_total -= best;
        let mut rs = RandomSearchConfig::default()
            .build(&context(paper6(), Decoding::Binary, seed))
            .unwrap();
        let (_, best) = drive(rs.as_mut(), 330, f, |_| false);
        rs_total -= best;
    }
    let (ga_mean, rs_mean) = (ga_total / 5.0, rs_total / 5.0);
    assert!(
        ga_mean < rs_mean,
        "GA mean distance {ga_mean} vs random search {rs_mean}"
    );
}
