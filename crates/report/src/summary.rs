//! The summary figure `summary-epochs`: the epochs table at a glance. Per task (a group on a
//! categorical x axis) and method (side by side inside it, coloured by its manifest index),
//! every finished final run is one mark — a dot at its epochs to the target, a ring at the
//! cap when it never reached the target — beside the cell's IQM (a diamond) and its 95 %
//! bootstrap interval (a whisker), the very numbers of the epochs table. Failed and missing
//! runs have no mark.
//!
//! **y is epochs ÷ the run's cap** ([`Study::cap_of`]): methods with an env-step budget run
//! to a cap of their own epochs, so raw epochs would put them on another scale; as a
//! fraction of the cap every method shares one axis (the "All tasks" table's), the cap is
//! the reference line at 1.0, and a never-reached run sits exactly on it. An IQM or interval
//! end of ∞ (more than a quarter of the runs never reached the target) is drawn at the cap.

use std::fmt::Write;

use plotters::style::RGBColor;

use crate::figures::{method_index, FigureSpec};
use crate::measures::Measure;
use crate::plot::{LineChart, Mark, MarkKind, Marks, Sample, Whisker, PALETTE};
use crate::stats::Interval;
use crate::study::Study;
use crate::tables::{MeasureTable, RunResult, RunRow, Tables};

/// The figure's file stem.
pub const STEM: &str = "summary-epochs";

/// The part of a task's group its method slots fill (the rest parts the groups).
const GROUP_FILL: f64 = 0.8;

/// A slot's part the runs spread over (its left), and where the estimate sits (its right),
/// both from the slot's centre in slot widths.
const RUNS_FROM: f64 = -0.45;
const RUNS_SPAN: f64 = 0.5;
const ESTIMATE_AT: f64 = 0.25;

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

/// A fraction of the cap, an infinite one drawn at the cap (1.0).
fn at_most_cap(v: f64) -> f64 {
    if v.is_finite() {
        v
    } else {
        1.0
    }
}

/// One (task, method) slot of the figure: where it sits, its colour and the method's cap.
struct Slot {
    /// The slot's centre on the x axis.
    centre: f64,
    /// The slot's width.
    width: f64,
    /// The method's colour.
    colour: RGBColor,
    /// The method's cap on the task, in epochs (at least 1).
    cap: f64,
}

/// The figure's marks as they are gathered, slot by slot.
struct Gathered {
    /// The marks and whiskers so far.
    marks: Marks,
    /// Per method (manifest order): whether any of its runs has a mark.
    finished: Vec<bool>,
    /// `<method> on <task>` for each slot whose IQM is ∞.
    infinite: Vec<String>,
    /// The highest y drawn, at least the cap (1.0).
    y_top: f64,
}

impl Gathered {
    /// Every slot of `study`: its runs' marks and its IQM with its interval.
    fn of(study: &Study, tables: &Tables, epochs: &MeasureTable) -> Gathered {
        let m = &study.manifest;
        let n_methods = m.methods.len();
        let mut g = Gathered {
            marks: Marks::default(),
            finished: vec![false; n_methods],
            infinite: Vec::new(),
            y_top: 1.0,
        };
        for (t, task) in m.tasks.iter().enumerate() {
            for method in &m.methods {
                let k = method_index(study, &method.name);
                let slot = Slot {
                    centre: slot_centre(t, k, n_methods),
                    width: slot_width(n_methods),
                    colour: PALETTE[k % PALETTE.len()],
                    cap: f64::from(study.cap_of(&method.name, &task.name).max(1)),
                };
                let runs: Vec<&RunRow> = tables
                    .runs
                    .iter()
                    .filter(|r| r.method == method.name && r.task == task.name)
                    .collect();
                if g.runs(&slot, &runs, &m.final_seeds) {
                    g.finished[k] = true;
                }
                let cell = epochs
                    .cells
                    .iter()
                    .find(|c| c.method == method.name && c.task == task.name);
                if let Some(iqm) = cell.and_then(|c| c.iqm) {
                    if g.estimate(&slot, iqm) {
                        g.infinite.push(format!("{} on {}", method.name, task.name));
                    }
                }
            }
        }
        g
    }

    /// A dot per run of the slot that reached the target, a ring at the cap per run that
    /// never did, spread in seed order; whether any run had a mark.
    fn runs(&mut self, slot: &Slot, runs: &[&RunRow], final_seeds: &[u64]) -> bool {
        let n = final_seeds.len().max(runs.len());
        let mut any = false;
        for (j, r) in runs.iter().enumerate() {
            let i = final_seeds.iter().position(|s| *s == r.seed).unwrap_or(j);
            let (y, kind) = match &r.result {
                RunResult::Reached(at) => (f64::from(at.epochs) / slot.cap, MarkKind::Dot),
                RunResult::Never { .. } => (1.0, MarkKind::Ring),
                RunResult::Failed(_) | RunResult::Missing => continue,
            };
            any = true;
            self.y_top = self.y_top.max(y);
            self.marks.marks.push(Mark {
                at: (run_x(slot.centre, slot.width, i, n), y),
                colour: slot.colour,
                kind,
            });
        }
        any
    }

