//! The report's figures, as [`LineChart`]s built from a loaded [`Study`]:
//! `success-<task>` and `return-<task>` (test success and test return of the final runs
//! against training env steps on a log axis, each run [`smoothed`], one median series per
//! method with its interquartile band), `tune-progress-<task>` (best-so-far and mean fitness per
//! optimizer batch of every tune on the task, so the GA and random search share a figure)
//! and `sweep-<name>` (one success curve per swept value).

use std::collections::BTreeMap;

use gadrl_core::{Evaluation, ProgressRow, StopRule};
use plotters::style::RGBColor;

use crate::format::{file_stem, value_text};
use crate::plot::{nested, padded_range, Line, LineChart, Marks, Scale, PALETTE, SERIES_WIDTH};
use crate::stats::{quantile, sorted};
use crate::study::{RunState, Study, TuneData};

/// Records per generation when a record carries no `batch` (records before gadrl kept it).
pub const FALLBACK_BATCH: u64 = 10;

/// A figure to write: its file stem (`<stem>.png`, `<stem>.svg`), what it shows, and the
/// chart.
#[derive(Debug, Clone)]
pub struct FigureSpec {
    /// The file stem inside `report/`.
    pub stem: String,
    /// A one-line caption for `report.md`.
    pub caption: String,
    /// The chart.
    pub chart: LineChart,
}

/// The reference line of a task's stop rule: its threshold and legend text.
fn target(stop: &StopRule) -> (f64, String) {
    match *stop {
        StopRule::FirstReach { threshold } => (threshold, format!("target: first ≥ {threshold:?}")),
        StopRule::Consecutive { n, threshold } => {
            (threshold, format!("target: {n} in a row ≥ {threshold:?}"))
        }
    }
}

/// Each epoch of one run: (its env steps so far, a value).
type Curve = BTreeMap<u32, (u64, f64)>;

/// The half-width of the moving window, in tenths of the epoch: epoch `e` is smoothed over
/// the epochs `e − ⌊e/10⌋ ..= e + ⌊e/10⌋` of its run.
pub const SMOOTHING_TENTHS: u32 = 1;

/// A run's values smoothed by a centred moving mean: each epoch `e` the mean over the run's
/// epochs within `±⌊e · SMOOTHING_TENTHS / 10⌋` of it (clipped at its first and last epoch).
/// The window is about a constant width on a log axis of env steps: no smoothing below
/// epoch 10, ±2 epochs at 20, ±100 at 1,000; a monotone curve stays monotone.
pub fn smoothed(curve: &Curve) -> Curve {
    curve
        .iter()
        .map(|(&e, &(x, _))| {
            let h = e * SMOOTHING_TENTHS / 10;
            let window: Vec<f64> = curve
                .range(e.saturating_sub(h)..=e.saturating_add(h))
                .map(|(_, (_, v))| *v)
                .collect();
            let mean = window.iter().sum::<f64>() / window.len() as f64;
            (e, (x, mean))
        })
        .collect()
}

/// Method `k`'s series over its runs' `curves`, each [`smoothed`]: per epoch, at the median
/// env steps of the runs that have it, the median of their smoothed values with the 25–75 %
/// band.
fn smoothed_line(label: String, k: usize, curves: &[Curve]) -> Line {
    let curves: Vec<Curve> = curves.iter().map(smoothed).collect();
    let last = curves
        .iter()
        .filter_map(|c| c.keys().next_back().copied())
        .max()
        .unwrap_or(0);
    let mut points = Vec::new();
    let mut band = Vec::new();
    for e in 1..=last {
        let at: Vec<(u64, f64)> = curves.iter().filter_map(|c| c.get(&e).copied()).collect();
        let steps = sorted(&at.iter().map(|(n, _)| *n as f64).collect::<Vec<_>>());
        let values = sorted(&at.iter().map(|(_, v)| *v).collect::<Vec<_>>());
        if let (Some(x), Some(q1), Some(med), Some(q3)) = (
            quantile(&steps, 0.5),
            quantile(&values, 0.25),
            quantile(&values, 0.5),
            quantile(&values, 0.75),
        ) {
            points.push((x, med));
            band.push((x, q1, q3));
        }
    }
    Line {
        label,
        colour: PALETTE[k % PALETTE.len()],
        points,
        width: SERIES_WIDTH,
        marker: 0,
        band,
    }
}

