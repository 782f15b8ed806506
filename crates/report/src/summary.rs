//! The summary figure `summary-env_steps`: the env-steps table at a glance, every method on
//! one scale. Per task (a group on a categorical x axis) and method (side by side inside it,
//! coloured by its manifest index), every finished final run is one mark — a dot at its
//! training env steps to the target, a ring at its own budget (the env steps of its last
//! epoch) when it never reached the target — beside the cell's IQM (a diamond) and its 95 %
//! bootstrap interval (a whisker), the very numbers of the env-steps table; a short grey
//! level across the slot marks the method's budget on the task. Failed and missing runs have
//! no mark.
//!
//! **y is env steps, on a log axis**: the one measure every method counts alike (an epoch of
//! PPO and one of DDPG+HER hold different numbers of steps), and a log axis shows a
//! 50-epoch method's 3,000 steps and a 1,000-epoch method's 1,000,000 together. Nothing is
//! divided by a method's own cap. An IQM of ∞ (more than a quarter of the runs never
//! reached the target) is a triangle pointing up at the slot's budget, and an interval end
//! of ∞ is drawn at the budget: "more than this".

use plotters::style::RGBColor;

use crate::figures::{log_range, method_index, FigureSpec};
use crate::measures::Measure;
use crate::plot::{Level, LineChart, Mark, MarkKind, Marks, Sample, Scale, Whisker, PALETTE};
use crate::stats::Interval;
use crate::study::Study;
use crate::tables::{MeasureTable, RunResult, RunRow, Tables};

/// The figure's file stem.
pub const STEM: &str = "summary-env_steps";

/// The part of a task's group its method slots fill (the rest parts the groups).
const GROUP_FILL: f64 = 0.8;

/// A slot's part the runs spread over (its left), and where the estimate sits (its right),
/// both from the slot's centre in slot widths.
const RUNS_FROM: f64 = -0.45;
const RUNS_SPAN: f64 = 0.5;
const ESTIMATE_AT: f64 = 0.25;

/// The half-width of a slot's budget level, in slot widths.
const LEVEL_HALF: f64 = 0.48;

/// The width of one method's slot when `methods` share a group.
pub fn slot_width(methods: usize) -> f64 {
    GROUP_FILL / methods.max(1) as f64
}

/// The centre of method `k`'s slot in task group `t` (group `t` spans `t..t + 1`).
pub fn slot_centre(t: usize, k: usize, methods: usize) -> f64 {
    t as f64 + (1.0 - GROUP_FILL) / 2.0 + (k as f64 + 0.5) * slot_width(methods)
}

/// The x of the `i`-th of `n` seeds in a slot: a deterministic spread, in seed order, so
/// equal values stay apart.
pub fn run_x(centre: f64, width: f64, i: usize, n: usize) -> f64 {
    centre + width * (RUNS_FROM + RUNS_SPAN * (i as f64 + 0.5) / n.max(1) as f64)
}

/// `v`, an infinite one drawn at `budget`.
fn at_most(v: f64, budget: f64) -> f64 {
    if v.is_finite() {
        v
    } else {
        budget
    }
}

/// One (task, method) slot of a figure: where it sits, its colour and the method's budget.
pub struct Slot {
    /// The slot's centre on the x axis.
    pub centre: f64,
    /// The slot's width.
    pub width: f64,
    /// The method's colour.
    pub colour: RGBColor,
    /// The method's budget on the task: the most env steps any of its finished runs could run.
    pub budget: f64,
}

/// The budget of a slot's `runs`: the most env steps a finished one could run (its cap's,
/// [`RunRow::budget_steps`]); `None` without a finished run.
pub fn budget(runs: &[&RunRow]) -> Option<f64> {
    runs.iter()
        .filter(|r| matches!(r.result, RunResult::Reached(_) | RunResult::Never { .. }))
        .filter_map(|r| r.budget_steps.map(|s| s as f64))
        .reduce(f64::max)
}

/// The final runs of (`method`, `task`).
pub fn runs_of<'a>(tables: &'a Tables, method: &str, task: &str) -> Vec<&'a RunRow> {
    tables
        .runs
        .iter()
        .filter(|r| r.method == method && r.task == task)
        .collect()
}

/// The env-steps table.
pub fn env_steps_table(tables: &Tables) -> Option<&MeasureTable> {
    tables
        .measures
        .iter()
        .find(|t| t.measure == Measure::EnvSteps)
}

