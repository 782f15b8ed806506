//! The report's figures, as [`LineChart`]s built from a loaded [`Study`]:
//! `success-<task>` (test success per epoch of the final runs, one median series per method
//! with its interquartile band), `return-<task>` (test return against training episodes), `tune-progress-<task>` (best-so-far and mean fitness per
//! optimizer batch of every tune on the task, so the GA and random search share a figure)
//! and `sweep-<name>` (one success curve per swept value).

use std::collections::BTreeMap;

use gadrl_core::{Evaluation, StopRule};
use plotters::style::RGBColor;

use crate::format::{file_stem, value_text};
use crate::plot::{nested, padded_range, Line, LineChart, Marks, PALETTE, SERIES_WIDTH};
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

/// One run's test success rate by epoch.
type Curve = BTreeMap<u32, f64>;

/// The test success figure of every task.
pub fn success_figures(study: &Study) -> Vec<FigureSpec> {
    let mut out = Vec::new();
    for task in &study.manifest.tasks {
        let mut max_epoch = 0u32;
        // Per method: its index, name, and the success rate of each finished seed by epoch.
        let mut curves: Vec<(usize, &str, Vec<Curve>)> = Vec::new();
        for (k, m) in study.manifest.methods.iter().enumerate() {
            let seeds: Vec<Curve> = study
                .runs_of(&m.name, &task.name)
                .filter_map(|r| match &r.state {
                    RunState::Finished { rows, .. } => Some(
                        rows.iter()
                            .map(|r| (r.epoch, r.test_success_rate))
                            .collect(),
                    ),
                    _ => None,
                })
                .collect();
            for s in &seeds {
                max_epoch = max_epoch.max(s.keys().next_back().copied().unwrap_or(0));
            }
            if !seeds.is_empty() {
                curves.push((k, &m.name, seeds));
            }
        }
        if curves.is_empty() {
            continue;
        }
        let lines = curves
            .iter()
            .map(|(k, name, seeds)| {
                let mut points = Vec::new();
                let mut band = Vec::new();
                for e in 1..=max_epoch {
                    let at: Vec<f64> = seeds.iter().filter_map(|s| s.get(&e).copied()).collect();
                    let s = sorted(&at);
                    if let (Some(q1), Some(med), Some(q3)) =
                        (quantile(&s, 0.25), quantile(&s, 0.5), quantile(&s, 0.75))
                    {
                        points.push((f64::from(e), med));
                        band.push((f64::from(e), q1, q3));
                    }
                }
                median_line(format!("{name} (n = {})", seeds.len()), *k, points, band)
            })
            .collect();
        let stem = format!("success-{}", file_stem(&task.name));
        out.push(FigureSpec {
            caption: format!(
                "{}: test success rate per epoch of the final runs, median over seeds with the \
                 25–75 % band",
                task.name
            ),
            chart: LineChart {
                title: format!("{} — test success (median, 25–75 % band)", task.name),
                x_desc: "epoch".into(),
                y_desc: "test success rate".into(),
                x_range: (0.5, f64::from(max_epoch.max(1)) + 0.5),
                y_range: (-0.02, 1.02),
                integer_x: true,
                lines,
                reference: Some(target(&task.stop)),
                marks: Marks::default(),
            },
            stem,
        });
    }
    out
}

/// Method `k`'s median series over its seeds with the 25–75 % `band`, in its colour.
fn median_line(
    label: String,
    k: usize,
    points: Vec<(f64, f64)>,
    band: Vec<(f64, f64, f64)>,
) -> Line {
    Line {
        label,
        colour: PALETTE[k % PALETTE.len()],
        points,
        width: SERIES_WIDTH,
        marker: 0,
        band,
    }
}

/// The test return figure of every task against training episodes: the axis on which methods
/// with different epochs (PPO's and A2C's rollouts, 4-worker DDPG+HER) compare directly.
pub fn return_figures(study: &Study) -> Vec<FigureSpec> {
    let mut out = Vec::new();
    for task in &study.manifest.tasks {
        let mut lines = Vec::new();
        let mut max_episodes = 0u64;
        for (k, m) in study.manifest.methods.iter().enumerate() {
            if let Some((line, most)) = return_line(study, k, &m.name, &task.name) {
                max_episodes = max_episodes.max(most);
                lines.push(line);
            }
        }
        if lines.is_empty() {
            continue;
        }
        out.push(return_figure(&task.name, lines, max_episodes));
    }
    out
}

/// Per finished final run of (`method`, `task`): (episodes, test mean return) by epoch.
fn seed_returns(study: &Study, method: &str, task: &str) -> Vec<BTreeMap<u32, (u64, f64)>> {
    study
        .runs_of(method, task)
        .filter_map(|r| match &r.state {
            RunState::Finished { rows, .. } => Some(
                rows.iter()
                    .map(|r| (r.epoch, (r.episodes, r.test_mean_return)))
                    .collect(),
            ),
            _ => None,
        })
        .collect()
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

/// Method `k`'s series on `task`: per epoch, the median test return over its seeds with the
/// 25–75 % band, at the median training episodes; and the most episodes on it. `None`
/// without a finished run.
fn return_line(study: &Study, k: usize, method: &str, task: &str) -> Option<(Line, u64)> {
    let seeds = seed_returns(study, method, task);
    if seeds.is_empty() {
        return None;
    }
    // Returns are only comparable within a reward kind: label each series with its.
    let reward = reward_kind(study, method, task);
    let last = seeds
        .iter()
        .filter_map(|s| s.keys().next_back().copied())
        .max()
        .unwrap_or(0);
    let mut max_episodes = 0u64;
    let mut points = Vec::new();
    let mut band = Vec::new();
    for e in 1..=last {
        let at: Vec<(u64, f64)> = seeds.iter().filter_map(|s| s.get(&e).copied()).collect();
        let episodes = sorted(&at.iter().map(|(n, _)| *n as f64).collect::<Vec<_>>());
        let returns = sorted(&at.iter().map(|(_, r)| *r).collect::<Vec<_>>());
        if let (Some(x), Some(q1), Some(med), Some(q3)) = (
            quantile(&episodes, 0.5),
            quantile(&returns, 0.25),
            quantile(&returns, 0.5),
            quantile(&returns, 0.75),
        ) {
            max_episodes = max_episodes.max(x as u64);
            points.push((x, med));
            band.push((x, q1, q3));
        }
    }
    let label = format!("{method}, {reward} (n = {})", seeds.len());
    Some((median_line(label, k, points, band), max_episodes))
}

/// The return figure of `task` from its `lines`, x up to `max_episodes`.
fn return_figure(task: &str, lines: Vec<Line>, max_episodes: u64) -> FigureSpec {
    let y_range = padded_range(
        lines
            .iter()
            .flat_map(|l| l.band.iter().flat_map(|&(_, lo, hi)| [lo, hi])),
    );
    FigureSpec {
        stem: format!("return-{}", file_stem(task)),
        caption: format!(
            "{task}: mean test return against training episodes (all workers), median over \
             seeds with the 25–75 % band — the axis on which methods with different epochs \
             compare; a sparse return counts the steps away from the goal, a dense one sums \
             the distances, so compare returns within one reward kind only"
        ),
        chart: LineChart {
            title: format!("{task} — test return vs training episodes"),
            x_desc: "training episodes".into(),
            y_desc: "mean test return".into(),
            x_range: (0.0, (max_episodes.max(1) as f64) * 1.02),
            y_range,
            integer_x: false,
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
fn viridis(t: f64) -> RGBColor {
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
                lines,
                reference: stop,
                marks: Marks::default(),
            },
        });
    }
    out
}
