//! `gadrl run FILE --estimate`: what a study will cost, without running it. The study is
//! planned as `gadrl run` plans it (nothing is written), one epoch of every distinct
//! (task, agent) pair its units train is measured on this machine, and the units' epochs are
//! priced at that.

use std::time::Instant;

use gadrl_core::{
    AgentConfig, ConfigError, EnvConfig, StopRule, TrainError, TrainOutcome, Trainer, TrainerConfig,
};
use serde::Serialize;

use crate::input::InputError;
use crate::plan::{task_with, type_of, PlannedMethod, StudyPlan, TuneOf, TuneUnit};
use crate::tune_file::clone_plugin;

/// Why a study could not be priced.
#[derive(Debug, thiserror::Error)]
pub enum EstimateError {
    /// A unit's task or agent config did not turn into JSON and back.
    #[error(transparent)]
    Json(#[from] serde_json::Error),
    /// A unit's task or agent config could not be rebuilt.
    #[error(transparent)]
    Input(#[from] InputError),
    /// A method's task settings do not apply to a task.
    #[error(transparent)]
    Config(#[from] ConfigError),
    /// Training a pair's first epochs failed.
    #[error("measuring {label}: {error}")]
    Measure {
        /// The pair: agent, task and the units that train it.
        label: String,
        /// Why its training failed (in the message, so not a `source` too).
        error: TrainError,
    },
}

/// Layout version of `--estimate-json`.
pub const ESTIMATE_SCHEMA: u32 = 1;

/// The share of a tune's `max_epochs` an evaluation is taken to train at the least (pruning
/// and targets reached early cut evaluations short by amounts unknown before the tune).
pub const TUNE_LOW_SHARE: f64 = 0.4;

/// Seconds a pair whose first epoch made no update is timed for, at most.
const MEASURE_S: f64 = 2.0;
/// The most epochs a pair is timed over.
const MEASURE_EPOCHS: f64 = 10.0;

/// A low and a high estimate, and their midpoint.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Range {
    /// At the least.
    pub low: f64,
    /// At the most.
    pub high: f64,
    /// `(low + high) / 2`.
    pub mid: f64,
}

impl Range {
    fn new(low: f64, high: f64) -> Self {
        Self {
            low,
            high,
            mid: (low + high) / 2.0,
        }
    }

    fn exact(x: f64) -> Self {
        Self::new(x, x)
    }

    fn zero() -> Self {
        Self::exact(0.0)
    }

    fn add(self, other: Range) -> Self {
        Self::new(self.low + other.low, self.high + other.high)
    }

    fn scale(self, k: f64) -> Self {
        Self::new(self.low * k, self.high * k)
    }
}

/// One measured (task, agent) pair: one run's setup and its first epoch.
#[derive(Debug, Clone, Serialize)]
pub struct PairCost {
    /// The task's type.
    pub task_type: String,
    /// The agent's type.
    pub agent_type: String,
    /// The units that train it (`method on task`, `tune of …`, `sweep …`).
    pub used_by: Vec<String>,
    /// Seconds to build the envs and the agent.
    pub setup_s: f64,
    /// Seconds of the first epoch (training and its test episodes).
    pub epoch_s: f64,
}

impl PairCost {
    /// Core-seconds of one run of `epochs` epochs.
    fn run_s(&self, epochs: f64) -> f64 {
        self.setup_s + epochs * self.epoch_s
    }
}

/// What one method costs on one task (or one sweep), in core-seconds.
#[derive(Debug, Clone, Serialize)]
pub struct EstimateRow {
    /// The method's name, or `sweep <name>`.
    pub method: String,
    /// The task's name.
    pub task: String,
    /// Seconds of one epoch of its final runs (of the sweep, for a sweep).
    pub epoch_s: f64,
    /// Final runs (seeds).
    pub final_runs: u64,
    /// Their epoch cap.
    pub final_epochs: u32,
    /// Core-seconds of the final runs.
    pub final_core_s: f64,
    /// Training runs of the tune on this task (candidates × seeds per evaluation), or of the
    /// sweep; null if the optimizer does not say how many it asks.
    pub tune_runs: Option<u64>,
    /// The tune's (or sweep's) epoch cap.
    pub tune_max_epochs: Option<u32>,
    /// Core-seconds of the tune's evaluations (or of the sweep's points).
    pub tune_core_s: Range,
    /// Re-evaluation runs (top × seeds).
    pub reevaluation_runs: u64,
    /// Their core-seconds.
    pub reevaluation_core_s: f64,
    /// All of the row.
    pub total_core_s: Range,
}

/// `--estimate`'s result (`--estimate-json` writes it).
#[derive(Debug, Clone, Serialize)]
pub struct Estimate {
    /// Layout version.
    pub schema: u32,
    /// The study's name.
    pub name: String,
    /// Every measured pair.
    pub pairs: Vec<PairCost>,
    /// Per method and task, then per sweep.
    pub rows: Vec<EstimateRow>,
    /// The whole study, core-seconds.
    pub total_core_s: Range,
    /// `--jobs`.
    pub jobs: usize,
    /// Wall seconds at `--jobs`: `total / jobs`.
    pub wall_s_at_jobs: Range,
    /// `--slots`.
    pub slots: usize,
    /// Wall seconds at `--slots` Slurm slots: `total / slots`.
    pub wall_s_at_slots: Range,
    /// What the numbers assume.
    pub assumptions: Vec<String>,
}

/// The distinct (task, agent, test episodes) pairs the units train.
struct Pairs {
    keys: Vec<String>,
    items: Vec<Pair>,
}

struct Pair {
    task: Box<dyn EnvConfig>,
    agent: Box<dyn AgentConfig>,
    n_test_episodes: usize,
    stop: StopRule,
    used_by: Vec<String>,
}

impl Pairs {
    fn index(
        &mut self,
        task: &dyn EnvConfig,
        agent: &dyn AgentConfig,
        n_test_episodes: usize,
        stop: StopRule,
        user: String,
    ) -> Result<usize, EstimateError> {
        let key = serde_json::to_string(&(
            serde_json::to_value(task)?,
            serde_json::to_value(agent)?,
            n_test_episodes,
        ))?;
        if let Some(i) = self.keys.iter().position(|k| *k == key) {
            if !self.items[i].used_by.contains(&user) {
                self.items[i].used_by.push(user);
            }
            return Ok(i);
        }
        self.keys.push(key);
        self.items.push(Pair {
            task: clone_plugin(task)?,
            agent: clone_plugin(agent)?,
            n_test_episodes,
            stop,
            used_by: vec![user],
        });
        Ok(self.items.len() - 1)
    }

    /// The pairs a method's final runs train, one per task in task order.
    fn of_finals(
        &mut self,
        plan: &StudyPlan,
        m: &PlannedMethod,
    ) -> Result<Vec<usize>, EstimateError> {
        let mut row = Vec::new();
        for (ti, t) in plan.tasks.iter().enumerate() {
            let env = task_with(t.env.as_ref(), &m.task_set)?;
            row.push(self.index(
                env.as_ref(),
                m.agents[ti].as_ref(),
                plan.trainer.n_test_episodes,
                t.stop,
                format!("{} on {}", m.name, t.name),
            )?);
        }
        Ok(row)
    }

    /// The pair a tune (or sweep) trains: its objective's task and base agent; `None` for an
    /// objective that is no training run.
    fn of_tune(&mut self, unit: &TuneUnit, user: String) -> Result<Option<usize>, EstimateError> {
        let Some(training) = unit.file.objective.training() else {
            return Ok(None);
        };
        self.index(
            training.task,
            training.agent,
            training.n_test_episodes,
            unit.file.tune.stop,
            user,
        )
        .map(Some)
    }
}

/// Plans nothing new: prices `plan`'s units at one measured epoch per distinct pair.
/// `progress` hears a line per pair as it is measured.
pub fn estimate(
    plan: &StudyPlan,
    jobs: usize,
    slots: usize,
    progress: &mut dyn FnMut(&str),
) -> Result<Estimate, EstimateError> {
    let units = UnitPairs::of(plan)?;
    let costs = measure(&units.pairs, progress)?;
    let mut pricing = Pricing {
        plan,
        costs: &costs,
        unknown: Vec::new(),
    };
    let mut rows = pricing.method_rows(&units.finals, &units.tunes);
    rows.extend(pricing.sweep_rows(&units.sweeps));
    let unknown = pricing.unknown;
    let total_core_s = rows
        .iter()
        .fold(Range::zero(), |acc, r| acc.add(r.total_core_s));
    let jobs = jobs.max(1);
    let slots = slots.max(1);
    Ok(Estimate {
        schema: ESTIMATE_SCHEMA,
        name: plan.manifest.name.clone(),
        pairs: costs,
        rows,
        total_core_s,
        jobs,
        wall_s_at_jobs: total_core_s.scale(1.0 / jobs as f64),
        slots,
        wall_s_at_slots: total_core_s.scale(1.0 / slots as f64),
        assumptions: assumptions(jobs, slots, &unknown),
    })
}

/// The pairs a study's units train, and which of them each unit trains.
struct UnitPairs {
    pairs: Pairs,
    /// Per method, per task: the pair of its final runs.
    finals: Vec<Vec<usize>>,
    /// Per tune (in `plan.tunes`' order): its pair; `None` if it trains none.
    tunes: Vec<Option<usize>>,
    /// Per sweep (in `plan.sweeps`' order): its pair; `None` if it trains none.
    sweeps: Vec<Option<usize>>,
}

impl UnitPairs {
    /// The pair of each (method, task)'s final runs, of each tune, of each sweep.
    fn of(plan: &StudyPlan) -> Result<Self, EstimateError> {
        let mut pairs = Pairs {
            keys: Vec::new(),
            items: Vec::new(),
        };
        let mut finals = Vec::new();
        for m in &plan.methods {
            finals.push(pairs.of_finals(plan, m)?);
        }
        let mut tunes = Vec::new();
        for u in &plan.tunes {
            let user = match u.of {
                TuneOf::Method(m) => format!(
                    "tune of {} on {}",
                    plan.methods[m].name, plan.tasks[u.task].name
                ),
                TuneOf::Sweep(_) => format!("sweep {}", sweep_name(plan, u)),
            };
            tunes.push(pairs.of_tune(u, user)?);
        }
        let mut sweeps = Vec::new();
        for u in &plan.sweeps {
            let user = match u.of {
                TuneOf::Sweep(_) => format!("sweep {}", sweep_name(plan, u)),
                TuneOf::Method(_) => "sweep".to_string(),
            };
            sweeps.push(pairs.of_tune(u, user)?);
        }
        Ok(Self {
            pairs,
            finals,
            tunes,
            sweeps,
        })
    }
}

/// A sweep unit's sweep's name (empty for a method's tune).
fn sweep_name<'a>(plan: &'a StudyPlan, u: &TuneUnit) -> &'a str {
    match u.of {
        TuneOf::Sweep(s) => &plan.manifest.sweeps[s].name,
        TuneOf::Method(_) => "",
    }
}

