//! A GA given a budget instead of a shape: the rule's shapes and an exact count of
//! evaluations, for both steady-state schemes.

mod common;

use common::context;
use gadrl_core::{ConfigError, OptimizerConfig};
use gadrl_ga::{paper4, Decoding, GaConfig, GaShape, Scheme};

#[test]
fn the_rule_gives_small_populations_and_exactly_the_budget() {
    let shape = |population, generations, children| GaShape {
        population,
        generations,
        children,
    };
    // P* = max(6, round(0.6 √N)), C = max(2, round(P* / 3)), G = max(1, ⌊(N − P*) / C⌋),
    // P = N − G·C.
    assert_eq!(GaShape::for_budget(50), shape(6, 22, 2));
    assert_eq!(GaShape::for_budget(100), shape(6, 47, 2));
    assert_eq!(GaShape::for_budget(330), shape(14, 79, 4));
    assert_eq!(GaShape::for_budget(1_000), shape(22, 163, 6));
    assert_eq!(GaShape::for_budget(5), shape(3, 1, 2));
    assert_eq!(GaShape::for_budget(4), shape(2, 1, 2));
    // Around another population: the paper's 30 × 30 at its 330.
    assert_eq!(GaShape::around(330, 30), shape(30, 30, 10));
    for n in 4..2_000 {
        let s = GaShape::for_budget(n);
        assert_eq!(s.population + s.generations * s.children, n, "budget {n}");
        assert!(
            s.population >= 2 && s.children >= 2 && s.generations >= 1,
            "budget {n}: {s:?}"
        );
    }
}

/// Every candidate asked until the GA is finished, each told a fitness.
fn asked(config: &GaConfig) -> usize {
    let opt = config
        .build(&context(paper4(), Decoding::Binary, 11))
        .unwrap();
    common::drive_all(opt, |c| (c.index % 7) as f64).0.len()
}

#[test]
fn a_ga_given_only_evaluations_runs_exactly_that_many() {
    for scheme in [Scheme::SteadyState, Scheme::SteadyStateAsync] {
        for n in [4, 17, 50, 73, 100] {
            let config = GaConfig {
                scheme,
                evaluations: Some(n),
                ..GaConfig::default()
            };
            assert_eq!(config.max_candidates(&paper4()), Some(n as u64));
            assert_eq!(asked(&config), n, "{scheme:?}, {n} evaluations");
        }
    }
}

#[test]
fn a_budget_beside_a_shape_or_on_the_generational_scheme_names_the_key() {
    let error = |config: GaConfig| -> ConfigError { config.validate().unwrap_err() };
    let both = error(GaConfig {
        evaluations: Some(50),
        population: 10,
        ..GaConfig::default()
    });
    assert_eq!(both.path, "evaluations");
    assert!(both.to_string().contains("population"), "{both}");
    let generational = error(GaConfig {
        scheme: Scheme::Generational,
        evaluations: Some(50),
        ..GaConfig::default()
    });
    assert!(
        generational.to_string().contains("generational"),
        "{generational}"
    );
    let tiny = error(GaConfig {
        evaluations: Some(3),
        ..GaConfig::default()
    });
    assert!(tiny.to_string().contains("at least 4"), "{tiny}");
}
