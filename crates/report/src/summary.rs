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

use crate::figures::{method_index, FigureSpec};
use crate::measures::Measure;
use crate::plot::{LineChart, Mark, MarkKind, Marks, Sample, Whisker, PALETTE};
use crate::stats::Interval;
use crate::study::Study;
use crate::tables::{RunResult, Tables};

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

/// The summary figure, or `None` while no final run has finished.
pub fn summary_figure(study: &Study, tables: &Tables) -> Option<FigureSpec> {
    let m = &study.manifest;
    let epochs = tables
        .measures
        .iter()
        .find(|t| t.measure == Measure::Epochs)?;
    let n_methods = m.methods.len();
    let width = slot_width(n_methods);
    let seeds = m.final_seeds.len();
    let mut marks = Marks::default();
    let mut finished_methods = vec![false; n_methods];
    let mut infinite: Vec<String> = Vec::new();
    let mut y_top: f64 = 1.0;
    for (t, task) in m.tasks.iter().enumerate() {
        for method in &m.methods {
            let k = method_index(study, &method.name);
            let colour = PALETTE[k % PALETTE.len()];
            let centre = slot_centre(t, k, n_methods);
            let cap = f64::from(study.cap_of(&method.name, &task.name).max(1));
            let runs: Vec<_> = tables
                .runs
                .iter()
                .filter(|r| r.method == method.name && r.task == task.name)
                .collect();
            let n = seeds.max(runs.len());
            for (j, r) in runs.iter().enumerate() {
                let i = m.final_seeds.iter().position(|s| *s == r.seed).unwrap_or(j);
                let (y, kind) = match &r.result {
                    RunResult::Reached(at) => (f64::from(at.epochs) / cap, MarkKind::Dot),
                    RunResult::Never { .. } => (1.0, MarkKind::Ring),
                    RunResult::Failed(_) | RunResult::Missing => continue,
                };
                finished_methods[k] = true;
                y_top = y_top.max(y);
                marks.marks.push(Mark {
                    at: (run_x(centre, width, i, n), y),
                    colour,
                    kind,
                });
            }
            let cell = epochs
                .cells
                .iter()
                .find(|c| c.method == method.name && c.task == task.name);
            if let Some(Interval { estimate, lo, hi }) = cell.and_then(|c| c.iqm) {
                let (estimate, lo, hi) = (estimate / cap, lo / cap, hi / cap);
                if !estimate.is_finite() {
                    infinite.push(format!("{} on {}", method.name, task.name));
                }
                let x = centre + ESTIMATE_AT * width;
                for v in [estimate, lo, hi].into_iter().filter(|v| v.is_finite()) {
                    y_top = y_top.max(v);
                }
                marks.whiskers.push(Whisker {
                    x,
                    lo: at_most_cap(lo),
                    hi: at_most_cap(hi),
                    colour,
                });
                marks.marks.push(Mark {
                    at: (x, at_most_cap(estimate)),
                    colour,
                    kind: MarkKind::Diamond,
                });
            }
        }
    }
    if marks.marks.is_empty() {
        return None;
    }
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
    for (k, method) in m.methods.iter().enumerate() {
        if !finished_methods[k] {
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
        marks
            .legend
            .push((label, Sample::Colour(PALETTE[k % PALETTE.len()])));
    }
    marks.legend.extend([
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
    let y_desc = if own_caps {
        "epochs to the target ÷ the cap".to_string()
    } else {
        format!("epochs to the target ÷ the cap ({} epochs)", m.max_epochs)
    };
    let infinite = if infinite.is_empty() {
        String::new()
    } else {
        format!(" (IQM ∞ here: {})", infinite.join("; "))
    };
    Some(FigureSpec {
        stem: STEM.into(),
        caption: format!(
            "Every finished final run at a glance, per task and method: a dot per seed at its \
             epochs to the target ÷ its method's cap, a ring on the cap line (1.0) per seed \
             that never reached it (failed and missing runs not drawn), and the epochs table's \
             IQM (diamond, never = ∞) with its 95 % interval — an IQM or interval end of ∞ \
             drawn at the cap{infinite}; fractions of the cap put methods with env-step \
             budgets on one axis"
        ),
        chart: LineChart {
            title: "Epochs to the target, every finished run (÷ the cap)".into(),
            x_desc: "task".into(),
            y_desc,
            x_range: (0.0, m.tasks.len().max(1) as f64),
            y_range: (0.0, (y_top * 1.1).max(1.1)),
            integer_x: false,
            lines: Vec::new(),
            reference: Some((1.0, "the cap (1.0)".into())),
            marks,
        },
    })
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