/// One run of one epoch per pair, as a final run trains (its test episodes included).
fn measure(pairs: &Pairs, progress: &mut dyn FnMut(&str)) -> Result<Vec<PairCost>, EstimateError> {
    let n = pairs.items.len();
    let mut costs = Vec::new();
    for (k, p) in pairs.items.iter().enumerate() {
        let label = p.label();
        progress(&format!(
            "measuring {}/{n}: the first epochs of {label}",
            k + 1
        ));
        let start = Instant::now();
        let cost = p.measure(&label)?;
        let total = start.elapsed().as_secs_f64();
        progress(&format!(
            "measured {}/{n}: {:.3} s setup, {:.3} s an epoch ({:.3} s in all)",
            k + 1,
            cost.setup_s,
            cost.epoch_s,
            total
        ));
        costs.push(cost);
    }
    Ok(costs)
}

impl Pair {
    /// The pair in progress lines and errors: agent, task and the units that train it.
    fn label(&self) -> String {
        format!(
            "{} on {} ({})",
            type_of(&self.agent),
            type_of(&self.task),
            self.used_by.join(", ")
        )
    }

    /// One run of `epochs` epochs on seed 0, to the cap.
    fn train(&self, epochs: u32, label: &str) -> Result<TrainOutcome, EstimateError> {
        Trainer::new(TrainerConfig {
            n_test_episodes: self.n_test_episodes,
            max_epochs: epochs,
            stop: self.stop,
            run_to_cap: true,
        })
        .run(
            self.task.as_ref(),
            self.agent.as_ref(),
            0,
            None,
            &mut |_| {},
        )
        .map_err(|error| EstimateError::Measure {
            label: label.to_string(),
            error,
        })
    }

