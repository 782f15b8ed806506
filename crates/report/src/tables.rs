//! The report's tables, computed from a loaded [`Study`] without touching files.

use std::collections::{BTreeMap, BTreeSet};

use gadrl_core::{CostCounters, EvalStatus, Evaluation};
use serde_json::Value;

use crate::measures::{at_cap, at_target, at_target_on, AtTarget, Measure, PaperUnits};
use crate::stats::{self, Interval};
use crate::study::{RunState, Study, TuneData};

/// Every table of a report.
#[derive(Debug, Clone)]
pub struct Tables {
    /// One row per final run, with its measures recomputed from `progress.csv`.
    pub runs: Vec<RunRow>,
    /// The four measures, each per (task, method).
    pub measures: Vec<MeasureTable>,
    /// The four measures again in the paper's units and statistic, per (task, method).
    pub paper: Vec<PaperUnitsTable>,
    /// Per method over all tasks: the IQM of epochs to target ÷ the cap.
    pub aggregate: Vec<AggregateRow>,
    /// Searched keys: default against chosen, per tune.
    pub hyperparams: Vec<HyperparamRow>,
    /// Per tune: the chosen candidate and its fitness, tuned and re-evaluated.
    pub choices: Vec<ChoiceRow>,
    /// Every re-evaluated candidate of every tune.
    pub reevaluations: Vec<ReevaluationRow>,
    /// Per tune: what it cost.
    pub costs: Vec<CostRow>,
    /// Inconsistencies found while computing (shown in the report).
    pub warnings: Vec<String>,
}

/// What one final run came to.
#[derive(Debug, Clone, PartialEq)]
pub enum RunResult {
    /// The stop rule held; the measures at its first epoch.
    Reached(AtTarget),
    /// Finished without the stop rule ever holding.
    Never {
        /// Epochs it ran.
        epochs_run: u32,
    },
    /// `failed.json`, with its reason.
    Failed(String),
    /// No result yet.
    Missing,
}

/// One final run.
#[derive(Debug, Clone, PartialEq)]
pub struct RunRow {
    /// Method name.
    pub method: String,
    /// Task name.
    pub task: String,
    /// Seed.
    pub seed: u64,
    /// Its result.
    pub result: RunResult,
    /// Its measures at its last epoch (the cap, for a finished run), if it has rows.
    pub cap: Option<AtTarget>,
    /// The run as the paper counted it, if it finished.
    pub paper: Option<PaperRun>,
}

/// A finished run in the paper's units, judged on the paper's success signal.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PaperRun {
    /// Whether the task's stop rule held on that signal.
    pub reached: bool,
    /// Episodes, seconds, env steps and epochs in the paper's units, at the target — or at
    /// the cap for a run that never reached it (the paper's tables entered those at the cap).
    pub values: [f64; 4],
}

/// One (task, method) cell of a measure table, over that pair's final seeds.
#[derive(Debug, Clone, PartialEq)]
pub struct Cell {
    /// Task name.
    pub task: String,
    /// Method name.
    pub method: String,
    /// Runs that finished (reached or not): the `n runs`.
    pub finished: usize,
    /// Of those, runs that reached the target.
    pub reached: usize,
    /// Failed units: seed and reason.
    pub failed: Vec<(u64, String)>,
    /// Seeds with no result.
    pub missing: Vec<u64>,
    /// Mean over the runs that reached the target.
    pub mean: Option<f64>,
    /// Sample standard deviation over the runs that reached the target.
    pub std: Option<f64>,
    /// IQM over all finished runs (never reached = +∞) with its bootstrap interval.
    pub iqm: Option<Interval>,
    /// The paper's statistic in our units: the mean over all finished runs with a
    /// never-reached run entered at its cap, with its bootstrap interval.
    pub capped: Option<Interval>,
    /// The method's emulated workers: episodes and env steps per worker are the cell's
    /// values ÷ this.
    pub workers: usize,
}

/// One measure in the paper's units and statistic.
#[derive(Debug, Clone, PartialEq)]
pub struct PaperUnitsTable {
    /// The measure.
    pub measure: Measure,
    /// Its cells, tasks then methods in manifest order.
    pub cells: Vec<PaperCell>,
}

/// One (task, method) cell in the paper's units and statistic.
#[derive(Debug, Clone, PartialEq)]
pub struct PaperCell {
    /// Task name.
    pub task: String,
    /// Method name.
    pub method: String,
    /// How the method's runs are counted.
    pub units: PaperUnits,
    /// Finished runs.
    pub finished: usize,
    /// Of those, runs whose paper success signal met the stop rule.
    pub reached: usize,
    /// Mean over the finished runs, never reached = the cap, with its bootstrap interval.
    pub capped: Option<Interval>,
}

