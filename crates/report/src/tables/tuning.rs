//! The tunes' rows: the searched keys, the chosen candidate, the re-evaluated candidates and
//! what each tune cost.

use std::collections::BTreeMap;

use gadrl_core::{CostCounters, EvalStatus, Evaluation};
use gadrl_study::layout::{MethodEntry, TuneEntry};

use super::{ChoiceRow, CostRow, HyperparamRow, ReevaluationRow};
use crate::study::{Study, TuneData};

/// Every tune's rows of the four tuning tables.
#[derive(Debug, Default)]
pub(super) struct TuningRows {
    /// Searched keys: default against chosen, per tune.
    pub(super) hyperparams: Vec<HyperparamRow>,
    /// Per tune: the chosen candidate.
    pub(super) choices: Vec<ChoiceRow>,
    /// Every re-evaluated candidate.
    pub(super) reevaluations: Vec<ReevaluationRow>,
    /// Per tune: what it cost.
    pub(super) costs: Vec<CostRow>,
}

impl Study {
    /// The rows of every tune of a method the manifest tunes.
    pub(super) fn tuning_rows(&self) -> TuningRows {
        let mut rows = TuningRows::default();
        for tune in &self.tunes {
            let Some(method) = self.manifest.methods.iter().find(|m| m.name == tune.method) else {
                continue;
            };
            let Some(entry) = &method.tune else {
                continue;
            };
            rows.hyperparams
                .extend(hyperparam_rows(tune, method, entry));
            rows.choices.push(choice_row(tune, entry));
            rows.reevaluations.extend(reevaluation_rows(tune));
            rows.costs
                .push(cost_row(tune, &entry.optimizer, entry.max_epochs));
        }
        rows
    }
}

/// Each key `entry` searches: `method`'s default and the value `tune` chose.
fn hyperparam_rows<'a>(
    tune: &'a TuneData,
    method: &'a MethodEntry,
    entry: &'a TuneEntry,
) -> impl Iterator<Item = HyperparamRow> + 'a {
    entry.keys.iter().map(move |key| HyperparamRow {
        method: tune.method.clone(),
        tuned_on: tune.task.clone(),
        key: key.clone(),
        default: method.defaults.get(key).cloned(),
        chosen: tune
            .chosen
            .as_ref()
            .and_then(|c| c.hyperparams.get(key).cloned()),
    })
}

/// The candidate `tune` chose, with its fitness in the tune and re-evaluated.
fn choice_row(tune: &TuneData, entry: &TuneEntry) -> ChoiceRow {
    let chosen = tune.chosen.as_ref();
    ChoiceRow {
        method: tune.method.clone(),
        tuned_on: tune.task.clone(),
        optimizer: entry.optimizer.clone(),
        index: chosen.map(|c| c.index),
        tune_fitness: chosen.map(|c| c.tune_fitness),
        reevaluated_fitness: chosen.and_then(|c| {
            c.reevaluated
                .iter()
                .find(|r| r.index == c.index)
                .map(|r| r.fitness)
        }),
        reevaluated: chosen.map_or(0, |c| c.reevaluated.len()),
        any_reached: tune
            .evaluations
            .iter()
            .any(|e| e.epochs_to_target.is_some()),
    }
}

/// Every candidate `tune` re-evaluated before choosing (none before `chosen.json`).
fn reevaluation_rows(tune: &TuneData) -> Vec<ReevaluationRow> {
    let Some(c) = &tune.chosen else {
        return Vec::new();
    };
    c.reevaluated
        .iter()
        .map(|r| ReevaluationRow {
            method: tune.method.clone(),
            tuned_on: tune.task.clone(),
            index: r.index,
            chosen: r.index == c.index,
            tune_fitness: r.tune_fitness,
            fitness: r.fitness,
            seeds: r.seeds.clone(),
            epochs_to_target: r.epochs_to_target.clone(),
        })
        .collect()
}

/// Epochs a pruned record did not train: per run that never reached the target, the cap
/// minus the epochs it ran; without per-seed runs, `(cap − at)` per seed.
fn pruned_saving(e: &Evaluation, at: u32, max_epochs: u32) -> u64 {
    if e.runs.is_empty() {
        let seeds = e.seeds.len().max(1) as u64;
        return u64::from(max_epochs.saturating_sub(at)) * seeds;
    }
    e.runs
        .iter()
        .filter(|r| r.epochs_to_target.is_none())
        .map(|r| u64::from(max_epochs.saturating_sub(r.success.len() as u32)))
        .sum()
}

/// What `tune` cost, and the epochs pruning and the cache saved.
fn cost_row(tune: &TuneData, optimizer: &str, max_epochs: u32) -> CostRow {
    let by_index: BTreeMap<u64, &Evaluation> =
        tune.evaluations.iter().map(|e| (e.index, e)).collect();
    let mut counted = CostCounters::default();
    let (mut pruned, mut cached) = (0, 0);
    for e in &tune.evaluations {
        counted.count(e);
        match (e.cached_of, &e.status) {
            (Some(source), _) => {
                cached += by_index
                    .get(&source)
                    .map_or(0, |s| u64::from(s.epochs_trained));
            }
            (None, EvalStatus::Pruned { at }) => pruned += pruned_saving(e, *at, max_epochs),
            (None, _) => {}
        }
    }
    CostRow {
        method: tune.method.clone(),
        tuned_on: tune.task.clone(),
        optimizer: optimizer.to_string(),
        counters: tune.best.as_ref().map_or(counted, |b| b.cost.clone()),
        epochs_saved_pruned: pruned,
        epochs_saved_cached: cached,
        core_hours: tune.evaluations.iter().map(|e| e.wall_s).sum::<f64>() / 3600.0,
    }
}
