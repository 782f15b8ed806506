//! The report's tables, computed from a loaded [`Study`] without touching files.

use std::collections::BTreeSet;

use gadrl_core::CostCounters;
use serde_json::Value;

use crate::measures::{AtTarget, Measure, PaperUnits};
use crate::stats::Interval;
use crate::study::Study;

mod runs;
mod tuning;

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
    /// The env steps of its cap, if it finished: its last epoch's, or for a run that stopped
    /// at the target (`stop_at_target`) its first epoch's steps × its epoch cap.
    pub budget_steps: Option<u64>,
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
    /// The finished runs' values in the paper's units, never reached = the cap (what
    /// `capped` is the mean of), in run order.
    pub values: Vec<f64>,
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
        let tuning = self.tuning_rows();
        Tables {
            runs,
            measures,
            paper,
            aggregate,
            hyperparams: tuning.hyperparams,
            choices: tuning.choices,
            reevaluations: tuning.reevaluations,
            costs: tuning.costs,
            warnings,
        }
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

    /// The epoch cap of `method`'s final runs on `task`: its env-step budget's, else the
    /// study's `max_epochs`.
    pub fn cap_of(&self, method: &str, task: &str) -> u32 {
        let m = self.manifest.methods.iter().find(|m| m.name == method);
        let t = self.manifest.tasks.iter().position(|t| t.name == task);
        m.zip(t)
            .and_then(|(m, t)| m.final_caps.get(t))
            .map_or(self.manifest.max_epochs, |c| c.max_epochs)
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