/// Per finished final run of (`method`, `task`): (env steps, `value` of the row) by epoch.
/// Where runs stopped at the target (`stop_at_target`), every curve ends at the epoch the
/// first of them stopped: past it the median would be over the slower runs only.
fn seed_curves(
    study: &Study,
    method: &str,
    task: &str,
    value: fn(&ProgressRow) -> f64,
) -> Vec<Curve> {
    let finished: Vec<_> = study
        .runs_of(method, task)
        .filter_map(|r| match &r.state {
            RunState::Finished { record, rows } => Some((record, rows)),
            _ => None,
        })
        .collect();
    let end = finished
        .iter()
        .filter(|(record, _)| !record.config.trainer.run_to_cap)
        .filter_map(|(_, rows)| rows.last().map(|r| r.epoch))
        .min()
        .unwrap_or(u32::MAX);
    finished
        .iter()
        .map(|(_, rows)| {
            rows.iter()
                .take_while(|r| r.epoch <= end)
                .map(|r| (r.epoch, (r.env_steps, value(r))))
                .collect()
        })
        .collect()
}

/// Whether any final run on `task` stopped at its target, for the curves' captions.
fn stopped_at_target(study: &Study, task: &str) -> bool {
    study.finals.iter().any(|r| {
        r.task == task
            && matches!(&r.state, RunState::Finished { record, .. } if !record.config.trainer.run_to_cap)
    })
}

/// The captions' clause for curves of runs that stopped at the target.
fn stopped_clause(study: &Study, task: &str) -> &'static str {
    if stopped_at_target(study, task) {
        "; the runs stopped at the target (stop_at_target), so each series ends where its \
         method's first run stopped (the performance profile shows the rest)"
    } else {
        ""
    }
}

/// A log range around the positive finite `values`, padded by 3 % of its decades (at least
/// 0.04 of a decade, room for a mark) at each end; `1..10` when there are none.
pub fn log_range(values: impl Iterator<Item = f64>) -> (f64, f64) {
    let (lo, hi) = values
        .filter(|v| v.is_finite() && *v > 0.0)
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), v| {
            (a.min(v), b.max(v))
        });
    if lo > hi {
        return (1.0, 10.0);
    }
    let pad = 10f64.powf((0.03 * (hi / lo).log10()).max(0.04));
    (lo / pad, hi * pad)
}

/// How the learning curves are smoothed, for their captions.
const SMOOTHING: &str = "each run's curve smoothed by a centred moving mean over the epochs \
     within ±10 % of the epoch (none below epoch 10, ±2 epochs at 20, ±100 at 1,000: about \
     one width on the log axis)";

/// The learning curves of `task`: one smoothed series per method with a finished run of
/// `value` (its label from `label`) against env steps on a log axis; `None` without one.
fn curve_lines(
    study: &Study,
    task: &str,
    value: fn(&ProgressRow) -> f64,
    label: impl Fn(&str, usize) -> String,
) -> Option<Vec<Line>> {
    let lines: Vec<Line> = study
        .manifest
        .methods
        .iter()
        .enumerate()
        .filter_map(|(k, m)| {
            let curves = seed_curves(study, &m.name, task, value);
            (!curves.is_empty()).then(|| smoothed_line(label(&m.name, curves.len()), k, &curves))
        })
        .collect();
    (!lines.is_empty()).then_some(lines)
}

