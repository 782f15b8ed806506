//! The paper's GA-progress panels: for every tune, per fitness evaluation in ask order, the
//! median test return, the epochs trained to the target and the median test success —
//! three figures per tuned task (`ga-progress-<task>-reward`, `-epochs`, `-success`), one
//! series per tune so the GA and random search of a task share each panel.

use gadrl_core::Evaluation;

use crate::figures::{method_index, FigureSpec};
use crate::format::file_stem;
use crate::plot::{nested, padded_range, Line, LineChart, Marks, Scale, PALETTE, SERIES_WIDTH};
use crate::stats::{mean, quantile, sorted};
use crate::study::{Study, TuneData};

/// A tune's series: its method's index (the colour), the tune, and (x, panel values) per
/// evaluation.
type Series<'a> = (usize, &'a TuneData, Vec<(f64, [f64; 3])>);

/// One evaluation's three panel values: median test return over its epochs, epochs (to
/// the target, else trained), median test success over its epochs — each averaged over
/// its seeds. `None` for an evaluation without curves (failed, or a function objective).
pub fn panel_values(e: &Evaluation) -> Option<[f64; 3]> {
    let runs: Vec<_> = e.runs.iter().filter(|r| !r.success.is_empty()).collect();
    if runs.is_empty() {
        return None;
    }
    let median = |x: &[f64]| quantile(&sorted(x), 0.5);
    let reward: Vec<f64> = runs.iter().filter_map(|r| median(&r.returns)).collect();
    let success: Vec<f64> = runs.iter().filter_map(|r| median(&r.success)).collect();
    let epochs: Vec<f64> = runs
        .iter()
        .map(|r| f64::from(r.epochs_to_target.unwrap_or(r.success.len() as u32)))
        .collect();
    Some([mean(&reward)?, mean(&epochs)?, mean(&success)?])
}

/// The three panels: file-stem suffix, y axis, and what the caption says is drawn.
const PANELS: [(&str, &str, &str); 3] = [
    (
        "reward",
        "median test return",
        "median test return over the epochs",
    ),
    (
        "epochs",
        "epochs",
        "epochs to the target (epochs trained when it was not reached or was pruned)",
    ),
    (
        "success",
        "median test success",
        "median test success over the epochs",
    ),
];

/// The three panels of every task that was tuned on.
pub fn ga_progress_figures(study: &Study) -> Vec<FigureSpec> {
    let mut out = Vec::new();
    for task in &study.manifest.tasks {
        let tunes: Vec<&TuneData> = study
            .tunes
            .iter()
            .filter(|t| t.task == task.name && t.evaluations.iter().any(|e| !e.runs.is_empty()))
            .collect();
        if tunes.is_empty() {
            continue;
        }
        let series = tune_series(study, &tunes);
        let max_x = series
            .iter()
            .flat_map(|s| s.2.iter().map(|p| p.0))
            .fold(1.0, f64::max);
        out.extend((0..PANELS.len()).map(|p| panel_figure(&task.name, &series, max_x, p)));
    }
    out
}

/// Each tune's series: per evaluation with curves, its 1-based ask index and panel values.
fn tune_series<'a>(study: &Study, tunes: &[&'a TuneData]) -> Vec<Series<'a>> {
    tunes
        .iter()
        .map(|tune| {
            let k = method_index(study, &tune.method);
            let points = tune
                .evaluations
                .iter()
                .filter_map(|e| panel_values(e).map(|v| ((e.index + 1) as f64, v)))
                .collect();
            (k, *tune, points)
        })
        .collect()
}

/// Panel `p` ([`PANELS`]) of `task`: one line per tune, x up to `max_x`.
fn panel_figure(task: &str, series: &[Series], max_x: f64, p: usize) -> FigureSpec {
    let (stem, y_desc, what) = PANELS[p];
    let lines: Vec<Line> = series
        .iter()
        .enumerate()
        .map(|(i, (k, tune, points))| Line {
            label: tune.method.clone(),
            colour: PALETTE[k % PALETTE.len()],
            points: points.iter().map(|(x, v)| (*x, v[p])).collect(),
            width: SERIES_WIDTH,
            // Smaller markers for each later tune, so equal values show as rings.
            marker: nested(i, series.len(), SERIES_WIDTH, 2).1,
            band: Vec::new(),
        })
        .collect();
    let y_range = if stem == "success" {
        (-0.02, 1.02)
    } else {
        padded_range(lines.iter().flat_map(|l| l.points.iter().map(|p| p.1)))
    };
    FigureSpec {
        stem: format!("ga-progress-{}-{stem}", file_stem(task)),
        caption: format!(
            "{task}: {what}, per fitness evaluation in the order they were asked (the \
             paper's GA-progress panels); failed evaluations left out"
        ),
        chart: LineChart {
            title: format!("{task} — {y_desc} per evaluation"),
            x_desc: "fitness evaluation".into(),
            y_desc: y_desc.into(),
            x_range: (0.0, max_x * 1.02),
            y_range,
            integer_x: true,
            x_scale: Scale::Linear,
            y_scale: Scale::Linear,
            lines,
            reference: None,
            marks: Marks::default(),
        },
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use gadrl_core::{EvalStatus, Hyperparams, SeedRun, EVALUATION_SCHEMA};

    fn evaluation(runs: Vec<SeedRun>) -> Evaluation {
        Evaluation {
            schema: EVALUATION_SCHEMA,
            index: 0,
            batch: None,
            genome: None,
            hyperparams: Hyperparams::default(),
            seeds: runs.iter().map(|r| r.seed).collect(),
            status: EvalStatus::Ok,
            cached_of: None,
            fitness: 0.5,
            epochs_to_target: None,
            epochs_trained: 3,
            runs,
            value: None,
            wall_s: 1.0,
        }
    }

    #[test]
    fn panel_values_are_per_seed_medians_averaged() {
        let a = SeedRun {
            seed: 1,
            epochs_to_target: Some(3),
            success: vec![0.1, 0.5, 0.9],
            returns: vec![-40.0, -20.0, -5.0],
        };
        let b = SeedRun {
            seed: 2,
            epochs_to_target: None,
            success: vec![0.0, 0.2, 0.3, 0.4],
            returns: vec![-50.0, -45.0, -40.0, -30.0],
        };
        let v = panel_values(&evaluation(vec![a, b])).unwrap();
        // Medians: return −20 and −42.5; success 0.5 and 0.25; epochs 3 and 4 (never: trained).
        assert_eq!(v, [-31.25, 3.5, 0.375]);
        assert_eq!(panel_values(&evaluation(vec![])), None);
    }
}