    /// Its setup and the mean of its first epochs, timed on this machine.
    fn measure(&self, label: &str) -> Result<PairCost, EstimateError> {
        let mut outcome = self.train(1, label)?;
        let first = outcome.records.first();
        let first_s = first.map_or(0.0, |r| r.wall_s);
        // A first epoch without an update is no epoch's price: an on-policy agent's first
        // 2,048-step rollout spans two 1,000-step epochs. Such a pair is timed over as many
        // epochs as fit MEASURE_S (at most MEASURE_EPOCHS), and priced at their mean.
        if first.is_some_and(|r| r.gradient_steps == 0) {
            let epochs = (MEASURE_S / first_s.max(1e-3))
                .floor()
                .clamp(2.0, MEASURE_EPOCHS) as u32;
            outcome = self.train(epochs, label)?;
        }
        // `wall_s` is the run's time so far: the last epoch's over the count is the mean.
        let epoch_s =
            outcome.records.last().map_or(0.0, |r| r.wall_s) / outcome.records.len().max(1) as f64;
        Ok(PairCost {
            task_type: type_of(&self.task),
            agent_type: type_of(&self.agent),
            used_by: self.used_by.clone(),
            setup_s: outcome.setup_s,
            epoch_s,
        })
    }
}

/// Prices a study's units at their pairs' measured costs; what cannot be priced is named in
/// `unknown`, in the order the rows come.
struct Pricing<'a> {
    plan: &'a StudyPlan,
    /// Per pair, as [`UnitPairs`] indexes them.
    costs: &'a [PairCost],
    unknown: Vec<String>,
}