/// The x range of learning curves: their env steps, on a log axis.
fn steps_range(lines: &[Line]) -> (f64, f64) {
    log_range(lines.iter().flat_map(|l| l.points.iter().map(|p| p.0)))
}

/// The test success figure of every task: test success against training env steps (all
/// workers) on a log axis, so a method of 50 short epochs and one of 1,000 long ones both
/// show; each run smoothed ([`smoothed`]), the median over runs with the 25–75 % band.
pub fn success_figures(study: &Study) -> Vec<FigureSpec> {
    let mut out = Vec::new();
    for task in &study.manifest.tasks {
        let Some(lines) = curve_lines(
            study,
            &task.name,
            |r| r.test_success_rate,
            |m, n| format!("{m} (n = {n})"),
        ) else {
            continue;
        };
        let stem = format!("success-{}", file_stem(&task.name));
        out.push(FigureSpec {
            caption: format!(
                "{}: test success rate of the final runs against training env steps (all \
                 workers, log axis) — {SMOOTHING}; the median over runs with the 25–75 % \
                 band{}",
                task.name,
                stopped_clause(study, &task.name)
            ),
            chart: LineChart {
                title: format!(
                    "{} — test success (smoothed median, 25–75 % band)",
                    task.name
                ),
                x_desc: "training env steps (log)".into(),
                y_desc: "test success rate".into(),
                x_range: steps_range(&lines),
                y_range: (-0.02, 1.02),
                integer_x: false,
                x_scale: Scale::Log,
                y_scale: Scale::Linear,
                lines,
                reference: Some(target(&task.stop)),
                marks: Marks::default(),
            },
            stem,
        });
    }
    out
}

/// The test return figure of every task against training env steps (all workers) on a log
/// axis, smoothed as the success figure.
pub fn return_figures(study: &Study) -> Vec<FigureSpec> {
    let mut out = Vec::new();
    for task in &study.manifest.tasks {
        // Returns are only comparable within a reward kind: label each series with its.
        let Some(lines) = curve_lines(
            study,
            &task.name,
            |r| r.test_mean_return,
            |m, n| format!("{m}, {} (n = {n})", reward_kind(study, m, &task.name)),
        ) else {
            continue;
        };
        out.push(return_figure(
            &task.name,
            lines,
            stopped_clause(study, &task.name),
        ));
    }
    out
}

/// The reward kind (`sparse`, `dense`) the final runs of (`method`, `task`) trained on, `?`
/// when none says.
fn reward_kind(study: &Study, method: &str, task: &str) -> String {
    study
        .runs_of(method, task)
        .find_map(|r| match &r.state {
            RunState::Finished { record, .. } => record
                .config
                .task
                .get("reward")
                .and_then(|v| v.as_str())
                .map(String::from),
            _ => None,
        })
        .unwrap_or_else(|| "?".into())
}

/// The return figure of `task` from its `lines`.
fn return_figure(task: &str, lines: Vec<Line>, stopped: &str) -> FigureSpec {
    let y_range = padded_range(
        lines
            .iter()
            .flat_map(|l| l.band.iter().flat_map(|&(_, lo, hi)| [lo, hi])),
    );
    FigureSpec {
        stem: format!("return-{}", file_stem(task)),
        caption: format!(
            "{task}: mean test return against training env steps (all workers, log axis) — \
             {SMOOTHING}; the median over runs with the 25–75 % band. A sparse return counts \
             the steps away from the goal, a dense one sums the distances, so compare returns \
             within one reward kind only{stopped}"
        ),
        chart: LineChart {
            title: format!("{task} — test return (smoothed median, 25–75 % band)"),
            x_desc: "training env steps (log)".into(),
            y_desc: "mean test return".into(),
            x_range: steps_range(&lines),
            y_range,
            integer_x: false,
            x_scale: Scale::Log,
            y_scale: Scale::Linear,
            lines,
            reference: None,
            marks: Marks::default(),
        },
    }
}