/// One measure's table.
#[derive(Debug, Clone, PartialEq)]
pub struct MeasureTable {
    /// The measure.
    pub measure: Measure,
    /// Its cells, tasks then methods in manifest order.
    pub cells: Vec<Cell>,
}

/// One method over all tasks.
#[derive(Debug, Clone, PartialEq)]
pub struct AggregateRow {
    /// Method name.
    pub method: String,
    /// Finished runs over all tasks.
    pub finished: usize,
    /// Of those, runs that reached the target.
    pub reached: usize,
    /// Failed or missing units.
    pub not_finished: usize,
    /// IQM of epochs to target ÷ the final runs' cap (never = +∞), with a bootstrap interval
    /// stratified by task.
    pub iqm: Option<Interval>,
}

/// One searched key of one tune.
#[derive(Debug, Clone, PartialEq)]
pub struct HyperparamRow {
    /// Method name.
    pub method: String,
    /// The task it was tuned on.
    pub tuned_on: String,
    /// The key path.
    pub key: String,
    /// The method's default.
    pub default: Option<Value>,
    /// The chosen value (`None` before `chosen.json` exists).
    pub chosen: Option<Value>,
}

/// The chosen candidate of one tune.
#[derive(Debug, Clone, PartialEq)]
pub struct ChoiceRow {
    /// Method name.
    pub method: String,
    /// The task it was tuned on.
    pub tuned_on: String,
    /// The optimizer type.
    pub optimizer: String,
    /// Its evaluation index (`None` before `chosen.json` exists).
    pub index: Option<u64>,
    /// Its fitness in the tune (one noisy measurement; −∞ = failed).
    pub tune_fitness: Option<f64>,
    /// Its fitness re-evaluated on fresh seeds, when it was.
    pub reevaluated_fitness: Option<f64>,
    /// Candidates re-evaluated before choosing.
    pub reevaluated: usize,
    /// Whether any evaluation of the tune reached the target: if none did, every candidate
    /// scored the same "never" and the choice says nothing.
    pub any_reached: bool,
}

/// One candidate re-run on fresh seeds before choosing.
#[derive(Debug, Clone, PartialEq)]
pub struct ReevaluationRow {
    /// Method name.
    pub method: String,
    /// The task it was tuned on.
    pub tuned_on: String,
    /// Its evaluation index.
    pub index: u64,
    /// Whether it is the chosen one.
    pub chosen: bool,
    /// Its fitness in the tune.
    pub tune_fitness: f64,
    /// Its fitness over the fresh seeds.
    pub fitness: f64,
    /// The fresh seeds.
    pub seeds: Vec<u64>,
    /// Epochs to target per fresh seed.
    pub epochs_to_target: Vec<Option<u32>>,
}

/// What one tune cost.
#[derive(Debug, Clone, PartialEq)]
pub struct CostRow {
    /// Method name.
    pub method: String,
    /// The task it was tuned on.
    pub tuned_on: String,
    /// The optimizer type.
    pub optimizer: String,
    /// `best.json`'s counters (counted from the records when it is absent).
    pub counters: CostCounters,
    /// Epochs pruning saved: per pruned run, the cap minus the epochs it ran (an upper
    /// bound: it might have reached the target before the cap).
    pub epochs_saved_pruned: u64,
    /// Epochs cache hits saved: the epochs their source records trained.
    pub epochs_saved_cached: u64,
    /// Sum of the evaluations' wall seconds, in hours.
    pub core_hours: f64,
}

impl Study {
    /// Computes every table.
    pub fn tables(&self) -> Tables {
        let mut warnings = Vec::new();
        let runs = self.run_rows(&mut warnings);
        let measures = Measure::ALL
            .iter()
            .map(|&m| MeasureTable {
                measure: m,
                cells: self.cells(&runs, m),
            })
            .collect();
        let paper = Measure::ALL
            .iter()
            .map(|&m| PaperUnitsTable {
                measure: m,
                cells: self.paper_cells(&runs, m),
            })
            .collect();
        let aggregate = self.aggregate(&runs);
        self.check_seeds(&mut warnings);
        let mut hyperparams = Vec::new();
        let mut choices = Vec::new();
        let mut reevaluations = Vec::new();
        let mut costs = Vec::new();
        for tune in &self.tunes {
            let Some(method) = self.manifest.methods.iter().find(|m| m.name == tune.method) else {
                continue;
            };
            let Some(entry) = &method.tune else {
                continue;
            };
            for key in &entry.keys {
                hyperparams.push(HyperparamRow {
                    method: tune.method.clone(),
                    tuned_on: tune.task.clone(),
                    key: key.clone(),
                    default: method.defaults.get(key).cloned(),
                    chosen: tune
                        .chosen
                        .as_ref()
                        .and_then(|c| c.hyperparams.get(key).cloned()),
                });
            }
            let chosen = tune.chosen.as_ref();
            choices.push(ChoiceRow {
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
            });
            if let Some(c) = chosen {
                reevaluations.extend(c.reevaluated.iter().map(|r| ReevaluationRow {
                    method: tune.method.clone(),
                    tuned_on: tune.task.clone(),
                    index: r.index,
                    chosen: r.index == c.index,
                    tune_fitness: r.tune_fitness,
                    fitness: r.fitness,
                    seeds: r.seeds.clone(),
                    epochs_to_target: r.epochs_to_target.clone(),
                }));
            }
            costs.push(cost_row(tune, &entry.optimizer, entry.max_epochs));
        }
        Tables {
            runs,
            measures,
            paper,
            aggregate,
            hyperparams,
            choices,
            reevaluations,
            costs,
            warnings,
        }
    }

