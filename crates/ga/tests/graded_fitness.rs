//! The graded fitness on a plateau: where most candidates never reach the target, the GA
//! that sees how close they came finds a reaching one sooner than the one that ties them.

mod common;

use common::context;
use gadrl_core::{
    Evaluation, Fitness, GradedEpochs, InverseEpochs, ObjectiveConfig, ObjectiveContext,
    OptimizerConfig, StopRule, TuneObserver, TuneRecorder, TuneSettings, TuneSummary, Tuner,
};
use gadrl_ga::{paper4, Decoding, GaConfig, SyntheticEpochsConfig};

/// Counts evaluations until the first that reached the target.
#[derive(Default)]
struct FirstReach {
    seen: usize,
    first: Option<usize>,
}

impl TuneObserver for FirstReach {
    fn on_evaluation(&mut self, e: &Evaluation, _summary: &TuneSummary) {
        self.seen += 1;
        if self.first.is_none() && e.epochs_to_target.is_some() {
            self.first = Some(self.seen);
        }
    }
}

const BUDGET: usize = 50;
const CAP: u32 = 30;

/// The evaluation (1-based) at which a 50-evaluation GA first found a candidate that
/// reaches the target of a plateau model, `BUDGET + 1` if none did.
fn first_reaching(fitness: Box<dyn Fitness>, seed: u64) -> usize {
    let ga = GaConfig {
        evaluations: Some(BUDGET),
        ..GaConfig::default()
    };
    let optimizer = ga
        .build(&context(paper4(), Decoding::Binary, seed))
        .unwrap();
    // 12 epochs at the optimum, 45 more per unit of squared distance: few candidates
    // reach the target within 30 epochs; their success still rises with closeness.
    let objective = SyntheticEpochsConfig {
        base_epochs: 12.0,
        epochs_per_unit: 45.0,
        ..SyntheticEpochsConfig::default()
    }
    .build(&ObjectiveContext {
        max_epochs: CAP,
        stop: StopRule::default(),
        run_to_cap: false,
    })
    .unwrap();
    let dir = tempfile::tempdir().unwrap();
    let mut recorder = TuneRecorder::create(dir.path()).unwrap();
    let mut tuner = Tuner::new(
        TuneSettings::in_code(seed, CAP),
        optimizer,
        objective,
        fitness,
        None,
    );
    let mut observer = FirstReach::default();
    tuner
        .run(
            &mut recorder,
            None,
            &mut observer,
            &gadrl_core::CancelFlag::new(),
        )
        .unwrap();
    assert_eq!(observer.seen, BUDGET, "seed {seed}");
    observer.first.unwrap_or(BUDGET + 1)
}

fn median(mut v: Vec<usize>) -> f64 {
    v.sort_unstable();
    let n = v.len();
    (v[(n - 1) / 2] + v[n / 2]) as f64 / 2.0
}

#[test]
fn on_a_plateau_the_graded_ga_reaches_the_target_sooner_over_tune_seeds() {
    let seeds = 0..10;
    let paper: Vec<usize> = seeds
        .clone()
        .map(|s| first_reaching(Box::new(InverseEpochs {}), s))
        .collect();
    let graded: Vec<usize> = seeds
        .map(|s| first_reaching(Box::new(GradedEpochs {}), s))
        .collect();
    eprintln!("first reaching evaluation, paper's fitness: {paper:?}; graded: {graded:?}");
    assert!(
        median(graded.clone()) < median(paper.clone()),
        "graded {graded:?} against the paper's {paper:?}"
    );
}
