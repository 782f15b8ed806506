//! Steady-state and generational schemes, the genome cache, and exact pruning.

mod common;

use std::sync::atomic::{AtomicUsize, Ordering};

use common::{bits_space, context, tune};
use gadrl_core::{
    Hyperparams, InverseEpochs, Objective, ObjectiveConfig, ObjectiveContext, ObjectiveError,
    OptimizerConfig, Outcome, SearchSpace,
};
use gadrl_ga::{paper6, Decoding, GaConfig, Scheme, SyntheticEpochsConfig};

/// A fitness that depends on the genome only through a hash: no structure to exploit, so
/// the schemes' bookkeeping is what is tested.
fn noisy(c: &gadrl_core::Candidate) -> f64 {
    let g = c.genome.as_ref().unwrap().to_string();
    (gadrl_core::seeds::derive_seed(1, &g, 0) % 1000) as f64
}

#[test]
fn steady_state_never_loses_the_best() {
    let config = GaConfig {
        generations: 40,
        ..GaConfig::default()
    };
    let mut opt = config
        .build(&context(paper6(), Decoding::Binary, 3))
        .unwrap();
    let mut best_so_far = f64::NEG_INFINITY;
    loop {
        let batch = opt.ask().unwrap();
        if batch.is_empty() {
            break;
        }
        let fitness: Vec<f64> = batch.iter().map(noisy).collect();
        best_so_far = fitness.iter().copied().fold(best_so_far, f64::max);
        opt.tell(&fitness).unwrap();
        let pop_best = opt
            .population()
            .iter()
            .map(|m| m.fitness)
            .fold(f64::NEG_INFINITY, f64::max);
        assert_eq!(pop_best, best_so_far, "the population lost its best");
        assert_eq!(opt.best().unwrap().fitness, best_so_far);
    }
    assert!(opt.is_finished());
}

#[test]
fn generational_keeps_its_elites() {
    let config = GaConfig {
        scheme: Scheme::Generational,
        elites: 3,
        generations: 10,
        ..GaConfig::default()
    };
    let mut opt = config
        .build(&context(paper6(), Decoding::Binary, 5))
        .unwrap();
    let mut asked = 0;
    let mut previous: Vec<gadrl_core::Scored> = Vec::new();
    loop {
        let batch = opt.ask().unwrap();
        if batch.is_empty() {
            break;
        }
        asked += batch.len();
        let fitness: Vec<f64> = batch.iter().map(noisy).collect();
        opt.tell(&fitness).unwrap();
        let population = opt.population();
        assert_eq!(population.len(), 30);
        if !previous.is_empty() {
            previous.sort_by(|a, b| b.fitness.total_cmp(&a.fitness));
            for elite in &previous[..3] {
                assert!(
                    population.iter().any(|m| m.index == elite.index),
                    "elite #{} was dropped",
                    elite.index
                );
            }
            // Everyone else is new.
            let carried = population
                .iter()
                .filter(|m| previous.iter().any(|p| p.index == m.index))
                .count();
            assert_eq!(carried, 3);
        }
        previous = population;
    }
    assert_eq!(asked, 30 + 9 * 27);
}

/// Counts its calls; fitness = number of ones.
#[derive(Debug, Default, serde::Serialize, serde::Deserialize)]
struct CountingOnes {
    #[serde(skip)]
    calls: std::sync::Arc<AtomicUsize>,
}

struct CountingObjective(std::sync::Arc<AtomicUsize>);

impl Objective for CountingObjective {
    fn evaluate(
        &self,
        hp: &Hyperparams,
        _: u64,
        _: Option<u32>,
    ) -> Result<Outcome, ObjectiveError> {
        self.0.fetch_add(1, Ordering::SeqCst);
        Ok(Outcome::Value(
            hp.iter().map(|(_, v)| v.as_f64().unwrap()).sum(),
        ))
    }
}

#[typetag::serde(name = "test_counting_ones")]
impl ObjectiveConfig for CountingOnes {
    fn build(&self, _: &ObjectiveContext) -> Result<Box<dyn Objective>, gadrl_core::ConfigError> {
        Ok(Box::new(CountingObjective(self.calls.clone())))
    }
    fn validate(&self, _: &SearchSpace) -> Result<(), gadrl_core::ConfigError> {
        Ok(())
    }
}

#[test]
fn a_duplicate_genome_costs_no_evaluation() {
    // Six bits: 64 genomes, so a 330-candidate GA must repeat itself.
    let objective = CountingOnes::default();
    let calls = objective.calls.clone();
    let (summary, _) = tune(
        &GaConfig::default(),
        &objective,
        Box::new(InverseEpochs {}),
        bits_space(6),
        0,
        50,
    );
    let calls = calls.load(Ordering::SeqCst) as u64;
    assert_eq!(summary.cost.evaluations, 330);
    assert!(summary.cost.cache_hits > 200, "{summary:?}");
    assert!(
        calls <= 64,
        "{calls} objective calls for at most 64 genomes"
    );
    assert_eq!(calls, summary.cost.evaluated);
    assert_eq!(summary.cost.evaluated + summary.cost.cache_hits, 330);
}

#[test]
fn pruning_changes_no_result_and_saves_epochs() {
    let objective = SyntheticEpochsConfig::default();
    for seed in 0..5 {
        let run = |prune| {
            let ga = GaConfig {
                prune,
                ..GaConfig::default()
            };
            tune(
                &ga,
                &objective,
                Box::new(InverseEpochs {}),
                paper6(),
                seed,
                50,
            )
        };
        let (pruned, pruned_pop) = run(true);
        let (full, full_pop) = run(false);
        let strip = |pop: &[gadrl_core::Scored]| {
            pop.iter()
                .map(|m| (m.index, m.genome.clone(), m.fitness))
                .collect::<Vec<_>>()
        };
        assert_eq!(
            strip(&pruned_pop),
            strip(&full_pop),
            "seed {seed}: populations differ"
        );
        let (pb, fb) = (pruned.best.unwrap(), full.best.unwrap());
        assert_eq!(
            (pb.index, pb.genome, pb.fitness),
            (fb.index, fb.genome, fb.fitness)
        );
        assert!(pruned.cost.pruned > 0, "seed {seed}: nothing was pruned");
        assert!(
            pruned.cost.epochs_trained < full.cost.epochs_trained,
            "seed {seed}: {} epochs with pruning vs {} without",
            pruned.cost.epochs_trained,
            full.cost.epochs_trained
        );
        assert_eq!(full.cost.pruned, 0);
    }
}