/// The generation of a record: its `batch`, else its index ÷ [`FALLBACK_BATCH`].
pub fn generation(e: &Evaluation) -> u64 {
    e.batch.unwrap_or(e.index / FALLBACK_BATCH)
}

/// Per generation of a tune: (evaluations so far at its end, best measured fitness so far,
/// mean measured fitness of the generation). Failed and pruned records have no measured
/// fitness and count only in the evaluations; a generation without one has no mean.
pub fn tune_progress(tune: &TuneData) -> Vec<(u64, Option<f64>, Option<f64>)> {
    let mut by_gen: BTreeMap<u64, Vec<&Evaluation>> = BTreeMap::new();
    for e in &tune.evaluations {
        by_gen.entry(generation(e)).or_default().push(e);
    }
    let mut done = 0u64;
    let mut best: Option<f64> = None;
    by_gen
        .values()
        .map(|records| {
            done += records.len() as u64;
            let measured: Vec<f64> = records
                .iter()
                .filter(|e| e.has_measured_fitness())
                .map(|e| e.fitness)
                .collect();
            for f in &measured {
                best = Some(best.map_or(*f, |b| b.max(*f)));
            }
            let mean = crate::stats::mean(&measured);
            (done, best, mean)
        })
        .collect()
}

/// A method's position in the manifest: its colour in every figure.
pub fn method_index(study: &Study, method: &str) -> usize {
    study
        .manifest
        .methods
        .iter()
        .position(|m| m.name == method)
        .unwrap_or(0)
}

/// The tuning progress figure of every task that was tuned on.
pub fn tune_figures(study: &Study) -> Vec<FigureSpec> {
    let mut out = Vec::new();
    for task in &study.manifest.tasks {
        let tunes: Vec<&TuneData> = study
            .tunes
            .iter()
            .filter(|t| t.task == task.name && !t.evaluations.is_empty())
            .collect();
        if tunes.is_empty() {
            continue;
        }
        let mut lines = Vec::new();
        let mut max_x = 1u64;
        for (i, tune) in tunes.iter().enumerate() {
            let k = method_index(study, &tune.method);
            let optimizer = study
                .manifest
                .methods
                .get(k)
                .and_then(|m| m.tune.as_ref())
                .map_or("?", |t| t.optimizer.as_str());
            let colour = PALETTE[k % PALETTE.len()];
            let progress = tune_progress(tune);
            max_x = max_x.max(progress.last().map_or(0, |p| p.0));
            let point = |x: u64, y: Option<f64>| y.map(|y| (x as f64, y));
            // A marker per batch, so a one-batch tune still shows; each later tune narrower,
            // so equal curves show inside each other.
            let (width, marker) = nested(i, tunes.len(), SERIES_WIDTH, 3);
            lines.push(Line {
                label: format!("{} ({optimizer}): best so far", tune.method),
                colour,
                points: progress.iter().filter_map(|p| point(p.0, p.1)).collect(),
                width,
                marker,
                band: Vec::new(),
            });
            lines.push(Line {
                label: format!("{} ({optimizer}): batch mean", tune.method),
                colour: RGBColor(lighten(colour.0), lighten(colour.1), lighten(colour.2)),
                points: progress.iter().filter_map(|p| point(p.0, p.2)).collect(),
                width: 1,
                marker: 3,
                band: Vec::new(),
            });
        }
        let y_range = padded_range(lines.iter().flat_map(|l| l.points.iter().map(|p| p.1)));
        out.push(FigureSpec {
            stem: format!("tune-progress-{}", file_stem(&task.name)),
            caption: format!(
                "{}: tuning progress, best measured fitness so far and the mean measured \
                 fitness of each optimizer batch (failed and pruned records excluded), against \
                 evaluations spent",
                task.name
            ),
            chart: LineChart {
                title: format!("{} — tuning progress", task.name),
                x_desc: "evaluations (at the end of each batch)".into(),
                y_desc: "fitness (higher is better)".into(),
                x_range: (0.0, max_x as f64 * 1.02),
                y_range,
                integer_x: true,
                x_scale: Scale::Linear,
                y_scale: Scale::Linear,
                lines,
                reference: None,
                marks: Marks::default(),
            },
        });
    }
    out
}