/// What a method's tune on one task costs, with its re-evaluations (nothing where it has none).
struct TuneCost {
    runs: Option<u64>,
    max_epochs: Option<u32>,
    core_s: Range,
    reevaluation_runs: u64,
    reevaluation_core_s: f64,
}

impl Pricing<'_> {
    /// A row per method and task: its final runs there, its tune there and the re-evaluations.
    fn method_rows(
        &mut self,
        final_pair: &[Vec<usize>],
        tune_pair: &[Option<usize>],
    ) -> Vec<EstimateRow> {
        let mut rows = Vec::new();
        for (mi, pairs) in final_pair.iter().enumerate() {
            for (ti, &pair) in pairs.iter().enumerate() {
                if self.plan.manifest.runs_on(mi, ti) {
                    rows.push(self.method_row(mi, ti, pair, tune_pair));
                }
            }
        }
        rows
    }

    /// Method `mi` on task `ti`, its final runs training `final_pair`.
    fn method_row(
        &mut self,
        mi: usize,
        ti: usize,
        final_pair: usize,
        tune_pair: &[Option<usize>],
    ) -> EstimateRow {
        let plan = self.plan;
        let fc = &self.costs[final_pair];
        let seeds = plan.manifest.final_seeds.len() as u64;
        let cap = plan.manifest.final_max_epochs(mi, ti);
        let final_core_s = seeds as f64 * fc.run_s(f64::from(cap));
        let tune = self.tune_cost(mi, ti, tune_pair);
        let total_core_s = tune
            .core_s
            .add(Range::exact(final_core_s + tune.reevaluation_core_s));
        EstimateRow {
            method: plan.methods[mi].name.clone(),
            task: plan.tasks[ti].name.clone(),
            epoch_s: fc.epoch_s,
            final_runs: seeds,
            final_epochs: cap,
            final_core_s,
            tune_runs: tune.runs,
            tune_max_epochs: tune.max_epochs,
            tune_core_s: tune.core_s,
            reevaluation_runs: tune.reevaluation_runs,
            reevaluation_core_s: tune.reevaluation_core_s,
            total_core_s,
        }
    }

    /// The tune of method `mi` on task `ti`: its evaluations at the optimizer's most
    /// candidates, and its re-evaluations at the tune's max_epochs.
    fn tune_cost(&mut self, mi: usize, ti: usize, tune_pair: &[Option<usize>]) -> TuneCost {
        let (plan, costs) = (self.plan, self.costs);
        let mut cost = TuneCost {
            runs: None,
            max_epochs: None,
            core_s: Range::zero(),
            reevaluation_runs: 0,
            reevaluation_core_s: 0.0,
        };
        let m = &plan.methods[mi];
        for (u, pair) in plan.tunes.iter().zip(tune_pair) {
            if u.of != TuneOf::Method(mi) || u.task != ti {
                continue;
            }
            let max = u.file.tune.max_epochs;
            cost.max_epochs = Some(max);
            let (Some(pc), Some(candidates)) = (pair.map(|p| &costs[p]), u.max_candidates) else {
                let task = &plan.tasks[ti].name;
                self.unknown
                    .push(format!("the tune of {} on {task}", m.name));
                continue;
            };
            let runs = candidates * u.file.tune.seeds_per_evaluation.max(1) as u64;
            cost.runs = Some(runs);
            let max = f64::from(max);
            cost.core_s =
                Range::new(pc.run_s(max * TUNE_LOW_SHARE), pc.run_s(max)).scale(runs as f64);
            if let Some(settings) = &m.tune {
                let top = (settings.reevaluate_top as u64).min(candidates);
                cost.reevaluation_runs = top * settings.reevaluate_seeds.len() as u64;
                cost.reevaluation_core_s = cost.reevaluation_runs as f64 * pc.run_s(max);
            }
        }
        cost
    }

    /// A row per sweep, in `plan.sweeps`' order.
    fn sweep_rows(&mut self, sweep_pair: &[Option<usize>]) -> Vec<EstimateRow> {
        let plan = self.plan;
        plan.sweeps
            .iter()
            .zip(sweep_pair)
            .map(|(u, &pair)| self.sweep_row(u, pair))
            .collect()
    }

    /// A sweep: every point trained to the sweep's cap, no final runs.
    fn sweep_row(&mut self, u: &TuneUnit, pair: Option<usize>) -> EstimateRow {
        let name = sweep_name(self.plan, u);
        let max = u.file.tune.max_epochs;
        let (epoch_s, tune_runs, core) = match (pair.map(|p| &self.costs[p]), u.max_candidates) {
            (Some(pc), Some(points)) => {
                let runs = points * u.file.tune.seeds_per_evaluation.max(1) as u64;
                let core = runs as f64 * pc.run_s(f64::from(max));
                (pc.epoch_s, Some(runs), core)
            }
            _ => {
                self.unknown.push(format!("the sweep {name}"));
                (0.0, None, 0.0)
            }
        };
        EstimateRow {
            method: format!("sweep {name}"),
            task: self.plan.tasks[u.task].name.clone(),
            epoch_s,
            final_runs: 0,
            final_epochs: 0,
            final_core_s: 0.0,
            tune_runs,
            tune_max_epochs: Some(max),
            tune_core_s: Range::exact(core),
            reevaluation_runs: 0,
            reevaluation_core_s: 0.0,
            total_core_s: Range::exact(core),
        }
    }
}

