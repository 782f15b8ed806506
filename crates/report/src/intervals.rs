//! rliable's interval estimates (Agarwal et al., 2021), as figures:
//!
//! - `intervals-env_steps`: per task (a group on a categorical x axis) and method (side by
//!   side inside it, in its colour), the env-steps table's IQM (a diamond) with its 95 %
//!   bootstrap interval (a whisker) on one log scale of training env steps, and the method's
//!   budget on the task (a grey level) — the summary figure's estimates without its runs, so
//!   the intervals can be compared by eye. An IQM of ∞ is a triangle pointing up at the
//!   budget and an interval end of ∞ is drawn there, as on the summary.
//! - `probability-of-improvement`: per ordered pair of tuned methods (X before Y, as
//!   `improvement.csv`), P(X > Y) (a diamond in X's colour) with its stratified 95 %
//!   bootstrap interval (a whisker) on a linear 0–1 axis, the reference line at 0.5: an
//!   interval that excludes 0.5 separates the two.

use std::fmt::Write;

use crate::figures::{log_range, method_index, FigureSpec};
use crate::improvement::ImprovementRow;
use crate::plot::{LineChart, Mark, MarkKind, Marks, Sample, Scale, Whisker, PALETTE};
use crate::study::Study;
use crate::summary::{
    budget, env_steps_table, estimate_legend, method_legend, push_estimate, runs_of, slot_centre,
    slot_width, task_groups, Slot,
};
use crate::tables::Tables;

/// The interval-estimates figure's file stem.
pub const INTERVALS_STEM: &str = "intervals-env_steps";

/// The probability-of-improvement figure's file stem.
pub const IMPROVEMENT_STEM: &str = "probability-of-improvement";

/// The interval-estimates figure, or `None` while no (task, method) has an IQM.
pub fn interval_figure(study: &Study, tables: &Tables) -> Option<FigureSpec> {
    let m = &study.manifest;
    let steps = env_steps_table(tables)?;
    let mut marks = Marks::default();
    let mut drawn = vec![false; m.methods.len()];
    let mut ys = Vec::new();
    let mut infinite = Vec::new();
    for (t, task) in m.tasks.iter().enumerate() {
        for method in &m.methods {
            let k = method_index(study, &method.name);
            let cell = steps
                .cells
                .iter()
                .find(|c| c.method == method.name && c.task == task.name);
            let (Some(budget), Some(iqm)) = (
                budget(&runs_of(tables, &method.name, &task.name)),
                cell.and_then(|c| c.iqm),
            ) else {
                continue;
            };
            let slot = Slot {
                centre: slot_centre(t, k, m.methods.len()),
                width: slot_width(m.methods.len()),
                colour: PALETTE[k % PALETTE.len()],
                budget,
            };
            let (y, inf) = push_estimate(&mut marks, &slot, slot.centre, iqm);
            ys.extend(y);
            ys.push(iqm.estimate);
            if inf {
                infinite.push(format!("{} on {}", method.name, task.name));
            }
            drawn[k] = true;
        }
    }
    if marks.marks.is_empty() {
        return None;
    }
    task_groups(study, &mut marks);
    marks.legend = method_legend(study, &drawn);
    marks.legend.extend(estimate_legend(!infinite.is_empty()));
    let mut caption = "Interval estimates (rliable's): per task and method, the IQM of training \
        env steps to the target over the final runs (never reached = ∞; the env-steps table's \
        IQM column) with its 95 % percentile-bootstrap interval, on one log scale, and a grey \
        level at the method's budget on the task; an IQM of ∞ is a triangle at the budget, an \
        interval end of ∞ drawn there. Lower is better; intervals that do not overlap separate \
        two methods"
        .to_string();
    if !infinite.is_empty() {
        let _ = write!(caption, " (IQM ∞ here: {})", infinite.join("; "));
    }
    Some(FigureSpec {
        stem: INTERVALS_STEM.into(),
        caption,
        chart: LineChart {
            title: "IQM env steps to the target, 95 % CI (log)".into(),
            x_desc: "task".into(),
            y_desc: "IQM training env steps to the target (log)".into(),
            x_range: (0.0, m.tasks.len().max(1) as f64),
            y_range: log_range(ys.into_iter()),
            integer_x: false,
            x_scale: Scale::Linear,
            y_scale: Scale::Log,
            lines: Vec::new(),
            reference: None,
            marks,
        },
    })
}