    fn run_rows(&self, warnings: &mut Vec<String>) -> Vec<RunRow> {
        self.finals
            .iter()
            .map(|r| {
                let stop = self
                    .manifest
                    .tasks
                    .iter()
                    .find(|t| t.name == r.task)
                    .map(|t| t.stop)
                    .unwrap_or_default();
                let units = self.units_of(&r.method);
                let (cap, paper) = match &r.state {
                    RunState::Finished { rows, .. } => {
                        let cap = at_cap(rows);
                        let at_paper = at_target_on(rows, &stop, units.success());
                        let paper = at_paper.or(cap).map(|at| PaperRun {
                            reached: at_paper.is_some(),
                            values: units.convert(&at),
                        });
                        (cap, paper)
                    }
                    _ => (None, None),
                };
                let result = match &r.state {
                    RunState::Finished { record, rows } => {
                        let found = at_target(rows, &stop);
                        let unit = format!("{} / {} / seed {}", r.method, r.task, r.seed);
                        if record.config.trainer.stop != stop {
                            warnings.push(format!(
                                "{unit}: trained under the stop rule {}, the study's task says \
                                 {stop} (the table uses the study's)",
                                record.config.trainer.stop
                            ));
                        }
                        let recorded = record.outcome.epochs_to_target;
                        if let (Some(t), Some(_)) = (found, recorded) {
                            let o = &record.outcome;
                            // progress.csv keeps wall seconds to the millisecond.
                            let differs = o.episodes_to_target.is_some_and(|x| x != t.episodes)
                                || o.env_steps_to_target.is_some_and(|x| x != t.env_steps)
                                || o.wall_s_to_target
                                    .is_some_and(|w| (w - t.wall_s).abs() > 1.5e-3);
                            if differs && recorded == Some(t.epochs) {
                                warnings.push(format!(
                                    "{unit}: run.json's episodes, env steps or seconds to the \
                                     target differ from progress.csv's (the table uses \
                                     progress.csv)"
                                ));
                            }
                        }
                        if found.map(|t| t.epochs) != recorded {
                            warnings.push(format!(
                                "{unit}: run.json says epochs to target {}, progress.csv under \
                                 {stop} gives {} (the table uses progress.csv)",
                                opt_epochs(recorded),
                                opt_epochs(found.map(|t| t.epochs)),
                            ));
                        }
                        match found {
                            Some(t) => RunResult::Reached(t),
                            None => RunResult::Never {
                                epochs_run: rows.len() as u32,
                            },
                        }
                    }
                    RunState::Failed { reason } => RunResult::Failed(reason.clone()),
                    RunState::Missing => RunResult::Missing,
                };
                RunRow {
                    method: r.method.clone(),
                    task: r.task.clone(),
                    seed: r.seed,
                    result,
                    cap,
                    paper,
                }
            })
            .collect()
    }

    fn cells(&self, runs: &[RunRow], measure: Measure) -> Vec<Cell> {
        let mut cells = Vec::new();
        for t in &self.manifest.tasks {
            for m in &self.manifest.methods {
                let mine: Vec<&RunRow> = runs
                    .iter()
                    .filter(|r| r.method == m.name && r.task == t.name)
                    .collect();
                let mut reached = Vec::new();
                let mut all = Vec::new();
                let mut capped = Vec::new();
                let mut failed = Vec::new();
                let mut missing = Vec::new();
                for r in mine {
                    match &r.result {
                        RunResult::Reached(at) => {
                            reached.push(measure.of(at));
                            all.push(measure.of(at));
                            capped.push(measure.of(at));
                        }
                        RunResult::Never { .. } => {
                            all.push(f64::INFINITY);
                            capped.extend(r.cap.map(|at| measure.of(&at)));
                        }
                        RunResult::Failed(reason) => failed.push((r.seed, reason.clone())),
                        RunResult::Missing => missing.push(r.seed),
                    }
                }
                cells.push(Cell {
                    task: t.name.clone(),
                    method: m.name.clone(),
                    finished: all.len(),
                    reached: reached.len(),
                    failed,
                    missing,
                    mean: stats::mean(&reached),
                    std: stats::std_dev(&reached),
                    iqm: stats::iqm_interval(&all),
                    capped: stats::capped_mean_interval(&capped),
                    workers: m.workers.max(1),
                });
            }
        }
        cells
    }