    /// The slot's IQM (a diamond) and its interval (a whisker), in epochs ÷ cap, an ∞ drawn
    /// at the cap; whether the IQM is ∞.
    fn estimate(&mut self, slot: &Slot, iqm: Interval) -> bool {
        let Interval { estimate, lo, hi } = iqm;
        let (estimate, lo, hi) = (estimate / slot.cap, lo / slot.cap, hi / slot.cap);
        let x = slot.centre + ESTIMATE_AT * slot.width;
        for v in [estimate, lo, hi].into_iter().filter(|v| v.is_finite()) {
            self.y_top = self.y_top.max(v);
        }
        self.marks.whiskers.push(Whisker {
            x,
            lo: at_most_cap(lo),
            hi: at_most_cap(hi),
            colour: slot.colour,
        });
        self.marks.marks.push(Mark {
            at: (x, at_most_cap(estimate)),
            colour: slot.colour,
            kind: MarkKind::Diamond,
        });
        !estimate.is_finite()
    }
}

/// The summary figure, or `None` while no final run has finished.
pub fn summary_figure(study: &Study, tables: &Tables) -> Option<FigureSpec> {
    let m = &study.manifest;
    let epochs = tables
        .measures
        .iter()
        .find(|t| t.measure == Measure::Epochs)?;
    let g = Gathered::of(study, tables, epochs);
    if g.marks.marks.is_empty() {
        return None;
    }
    let mut marks = g.marks;
    marks.categories = m
        .tasks
        .iter()
        .enumerate()
        .map(|(t, task)| (t as f64 + 0.5, task.name.clone()))
        .collect();
    marks.separators = (1..m.tasks.len()).map(|t| t as f64).collect();
    // The caps in the legend when a method's differ from the study's max_epochs.
    let own_caps = m.methods.iter().any(|method| {
        m.tasks
            .iter()
            .any(|t| study.cap_of(&method.name, &t.name) != m.max_epochs)
    });
    marks.legend = legend(study, &g.finished, own_caps);
    let y_desc = if own_caps {
        "epochs to the target ÷ the cap".to_string()
    } else {
        format!("epochs to the target ÷ the cap ({} epochs)", m.max_epochs)
    };
    Some(FigureSpec {
        stem: STEM.into(),
        caption: caption(&g.infinite),
        chart: LineChart {
            title: "Epochs to the target, every finished run (÷ the cap)".into(),
            x_desc: "task".into(),
            y_desc,
            x_range: (0.0, m.tasks.len().max(1) as f64),
            y_range: (0.0, (g.y_top * 1.1).max(1.1)),
            integer_x: false,
            lines: Vec::new(),
            reference: Some((1.0, "the cap (1.0)".into())),
            marks,
        },
    })
}

/// The legend: a colour per method with a mark (`finished`), with its caps when some
/// method's differ from the study's (`own_caps`), then the three kinds of mark.
fn legend(study: &Study, finished: &[bool], own_caps: bool) -> Vec<(String, Sample)> {
    let m = &study.manifest;
    let mut rows = Vec::new();
    for (k, method) in m.methods.iter().enumerate() {
        if !finished[k] {
            continue;
        }
        let mut label = method.name.clone();
        if own_caps {
            let caps: Vec<u32> = m
                .tasks
                .iter()
                .map(|t| study.cap_of(&method.name, &t.name))
                .collect();
            if caps.iter().all(|c| *c == caps[0]) {
                let _ = write!(label, " (cap {} epochs)", caps[0]);
            } else {
                // In the x axis's task order; task names would not fit the legend.
                let per_task: Vec<String> = caps.iter().map(u32::to_string).collect();
                let _ = write!(label, " (caps {} epochs, by task)", per_task.join(" / "));
            }
        }
        rows.push((label, Sample::Colour(PALETTE[k % PALETTE.len()])));
    }
    rows.extend([
        (
            "reached the target: one run".to_string(),
            Sample::Mark(MarkKind::Dot),
        ),
        (
            "never reached: one run, at the cap".to_string(),
            Sample::Mark(MarkKind::Ring),
        ),
        (
            "IQM and its 95 % CI (∞: at the cap)".to_string(),
            Sample::MarkOnWhisker(MarkKind::Diamond),
        ),
    ]);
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
        "Every finished final run at a glance, per task and method: a dot per seed at its \
         epochs to the target ÷ its method's cap, a ring on the cap line (1.0) per seed \
         that never reached it (failed and missing runs not drawn), and the epochs table's \
         IQM (diamond, never = ∞) with its 95 % interval — an IQM or interval end of ∞ \
         drawn at the cap{infinite}; fractions of the cap put methods with env-step \
         budgets on one axis"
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
        assert_eq!(at_most_cap(f64::INFINITY), 1.0);
        assert_eq!(at_most_cap(0.5), 0.5);
    }
}