/// The longest ending every name shares that starts at a `+` or a space and leaves each
/// name something before it (`+DDPG+HER` of `GA+DDPG+HER` and `RS+DDPG+HER`); empty if none.
pub fn common_suffix<'a>(names: &[&'a str]) -> &'a str {
    let Some(first) = names.first() else {
        return "";
    };
    first
        .char_indices()
        .filter(|(i, c)| *i > 0 && (*c == '+' || *c == ' '))
        .map(|(i, _)| &first[i..])
        .find(|suffix| {
            names
                .iter()
                .all(|n| n.len() > suffix.len() && n.ends_with(suffix))
        })
        .unwrap_or("")
}

/// The probability-of-improvement figure of `rows`, or `None` without any.
pub fn improvement_figure(study: &Study, rows: &[ImprovementRow]) -> Option<FigureSpec> {
    if rows.is_empty() {
        return None;
    }
    let names: Vec<&str> = rows
        .iter()
        .flat_map(|r| [r.x.as_str(), r.y.as_str()])
        .collect();
    let suffix = common_suffix(&names);
    let short = |n: &str| n[..n.len() - suffix.len()].to_string();
    let mut marks = Marks::default();
    let mut drawn = vec![false; study.manifest.methods.len()];
    for (i, r) in rows.iter().enumerate() {
        let k = method_index(study, &r.x);
        drawn[k] = true;
        let colour = PALETTE[k % PALETTE.len()];
        let x = i as f64 + 0.5;
        marks.whiskers.push(Whisker {
            x,
            lo: r.p.lo,
            hi: r.p.hi,
            colour,
        });
        marks.marks.push(Mark {
            at: (x, r.p.estimate),
            colour,
            kind: MarkKind::Diamond,
        });
        marks
            .categories
            .push((x, format!("{} > {}", short(&r.x), short(&r.y))));
    }
    marks.separators = (1..rows.len()).map(|i| i as f64).collect();
    marks.legend = method_legend(study, &drawn)
        .into_iter()
        .map(|(name, s)| (format!("X = {name}"), s))
        .collect();
    marks.legend.push((
        "P(X > Y), 95 % CI".to_string(),
        Sample::MarkOnWhisker(MarkKind::Diamond),
    ));
    let tasks = rows.iter().map(|r| r.tasks).max().unwrap_or(0);
    let named = if suffix.is_empty() {
        String::new()
    } else {
        format!(" (each name without its common “{suffix}”)")
    };
    Some(FigureSpec {
        stem: IMPROVEMENT_STEM.into(),
        caption: format!(
            "Probability of improvement (rliable's) of each pair of tuned methods{named}: \
             P(X > Y), the chance that a final run of X drawn at random needs fewer epochs to \
             the target than one of Y on the same task (never reached = ∞, ties half), \
             averaged over the tasks both ran (up to {tasks}), with its 95 % stratified \
             bootstrap interval (`improvement.csv`); an interval that excludes 0.5 separates \
             the two"
        ),
        chart: LineChart {
            title: "Probability of improvement, P(X > Y), 95 % CI".into(),
            x_desc: if suffix.is_empty() {
                "X > Y".into()
            } else {
                format!("X > Y (each name without “{suffix}”)")
            },
            y_desc: "P(X > Y)".into(),
            x_range: (0.0, rows.len() as f64),
            y_range: (-0.02, 1.02),
            integer_x: false,
            x_scale: Scale::Linear,
            y_scale: Scale::Linear,
            lines: Vec::new(),
            reference: Some((0.5, "0.5: neither is better".into())),
            marks,
        },
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_common_suffix_starts_at_a_separator_and_leaves_a_name() {
        assert_eq!(common_suffix(&["GA+DDPG+HER", "RS+DDPG+HER"]), "+DDPG+HER");
        assert_eq!(common_suffix(&["GA+DDPG+HER", "TPE+DDPG+HER"]), "+DDPG+HER");
        // "DDPG+HER" itself would be left empty: only "+HER" is common to all three.
        assert_eq!(
            common_suffix(&["GA+DDPG+HER", "DDPG+HER", "RS+DDPG+HER"]),
            "+HER"
        );
        assert_eq!(common_suffix(&["GA", "RS"]), "");
        assert_eq!(common_suffix(&[]), "");
    }
}
