//! Charts of a study while it runs (`gadrl serve` draws them on each request, from the files
//! as they are then): a tune's fitness per evaluation with its best so far, and the test
//! success of each final run of a method on a task, running runs included.

use gadrl_core::{ProgressRow, StopRule};
use plotters::style::RGBColor;

use crate::plot::{
    padded_range, Line, LineChart, Mark, MarkKind, Marks, Sample, Scale, PALETTE, SERIES_WIDTH,
};
use crate::study::TuneData;

/// One final run's curve so far: its seed, its complete `progress.csv` rows, and whether it
/// has finished (`run.json`).
#[derive(Debug, Clone)]
pub struct RunCurve {
    /// The seed.
    pub seed: u64,
    /// Its rows so far.
    pub rows: Vec<ProgressRow>,
    /// Whether it has finished.
    pub finished: bool,
}

/// A tune's fitness per evaluation in ask order: each measured evaluation a dot, each pruned
/// one a ring at the score it was told (a bound), the best measured fitness so far a line,
/// the chosen set a red diamond. `colour` is its method's (the report's palette index).
/// `None` before its first record.
pub fn evaluation_chart(tune: &TuneData, colour: usize) -> Option<LineChart> {
    if tune.evaluations.is_empty() {
        return None;
    }
    let c = PALETTE[colour % PALETTE.len()];
    let mut marks = Vec::new();
    let mut best_line = Vec::new();
    let mut best: Option<f64> = None;
    for e in &tune.evaluations {
        let x = e.index as f64 + 1.0;
        if e.has_measured_fitness() {
            marks.push(Mark {
                at: (x, e.fitness),
                colour: c,
                kind: MarkKind::Dot,
            });
            best = Some(best.map_or(e.fitness, |b| b.max(e.fitness)));
        } else if e.fitness.is_finite() {
            marks.push(Mark {
                at: (x, e.fitness),
                colour: c,
                kind: MarkKind::Ring,
            });
        }
        if let Some(b) = best {
            best_line.push((x, b));
        }
    }
    if let Some(chosen) = &tune.chosen {
        if let Some(e) = tune.evaluations.iter().find(|e| e.index == chosen.index) {
            marks.push(Mark {
                at: (e.index as f64 + 1.0, e.fitness),
                colour: RGBColor(214, 39, 40),
                kind: MarkKind::Diamond,
            });
        }
    }
    let n = tune
        .evaluations
        .iter()
        .map(|e| e.index + 1)
        .max()
        .unwrap_or(1);
    let y_range = padded_range(marks.iter().map(|m| m.at.1));
    Some(LineChart {
        title: format!("{} on {} — tune", tune.method, tune.task),
        x_desc: "evaluation (ask order)".into(),
        y_desc: "fitness (higher is better)".into(),
        x_range: (0.0, n as f64 + 1.0),
        y_range,
        integer_x: true,
        x_scale: Scale::Linear,
        y_scale: Scale::Linear,
        lines: vec![Line {
            label: "best measured so far".into(),
            colour: c,
            points: best_line,
            width: SERIES_WIDTH,
            marker: 0,
            band: Vec::new(),
        }],
        reference: None,
        marks: Marks {
            marks,
            legend: vec![
                ("a measured evaluation".into(), Sample::Mark(MarkKind::Dot)),
                (
                    "pruned: the bound it was told".into(),
                    Sample::Mark(MarkKind::Ring),
                ),
                ("the chosen set".into(), Sample::Mark(MarkKind::Diamond)),
            ],
            ..Marks::default()
        },
    })
}

/// The test success of each final run of `method` on `task` against its training env steps
/// (linear axis), one line per seed (a run still going is labelled "running"), with
/// the task's target; `None` while no run has a complete epoch.
pub fn run_curves_chart(
    method: &str,
    task: &str,
    stop: &StopRule,
    runs: &[RunCurve],
) -> Option<LineChart> {
    let lines: Vec<Line> = runs
        .iter()
        .enumerate()
        .filter(|(_, r)| !r.rows.is_empty())
        .map(|(i, r)| Line {
            label: format!(
                "seed {}{}",
                r.seed,
                if r.finished { "" } else { " (running)" }
            ),
            colour: PALETTE[i % PALETTE.len()],
            points: r
                .rows
                .iter()
                .map(|row| (row.env_steps as f64, row.test_success_rate))
                .collect(),
            width: 1,
            marker: 2,
            band: Vec::new(),
        })
        .collect();
    if lines.is_empty() {
        return None;
    }
    let max_x = lines
        .iter()
        .flat_map(|l| l.points.iter().map(|p| p.0))
        .fold(1.0, f64::max);
    let (threshold, label) = match *stop {
        StopRule::FirstReach { threshold } => (threshold, format!("target ≥ {threshold:?}")),
        StopRule::Consecutive { n, threshold } => {
            (threshold, format!("target: {n} in a row ≥ {threshold:?}"))
        }
    };
    Some(LineChart {
        title: format!("{method} on {task} — final runs"),
        x_desc: "training env steps".into(),
        y_desc: "test success rate".into(),
        x_range: (0.0, max_x * 1.02),
        y_range: (-0.02, 1.02),
        integer_x: false,
        x_scale: Scale::Linear,
        y_scale: Scale::Linear,
        lines,
        reference: Some((threshold, label)),
        marks: Marks::default(),
    })
}