/// What the numbers assume, at `jobs` jobs and `slots` Slurm slots; last, the units
/// `unknown` that could not be priced, if any.
fn assumptions(jobs: usize, slots: usize, unknown: &[String]) -> Vec<String> {
    let mut assumptions = vec![
        "per distinct (task, agent) pair the first epoch is timed on this machine, one job \
         alone (the first epochs, up to 10 within 2 s, when the first made no update: an \
         on-policy agent's rollout can span two epochs); every later epoch is taken to cost \
         as much. Both err low: later epochs can cost more (DDPG+HER's 50-epoch mean was \
         1.2–2.2× its first epoch's) and jobs sharing cores slow each other (2 at once on a 2-vCPU VM: 1.2× \
         each); a study measured there cost 1.3–1.8× its estimates"
            .to_string(),
        "a run costs its setup (envs, agent) plus its epochs; final runs train to their cap"
            .to_string(),
        format!(
            "a tune's evaluations are priced at the optimizer's most candidates × seeds per \
             evaluation, each training {:.0}%–100% of the tune's max_epochs: pruning, targets \
             reached early and cached genomes are unknown before it runs",
            TUNE_LOW_SHARE * 100.0
        ),
        "a tune's candidates are priced with the method's own agent: hyperparameters that \
         change an epoch's cost (network size, batch size, …) move the real cost"
            .to_string(),
        "re-evaluations train the tune's max_epochs; sweeps train every point to their cap"
            .to_string(),
        format!(
            "wall time = total ÷ {jobs} jobs (or ÷ {slots} Slurm slots): perfect packing, no \
             queueing; a tune's generations wait for their slowest evaluation, so real wall \
             time is longer"
        ),
    ];
    if !unknown.is_empty() {
        assumptions.push(format!(
            "not priced (the optimizer does not say how many candidates it asks, or the \
             objective trains nothing): {}",
            unknown.join(", ")
        ));
    }
    assumptions
}