/// The slot's budget level, its `iqm` (a diamond, or an up triangle at the budget when ∞)
/// at `x` and its interval (a whisker, an ∞ end at the budget) onto `marks`; the y values
/// drawn, and whether the IQM is ∞.
pub fn push_estimate(marks: &mut Marks, slot: &Slot, x: f64, iqm: Interval) -> ([f64; 3], bool) {
    let Interval { estimate, lo, hi } = iqm;
    let b = slot.budget;
    marks.levels.push(Level {
        x0: slot.centre - LEVEL_HALF * slot.width,
        x1: slot.centre + LEVEL_HALF * slot.width,
        y: b,
    });
    marks.whiskers.push(Whisker {
        x,
        lo: at_most(lo, b),
        hi: at_most(hi, b),
        colour: slot.colour,
    });
    let infinite = !estimate.is_finite();
    marks.marks.push(Mark {
        at: (x, at_most(estimate, b)),
        colour: slot.colour,
        kind: if infinite {
            MarkKind::Up
        } else {
            MarkKind::Diamond
        },
    });
    ([at_most(lo, b), at_most(hi, b), b], infinite)
}

/// The figure's marks as they are gathered, slot by slot.
struct Gathered {
    /// The marks and whiskers so far.
    marks: Marks,
    /// Per method (manifest order): whether any of its runs has a mark.
    finished: Vec<bool>,
    /// `<method> on <task>` for each slot whose IQM is ∞.
    infinite: Vec<String>,
    /// Every y drawn.
    ys: Vec<f64>,
}

impl Gathered {
    /// Every slot of `study`: its runs' marks, its budget, its IQM with its interval.
    fn of(study: &Study, tables: &Tables, steps: &MeasureTable) -> Gathered {
        let m = &study.manifest;
        let n_methods = m.methods.len();
        let mut g = Gathered {
            marks: Marks::default(),
            finished: vec![false; n_methods],
            infinite: Vec::new(),
            ys: Vec::new(),
        };
        for (t, task) in m.tasks.iter().enumerate() {
            for method in &m.methods {
                let k = method_index(study, &method.name);
                let runs = runs_of(tables, &method.name, &task.name);
                let Some(budget) = budget(&runs) else {
                    continue;
                };
                let slot = Slot {
                    centre: slot_centre(t, k, n_methods),
                    width: slot_width(n_methods),
                    colour: PALETTE[k % PALETTE.len()],
                    budget,
                };
                g.finished[k] |= g.runs(&slot, &runs, &m.final_seeds);
                let cell = steps
                    .cells
                    .iter()
                    .find(|c| c.method == method.name && c.task == task.name);
                if let Some(iqm) = cell.and_then(|c| c.iqm) {
                    let x = slot.centre + ESTIMATE_AT * slot.width;
                    let (ys, infinite) = push_estimate(&mut g.marks, &slot, x, iqm);
                    g.ys.extend(ys);
                    if infinite {
                        g.infinite.push(format!("{} on {}", method.name, task.name));
                    }
                }
            }
        }
        g
    }

    /// A dot per run of the slot that reached the target at its env steps, a ring at its own
    /// budget per run that never did, spread in seed order; whether any run had a mark.
    fn runs(&mut self, slot: &Slot, runs: &[&RunRow], final_seeds: &[u64]) -> bool {
        let n = final_seeds.len().max(runs.len());
        let mut any = false;
        for (j, r) in runs.iter().enumerate() {
            let i = final_seeds.iter().position(|s| *s == r.seed).unwrap_or(j);
            let (y, kind) = match (&r.result, r.cap) {
                (RunResult::Reached(at), _) => (at.env_steps as f64, MarkKind::Dot),
                (RunResult::Never { .. }, Some(cap)) => (cap.env_steps as f64, MarkKind::Ring),
                _ => continue,
            };
            any = true;
            self.ys.push(y);
            self.marks.marks.push(Mark {
                at: (run_x(slot.centre, slot.width, i, n), y),
                colour: slot.colour,
                kind,
            });
        }
        any
    }
}

/// The tasks as the categories of a grouped figure, with the lines parting them.
pub fn task_groups(study: &Study, marks: &mut Marks) {
    let m = &study.manifest;
    marks.categories = m
        .tasks
        .iter()
        .enumerate()
        .map(|(t, task)| (t as f64 + 0.5, task.name.clone()))
        .collect();
    marks.separators = (1..m.tasks.len()).map(|t| t as f64).collect();
}