    /// How the paper counted the method `name`'s runs.
    pub fn units_of(&self, name: &str) -> PaperUnits {
        self.manifest
            .methods
            .iter()
            .find(|m| m.name == name)
            .map_or(PaperUnits::PerWorker { workers: 1 }, |m| {
                PaperUnits::of(&m.agent_type, m.workers)
            })
    }

    fn paper_cells(&self, runs: &[RunRow], measure: Measure) -> Vec<PaperCell> {
        let k = Measure::ALL.iter().position(|&m| m == measure).unwrap_or(0);
        let mut cells = Vec::new();
        for t in &self.manifest.tasks {
            for m in &self.manifest.methods {
                let paper: Vec<PaperRun> = runs
                    .iter()
                    .filter(|r| r.method == m.name && r.task == t.name)
                    .filter_map(|r| r.paper)
                    .collect();
                let values: Vec<f64> = paper.iter().map(|p| p.values[k]).collect();
                cells.push(PaperCell {
                    task: t.name.clone(),
                    method: m.name.clone(),
                    units: PaperUnits::of(&m.agent_type, m.workers),
                    finished: paper.len(),
                    reached: paper.iter().filter(|p| p.reached).count(),
                    capped: stats::capped_mean_interval(&values),
                });
            }
        }
        cells
    }

    /// The epoch cap of `method`'s final runs on `task`: its env-step budget's, else the
    /// study's `max_epochs`.
    pub fn cap_of(&self, method: &str, task: &str) -> u32 {
        let m = self.manifest.methods.iter().find(|m| m.name == method);
        let t = self.manifest.tasks.iter().position(|t| t.name == task);
        m.zip(t)
            .and_then(|(m, t)| m.final_caps.get(t))
            .map_or(self.manifest.max_epochs, |c| c.max_epochs)
    }

    fn aggregate(&self, runs: &[RunRow]) -> Vec<AggregateRow> {
        self.manifest
            .methods
            .iter()
            .map(|m| {
                let mut not_finished = 0;
                let mut reached = 0;
                let strata: Vec<Vec<f64>> = self
                    .manifest
                    .tasks
                    .iter()
                    .map(|t| {
                        let mut v = Vec::new();
                        for r in runs
                            .iter()
                            .filter(|r| r.method == m.name && r.task == t.name)
                        {
                            match &r.result {
                                RunResult::Reached(at) => {
                                    reached += 1;
                                    let cap = self.cap_of(&m.name, &t.name).max(1);
                                    v.push(f64::from(at.epochs) / f64::from(cap));
                                }
                                RunResult::Never { .. } => v.push(f64::INFINITY),
                                RunResult::Failed(_) | RunResult::Missing => not_finished += 1,
                            }
                        }
                        v
                    })
                    .collect();
                let refs: Vec<&[f64]> = strata.iter().map(Vec::as_slice).collect();
                AggregateRow {
                    method: m.name.clone(),
                    finished: strata.iter().map(Vec::len).sum(),
                    reached,
                    not_finished,
                    iqm: stats::stratified_iqm_interval(&refs),
                }
            })
            .collect()
    }

    /// Warns when a final seed was also a tuning seed.
    fn check_seeds(&self, warnings: &mut Vec<String>) {
        let finals: BTreeSet<u64> = self.manifest.final_seeds.iter().copied().collect();
        let mut shared: BTreeSet<u64> = BTreeSet::new();
        for tune in &self.tunes {
            for e in &tune.evaluations {
                shared.extend(e.seeds.iter().filter(|s| finals.contains(s)));
            }
            if let Some(c) = &tune.chosen {
                for r in &c.reevaluated {
                    shared.extend(r.seeds.iter().filter(|s| finals.contains(s)));
                }
            }
        }
        if !shared.is_empty() {
            warnings.push(format!(
                "final seeds {shared:?} were also used while tuning: those final runs are not \
                 independent of the choice"
            ));
        }
    }

    /// The tuning seeds found in the study's tunes (evaluations and re-evaluations).
    pub fn tuning_seed_count(&self) -> usize {
        let mut seeds = BTreeSet::new();
        for tune in &self.tunes {
            for e in &tune.evaluations {
                seeds.extend(e.seeds.iter().copied());
            }
            if let Some(c) = &tune.chosen {
                for r in &c.reevaluated {
                    seeds.extend(r.seeds.iter().copied());
                }
            }
        }
        seeds.len()
    }
}

fn opt_epochs(e: Option<u32>) -> String {
    e.map_or_else(|| "never".into(), |e| e.to_string())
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