/// Core-hours, to three significant digits or so.
fn hours(s: f64) -> String {
    let h = s / 3600.0;
    if h == 0.0 {
        "0".into()
    } else if h >= 100.0 {
        format!("{h:.0}")
    } else if h >= 10.0 {
        format!("{h:.1}")
    } else if h >= 1.0 {
        format!("{h:.2}")
    } else if h >= 0.001 {
        format!("{h:.3}")
    } else {
        format!("{h:.1e}")
    }
}

fn hours_range(r: Range) -> String {
    if r.low == r.high {
        hours(r.low)
    } else {
        format!("{}–{}", hours(r.low), hours(r.high))
    }
}

/// A wall time in the unit that reads best.
fn duration(s: f64) -> String {
    if s < 120.0 {
        format!("{s:.1} s")
    } else if s < 7_200.0 {
        format!("{:.1} min", s / 60.0)
    } else if s < 172_800.0 {
        format!("{:.1} h", s / 3_600.0)
    } else {
        format!("{:.1} days", s / 86_400.0)
    }
}

fn duration_range(r: Range) -> String {
    if r.low == r.high {
        duration(r.low)
    } else {
        format!("{} – {}", duration(r.low), duration(r.high))
    }
}

impl Estimate {
    /// The table `--estimate` prints.
    pub fn render(&self) -> String {
        let mut out = format!("Estimated cost of study {}\n\n", self.name);
        out.push_str(&columns(&self.cells()));
        out.push_str(&self.totals());
        out.push_str("\nassumptions:\n");
        for a in &self.assumptions {
            out.push_str(&format!("- {a}\n"));
        }
        out
    }

    /// The table's cells: its header, then a line per row.
    fn cells(&self) -> Vec<Vec<String>> {
        let header = [
            "method",
            "task",
            "s/epoch",
            "final runs",
            "final core-h",
            "tune runs",
            "tune core-h",
            "re-eval core-h",
            "total core-h",
        ];
        let mut cells: Vec<Vec<String>> = vec![header.iter().map(|h| h.to_string()).collect()];
        cells.extend(self.rows.iter().map(EstimateRow::cells));
        cells
    }

    /// The lines under the table: the total, and the wall times at `--jobs` and the slots.
    fn totals(&self) -> String {
        format!(
            "\ntotal: {} core-hours (midpoint {})\n\
             wall time at --jobs {}: {}\n\
             wall time at {} Slurm slots: {}\n",
            hours_range(self.total_core_s),
            hours(self.total_core_s.mid),
            self.jobs,
            duration_range(self.wall_s_at_jobs),
            self.slots,
            duration_range(self.wall_s_at_slots)
        )
    }
}