/// Viridis at `t` ∈ [0, 1] (linear between its colours at 0, ¼, ½, ¾, 1): ordered values
/// get ordered, colour-blind-safe colours.
pub fn viridis(t: f64) -> RGBColor {
    const STOPS: [(f64, f64, f64); 5] = [
        (68.0, 1.0, 84.0),
        (59.0, 82.0, 139.0),
        (33.0, 145.0, 140.0),
        (94.0, 201.0, 98.0),
        (253.0, 231.0, 37.0),
    ];
    let x = t.clamp(0.0, 1.0) * 4.0;
    let k = (x.floor() as usize).min(3);
    let f = x - k as f64;
    let (a, b) = (STOPS[k], STOPS[k + 1]);
    let mix = |p: f64, q: f64| (p + f * (q - p)).round() as u8;
    RGBColor(mix(a.0, b.0), mix(a.1, b.1), mix(a.2, b.2))
}

/// A colour channel two fifths of the way to white.
fn lighten(c: u8) -> u8 {
    (u16::from(c) + (255 - u16::from(c)) * 2 / 5) as u8
}

/// The success curve of each swept value, for every sweep with records.
pub fn sweep_figures(study: &Study) -> Vec<FigureSpec> {
    let mut out = Vec::new();
    for sweep in &study.sweeps {
        let key = &sweep.entry.key;
        let mut curves: Vec<(Option<f64>, String, &[f64])> = sweep
            .evaluations
            .iter()
            .filter_map(|e| {
                let run = e.runs.first().filter(|r| !r.success.is_empty())?;
                let v = e.hyperparams.get(key);
                let label = format!("{key} = {}", v.map_or("?".into(), value_text));
                Some((v.and_then(|v| v.as_f64()), label, run.success.as_slice()))
            })
            .collect();
        if curves.is_empty() {
            continue;
        }
        curves.sort_by(|a, b| match (a.0, b.0) {
            (Some(x), Some(y)) => x.total_cmp(&y),
            _ => a.1.cmp(&b.1),
        });
        let n = curves.len();
        let max_epoch = curves.iter().map(|c| c.2.len()).max().unwrap_or(1);
        let lines = curves
            .iter()
            .enumerate()
            .map(|(i, (_, label, success))| {
                let t = if n > 1 {
                    i as f64 / (n - 1) as f64
                } else {
                    0.0
                };
                Line {
                    label: label.clone(),
                    colour: viridis(0.9 * t),
                    points: success
                        .iter()
                        .enumerate()
                        .map(|(e, s)| ((e + 1) as f64, *s))
                        .collect(),
                    width: SERIES_WIDTH,
                    marker: 0,
                    band: Vec::new(),
                }
            })
            .collect();
        let stop = study
            .manifest
            .tasks
            .iter()
            .find(|t| t.name == sweep.entry.task)
            .map(|t| target(&t.stop));
        out.push(FigureSpec {
            stem: format!("sweep-{}", file_stem(&sweep.entry.name)),
            caption: format!(
                "sweep {}: test success per epoch on {} for each value of {key} (first seed \
                 of each evaluation)",
                sweep.entry.name, sweep.entry.task
            ),
            chart: LineChart {
                title: format!("sweep {}: {key} on {}", sweep.entry.name, sweep.entry.task),
                x_desc: "epoch".into(),
                y_desc: "test success rate".into(),
                x_range: (0.5, max_epoch as f64 + 0.5),
                y_range: (-0.02, 1.02),
                integer_x: true,
                x_scale: Scale::Linear,
                y_scale: Scale::Linear,
                lines,
                reference: stop,
                marks: Marks::default(),
            },
        });
    }
    out
}
