//! What each final run came to, and the runs pooled per (task, method) and per method.

use gadrl_core::{RunRecord, StopRule};

use super::{AggregateRow, Cell, PaperCell, PaperRun, RunResult, RunRow};
use crate::measures::{at_cap, at_target, at_target_on, AtTarget, Measure, PaperUnits};
use crate::stats;
use crate::study::{FinalRun, RunState, Study};

impl Study {
    /// Every final run's row; where its `run.json` disagrees with its `progress.csv`, a
    /// warning.
    pub(super) fn run_rows(&self, warnings: &mut Vec<String>) -> Vec<RunRow> {
        self.finals
            .iter()
            .map(|r| self.run_row(r, warnings))
            .collect()
    }

    /// One final run's row, judged on its task's stop rule in the study.
    fn run_row(&self, r: &FinalRun, warnings: &mut Vec<String>) -> RunRow {
        let stop = self
            .manifest
            .tasks
            .iter()
            .find(|t| t.name == r.task)
            .map(|t| t.stop)
            .unwrap_or_default();
        let units = self.units_of(&r.method);
        let budget_steps = match &r.state {
            RunState::Finished { rows, record } => budget_steps(rows, record),
            _ => None,
        };
        let (cap, paper) = match &r.state {
            RunState::Finished { rows, record } => {
                let cap = at_cap(rows);
                let at_paper = at_target_on(rows, &stop, units.success());
                // A run that stopped at the test target before the paper's signal met the
                // target was not measured in the paper's units: it is not a run at its cap.
                let unmeasured = !record.config.trainer.run_to_cap
                    && at_paper.is_none()
                    && at_target(rows, &stop).is_some();
                let paper = at_paper.or(cap).filter(|_| !unmeasured).map(|at| PaperRun {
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
                check_record(&unit, record, found, stop, warnings);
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
            budget_steps,
            paper,
        }
    }

    /// The cells of `measure`: per task, then method, over its final runs.
    pub(super) fn cells(&self, runs: &[RunRow], measure: Measure) -> Vec<Cell> {
        let mut cells = Vec::new();
        for t in &self.manifest.tasks {
            // A method that does not run on the task has no cell there (not run, not missing).
            for m in self.manifest.methods.iter().filter(|m| m.runs_on(&t.name)) {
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

    /// The cells of `measure` in the paper's units and statistic: per task, then method.
    pub(super) fn paper_cells(&self, runs: &[RunRow], measure: Measure) -> Vec<PaperCell> {
        let k = Measure::ALL.iter().position(|&m| m == measure).unwrap_or(0);
        let mut cells = Vec::new();
        for t in &self.manifest.tasks {
            for m in self.manifest.methods.iter().filter(|m| m.runs_on(&t.name)) {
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
                    values,
                });
            }
        }
        cells
    }

    /// Per method over all tasks: the IQM of epochs to target ÷ its cap, stratified by task.
    pub(super) fn aggregate(&self, runs: &[RunRow]) -> Vec<AggregateRow> {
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
                    .filter(|t| m.runs_on(&t.name))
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
}

/// Warns where the `record` of `unit` disagrees with what its `progress.csv` gives under the
/// study's `stop` (`found`): another stop rule, other measures at the same target epoch, or
/// another target epoch.
fn check_record(
    unit: &str,
    record: &RunRecord,
    found: Option<AtTarget>,
    stop: StopRule,
    warnings: &mut Vec<String>,
) {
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
}

/// An epoch count, or `never`.
fn opt_epochs(e: Option<u32>) -> String {
    e.map_or_else(|| "never".into(), |e| e.to_string())
}

/// The env steps of a finished run's cap: its last epoch's, unless it stopped at the target
/// before its cap, when every epoch counts as many steps as its first.
fn budget_steps(rows: &[gadrl_core::ProgressRow], record: &RunRecord) -> Option<u64> {
    let last = rows.last()?;
    let cap = record.config.trainer.max_epochs;
    if record.config.trainer.run_to_cap || last.epoch >= cap {
        return Some(last.env_steps);
    }
    let first = rows.first()?;
    Some(first.env_steps / u64::from(first.epoch.max(1)) * u64::from(cap))
}