impl EstimateRow {
    /// The row's cells, in the header's order.
    fn cells(&self) -> Vec<String> {
        let finals = if self.final_runs == 0 {
            "-".to_string()
        } else {
            format!("{} × {} ep", self.final_runs, self.final_epochs)
        };
        let tune = match (self.tune_runs, self.tune_max_epochs) {
            (Some(n), Some(e)) => format!("{n} × ≤{e} ep"),
            (None, Some(_)) => "?".to_string(),
            _ => "-".to_string(),
        };
        vec![
            self.method.clone(),
            self.task.clone(),
            format!("{:.3}", self.epoch_s),
            finals,
            hours(self.final_core_s),
            tune,
            hours_range(self.tune_core_s),
            hours(self.reevaluation_core_s),
            hours_range(self.total_core_s),
        ]
    }
}

/// `cells` (rows of equal length) as left-aligned columns two spaces apart, a line per row
/// with no trailing spaces.
fn columns(cells: &[Vec<String>]) -> String {
    let n = cells.first().map_or(0, Vec::len);
    let widths: Vec<usize> = (0..n)
        .map(|c| {
            cells
                .iter()
                .map(|r| r[c].chars().count())
                .max()
                .unwrap_or(0)
        })
        .collect();
    let mut out = String::new();
    for row in cells {
        let line: Vec<String> = row
            .iter()
            .zip(&widths)
            .map(|(cell, w)| format!("{cell}{}", " ".repeat(w - cell.chars().count())))
            .collect();
        out.push_str(line.join("  ").trim_end());
        out.push('\n');
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::input::parse_toml;

    const STUDY: &str = r#"
[experiment]
name = "priced"
seeds = 3
max_epochs = 4
n_test_episodes = 2

[[task]]
env = { type = "point_reach" }

[[method]]
name = "fixed"
agent = { type = "ddpg_her", hidden = [16], n_cycles = 1, n_batches = 2 }

[[method]]
name = "tuned"
agent = { type = "ddpg_her", hidden = [16], n_cycles = 1, n_batches = 2 }
tune = { optimizer = { type = "random_search", evaluations = 5 }, space = [{ key = "gamma", low = 0.9, high = 0.99 }], max_epochs = 10, reevaluate_top = 2, reevaluate_seeds = 3 }
"#;

    #[test]
    fn units_are_priced_at_the_measured_epoch_of_their_pair() {
        let plan = StudyPlan::build(&parse_toml(STUDY, "priced.toml").unwrap()).unwrap();
        let mut lines = Vec::new();
        let e = estimate(&plan, 2, 4, &mut |l| lines.push(l.to_string())).unwrap();
        assert_eq!(
            e.pairs.len(),
            1,
            "both methods train the same task and agent"
        );
        assert_eq!(lines.len(), 2, "{lines:?}");
        let p = &e.pairs[0];
        let run = |epochs: f64| p.setup_s + epochs * p.epoch_s;
        let close = |a: f64, b: f64| (a - b).abs() <= 1e-9 * b.abs().max(1.0);
        let [fixed, tuned] = &e.rows[..] else {
            panic!("{:?}", e.rows)
        };
        assert!(close(fixed.final_core_s, 3.0 * run(4.0)));
        assert_eq!(fixed.tune_core_s, Range::zero());
        assert_eq!(tuned.tune_runs, Some(5));
        assert!(close(tuned.tune_core_s.low, 5.0 * run(4.0)));
        assert!(close(tuned.tune_core_s.high, 5.0 * run(10.0)));
        assert_eq!(tuned.reevaluation_runs, 6);
        assert!(close(tuned.reevaluation_core_s, 6.0 * run(10.0)));
        let sum = fixed.total_core_s.mid + tuned.total_core_s.mid;
        assert!(close(e.total_core_s.mid, sum));
        assert!(close(e.wall_s_at_jobs.high, e.total_core_s.high / 2.0));
        assert!(close(e.wall_s_at_slots.low, e.total_core_s.low / 4.0));
        let table = e.render();
        assert!(table.contains("5 × ≤10 ep"), "{table}");
        assert!(table.contains("wall time at --jobs 2"), "{table}");
    }
}