/// The summary figure, or `None` while no final run has finished.
pub fn summary_figure(study: &Study, tables: &Tables) -> Option<FigureSpec> {
    let m = &study.manifest;
    let g = Gathered::of(study, tables, env_steps_table(tables)?);
    if g.marks.marks.is_empty() {
        return None;
    }
    let mut marks = g.marks;
    task_groups(study, &mut marks);
    marks.legend = method_legend(study, &g.finished);
    marks.legend.extend([
        (
            "reached the target: one run".to_string(),
            Sample::Mark(MarkKind::Dot),
        ),
        (
            "never reached: one run, at its budget".to_string(),
            Sample::Mark(MarkKind::Ring),
        ),
    ]);
    marks.legend.extend(estimate_legend(!g.infinite.is_empty()));
    Some(FigureSpec {
        stem: STEM.into(),
        caption: caption(&g.infinite),
        chart: LineChart {
            title: "Env steps to the target, every finished run (log)".into(),
            x_desc: "task".into(),
            y_desc: "training env steps to the target (log)".into(),
            x_range: (0.0, m.tasks.len().max(1) as f64),
            y_range: log_range(g.ys.into_iter()),
            integer_x: false,
            x_scale: Scale::Linear,
            y_scale: Scale::Log,
            lines: Vec::new(),
            reference: None,
            marks,
        },
    })
}

/// A colour per method with a mark (`drawn`), in manifest order.
pub fn method_legend(study: &Study, drawn: &[bool]) -> Vec<(String, Sample)> {
    study
        .manifest
        .methods
        .iter()
        .enumerate()
        .filter(|(k, _)| drawn[*k])
        .map(|(k, m)| (m.name.clone(), Sample::Colour(PALETTE[k % PALETTE.len()])))
        .collect()
}

/// The legend rows of the estimates: the IQM on its interval, the ∞ IQM when one is drawn
/// (`any_infinite`), the budget level.
pub fn estimate_legend(any_infinite: bool) -> Vec<(String, Sample)> {
    let mut rows = vec![(
        "IQM, 95 % CI (an ∞ end: at the budget)".to_string(),
        Sample::MarkOnWhisker(MarkKind::Diamond),
    )];
    if any_infinite {
        rows.push((
            "IQM ∞ (> ¼ never reached): at the budget".to_string(),
            Sample::Mark(MarkKind::Up),
        ));
    }
    rows.push(("the method's budget on the task".to_string(), Sample::Rule));
    rows
}

/// The figure's caption, naming the slots whose IQM is ∞ (`infinite`).
fn caption(infinite: &[String]) -> String {
    let infinite = if infinite.is_empty() {
        String::new()
    } else {
        format!(" (IQM ∞ here: {})", infinite.join("; "))
    };
    format!(
        "Every finished final run at a glance, per task and method, on one log scale of \
         training env steps (all workers): a dot per seed at its env steps to the target, a \
         ring per seed that never reached it drawn at its own budget (the env steps of its \
         last epoch; failed and missing runs not drawn), a grey level at the method's budget \
         on the task, and the env-steps table's IQM (diamond, never = ∞) with its 95 % \
         interval — an IQM of ∞ is a triangle at the budget, an interval end of ∞ drawn \
         there{infinite}"
    )
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn slots_and_runs_stay_inside_their_group_in_order() {
        for methods in 1..=8 {
            let w = slot_width(methods);
            for t in 0..3 {
                let mut last = t as f64;
                for k in 0..methods {
                    let c = slot_centre(t, k, methods);
                    let estimate = c + ESTIMATE_AT * w;
                    assert!(last < c - w / 2.0 + 1e-12, "slots overlap");
                    for i in 0..5 {
                        let x = run_x(c, w, i, 5);
                        assert!(x > last && x < estimate, "{methods} {t} {k} {i}");
                        last = x;
                    }
                    assert!(estimate < c + w / 2.0);
                    last = estimate;
                }
                assert!(last < (t + 1) as f64);
            }
        }
        assert_eq!(at_most(f64::INFINITY, 5e4), 5e4);
        assert_eq!(at_most(0.5, 5e4), 0.5);
    }
}
