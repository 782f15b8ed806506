//! What a tune's evaluations say about its hyperparameters: each parameter's importance
//! ([`crate::importances`], fANOVA over a random forest), a slice plot per parameter (fitness
//! against its value) and a parallel-coordinate plot of every evaluation, the chosen set
//! marked. `gadrl report` writes them per tune (`importance.csv`, `slice-<method>-<task>.svg`,
//! `parallel-<method>-<task>.svg`: SVG only, as a PNG of hundreds of points and grid lines
//! weighs a megabyte); `gadrl serve` draws the same charts on request.

use std::fmt::Write as _;

use plotters::style::RGBColor;

use crate::figures::viridis;
use crate::format::{csv_number, csv_text, file_stem, markdown_table, sig3};
use crate::importance::{importances, Importance, ImportanceError};
use crate::plot::{padded_range, ChartGrid, Line, LineChart, Mark, MarkKind, Marks, Scale};
use crate::study::{Study, TuneData};
use crate::table_text::TableText;

/// A slice plot's panel (px): smaller than a lone chart, so that its text reads when the
/// grid is shown at a page's width.
const SLICE_PANEL: (u32, u32) = (520, 340);

/// The seed of the importances' forest: the same tune gives the same shares.
pub const IMPORTANCE_SEED: u64 = 0;

/// A tune's measured evaluations as points: the searched keys that vary, each evaluation's
/// values and fitness, and which one was chosen.
#[derive(Debug, Clone, PartialEq)]
pub struct TunePoints {
    /// The keys with numeric values that differ between evaluations, in the tune's order.
    pub keys: Vec<String>,
    /// Per key: the smallest and largest value evaluated.
    pub ranges: Vec<(f64, f64)>,
    /// Per evaluation: its values, in `keys` order.
    pub values: Vec<Vec<f64>>,
    /// Per evaluation: its measured fitness.
    pub fitness: Vec<f64>,
    /// Per evaluation: its ask index.
    pub index: Vec<u64>,
    /// The position (in these lists) of the chosen set (`chosen.json`, else `best.json`'s).
    pub chosen: Option<usize>,
}

impl TunePoints {
    /// The tune's evaluations with a measured fitness (not failed, not pruned: a pruned run's
    /// score is a bound, not a measurement), each once (cache hits left out), as Optuna counts
    /// only complete trials.
    pub fn of(tune: &TuneData) -> Self {
        let measured: Vec<_> = tune
            .evaluations
            .iter()
            .filter(|e| e.has_measured_fitness() && e.cached_of.is_none())
            .collect();
        let mut keys: Vec<String> = Vec::new();
        for e in &measured {
            for (k, _) in e.hyperparams.iter() {
                if !keys.iter().any(|x| x == k) {
                    keys.push(k.to_string());
                }
            }
        }
        // Only keys every measured evaluation has as a number, and that vary.
        keys.retain(|k| {
            let v: Vec<Option<f64>> = measured.iter().map(|e| e.hyperparams.get_f64(k)).collect();
            v.iter().all(Option::is_some)
                && v.iter()
                    .flatten()
                    .any(|x| Some(*x) != v.first().copied().flatten())
        });
        let values: Vec<Vec<f64>> = measured
            .iter()
            .map(|e| {
                keys.iter()
                    .map(|k| e.hyperparams.get_f64(k).unwrap_or(f64::NAN))
                    .collect()
            })
            .collect();
        let ranges = (0..keys.len())
            .map(|j| {
                values
                    .iter()
                    .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), row| {
                        (lo.min(row[j]), hi.max(row[j]))
                    })
            })
            .collect();
        let index: Vec<u64> = measured.iter().map(|e| e.index).collect();
        let chosen_index = tune
            .chosen
            .as_ref()
            .map(|c| c.index)
            .or_else(|| tune.best.as_ref().and_then(|b| b.index));
        Self {
            keys,
            ranges,
            values,
            fitness: measured.iter().map(|e| e.fitness).collect(),
            chosen: chosen_index.and_then(|c| index.iter().position(|&i| i == c)),
            index,
        }
    }

    /// Each evaluation's values mapped linearly onto [0, 1] over the evaluated range.
    pub fn unit_rows(&self) -> Vec<Vec<f64>> {
        self.values
            .iter()
            .map(|row| {
                row.iter()
                    .zip(&self.ranges)
                    .map(|(v, (lo, hi))| (v - lo) / (hi - lo))
                    .collect()
            })
            .collect()
    }

    /// Each key's importance (fANOVA over the evaluated ranges), in `keys` order.
    pub fn importances(&self) -> Result<Vec<Importance>, ImportanceError> {
        importances(
            &self.keys,
            &self.unit_rows(),
            &self.fitness,
            IMPORTANCE_SEED,
        )
    }
}

/// The colour of an evaluation by its ask order (viridis: dark first, yellow last).
fn order_colour(i: usize, n: usize) -> RGBColor {
    viridis(if n > 1 {
        i as f64 / (n - 1) as f64
    } else {
        0.0
    })
}

/// The slice plots of a tune: one panel per varying key, each evaluation a dot at (its
/// value, its fitness) coloured by ask order, the chosen set a red diamond; `None` without
/// two measured evaluations.
pub fn slice_grid(tune: &TuneData) -> Option<ChartGrid> {
    let p = TunePoints::of(tune);
    if p.fitness.len() < 2 || p.keys.is_empty() {
        return None;
    }
    let n = p.fitness.len();
    let y_range = padded_range(p.fitness.iter().copied());
    let charts = p
        .keys
        .iter()
        .enumerate()
        .map(|(j, key)| {
            let mut marks: Vec<Mark> = (0..n)
                .map(|i| Mark {
                    at: (p.values[i][j], p.fitness[i]),
                    colour: order_colour(i, n),
                    kind: MarkKind::Dot,
                })
                .collect();
            if let Some(c) = p.chosen {
                marks.push(Mark {
                    at: (p.values[c][j], p.fitness[c]),
                    colour: RGBColor(214, 39, 40),
                    kind: MarkKind::Diamond,
                });
            }
            let (lo, hi) = p.ranges[j];
            let pad = (hi - lo) * 0.04;
            LineChart {
                title: key.clone(),
                x_desc: key.clone(),
                y_desc: "fitness".into(),
                x_range: (lo - pad, hi + pad),
                y_range,
                integer_x: false,
                x_scale: Scale::Linear,
                y_scale: Scale::Linear,
                lines: Vec::new(),
                reference: None,
                marks: Marks {
                    marks,
                    ..Marks::default()
                },
            }
        })
        .collect();
    Some(ChartGrid {
        title: format!(
            "{} on {} — fitness against each hyperparameter: {n} measured evaluations (dark: \
             early), the chosen set a red diamond",
            tune.method, tune.task
        ),
        charts,
        columns: 2,
        panel: Some(SLICE_PANEL),
    })
}

/// The parallel-coordinate plot of a tune: an axis per varying key (its evaluated range
/// mapped onto 0–1) and one for the fitness, each evaluation a 1 px line coloured by its
/// fitness (viridis: yellow best), the chosen set a 2 px red line on top; `None` without two
/// measured evaluations.
pub fn parallel_chart(tune: &TuneData) -> Option<LineChart> {
    let p = TunePoints::of(tune);
    if p.fitness.len() < 2 || p.keys.is_empty() {
        return None;
    }
    let (f_lo, f_hi) = p
        .fitness
        .iter()
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), &f| {
            (a.min(f), b.max(f))
        });
    let f_unit = |f: f64| {
        if f_hi > f_lo {
            (f - f_lo) / (f_hi - f_lo)
        } else {
            0.5
        }
    };
    let rows = p.unit_rows();
    let k = p.keys.len();
    let line = |i: usize, colour: RGBColor, width: u32, label: String| {
        let mut points: Vec<(f64, f64)> = rows[i]
            .iter()
            .enumerate()
            .map(|(j, v)| (j as f64, *v))
            .collect();
        points.push((k as f64, f_unit(p.fitness[i])));
        Line {
            label,
            colour,
            points,
            width,
            marker: 0,
            band: Vec::new(),
        }
    };
    // Worst first, so the best lie on top.
    let mut order: Vec<usize> = (0..p.fitness.len()).collect();
    order.sort_by(|&a, &b| p.fitness[a].total_cmp(&p.fitness[b]));
    let mut lines: Vec<Line> = order
        .iter()
        .map(|&i| line(i, viridis(f_unit(p.fitness[i])), 1, String::new()))
        .collect();
    // One legend row for the evaluations, not one per line.
    if let Some(first) = lines.first_mut() {
        first.label = "an evaluation (colour: fitness, yellow best)".into();
    }
    let labelled: Vec<Line> = lines.drain(1..).collect();
    lines.extend(labelled.into_iter().map(|mut l| {
        l.label.clear();
        l
    }));
    if let Some(c) = p.chosen {
        lines.push(line(
            c,
            RGBColor(214, 39, 40),
            2,
            format!("the chosen set (#{})", p.index[c]),
        ));
    }
    let mut categories: Vec<(f64, String)> = p
        .keys
        .iter()
        .enumerate()
        .map(|(j, key)| (j as f64, key.clone()))
        .collect();
    categories.push((k as f64, "fitness".into()));
    // The ranges below the axes, where they have room.
    let ranges: Vec<String> = p
        .keys
        .iter()
        .zip(&p.ranges)
        .map(|(key, (lo, hi))| format!("{key} {}–{}", sig3(*lo), sig3(*hi)))
        .chain(std::iter::once(format!(
            "fitness {}–{}",
            sig3(f_lo),
            sig3(f_hi)
        )))
        .collect();
    Some(LineChart {
        title: format!(
            "{} on {} — every measured evaluation across the hyperparameters",
            tune.method, tune.task
        ),
        x_desc: format!("evaluated ranges: {}", ranges.join(" · ")),
        y_desc: "position in the evaluated range".into(),
        x_range: (-0.3, k as f64 + 0.3),
        y_range: (-0.02, 1.02),
        integer_x: false,
        x_scale: Scale::Linear,
        y_scale: Scale::Linear,
        lines,
        reference: None,
        marks: Marks {
            categories,
            separators: (0..=k).map(|j| j as f64).collect(),
            ..Marks::default()
        },
    })
}

/// A tune's importance figures' file stems: `slice-…` and `parallel-…`.
fn stems(tune: &TuneData) -> (String, String) {
    let tail = format!("{}-{}", file_stem(&tune.method), file_stem(&tune.task));
    (format!("slice-{tail}"), format!("parallel-{tail}"))
}

/// `importance.csv` and its Markdown: per tune with enough measured evaluations, each key's
/// share of the fitness variance (± its spread over the forest's trees), largest first; a
/// tune the importances cannot be computed for says why. `None` when no tune has two
/// measured evaluations.
pub(crate) fn importance_table(study: &Study) -> Option<TableText> {
    let mut md_rows = Vec::new();
    let mut csv_rows = Vec::new();
    for tune in &study.tunes {
        let p = TunePoints::of(tune);
        if p.fitness.len() < 2 {
            continue;
        }
        let n = p.fitness.len().to_string();
        let cell = match p.importances() {
            Ok(mut imp) => {
                csv_rows.extend(imp.iter().map(|i| {
                    vec![
                        tune.method.clone(),
                        tune.task.clone(),
                        n.clone(),
                        i.key.clone(),
                        csv_number(i.importance),
                        csv_number(i.std),
                    ]
                }));
                imp.sort_by(|a, b| b.importance.total_cmp(&a.importance));
                imp.iter()
                    .map(|i| format!("{} {} ± {}", i.key, sig3(i.importance), sig3(i.std)))
                    .collect::<Vec<_>>()
                    .join(", ")
            }
            Err(e) => format!("not computed: {e}"),
        };
        md_rows.push(vec![tune.method.clone(), tune.task.clone(), n, cell]);
    }
    (!md_rows.is_empty()).then(|| TableText {
        stem: "importance".into(),
        markdown: markdown_table(
            &[
                "method",
                "task",
                "measured evaluations",
                "importance (share of the main effects' variance ± std over trees), largest first",
            ],
            &md_rows,
        ),
        csv: csv_text(
            &["method", "task", "evaluations", "key", "importance", "std"],
            &csv_rows,
        ),
    })
}

/// "What the tunes say about the hyperparameters": writes `importance.csv` and each tune's
/// slice and parallel-coordinate figures into `out`, and returns the section's Markdown (empty
/// when no tune has two measured evaluations) and the files written.
pub(crate) fn write_section(
    study: &Study,
    out: &std::path::Path,
) -> Result<(String, Vec<std::path::PathBuf>), crate::ReportError> {
    let Some(table) = importance_table(study) else {
        return Ok((String::new(), Vec::new()));
    };
    let mut files = Vec::new();
    let csv_path = out.join(format!("{}.csv", table.stem));
    crate::error::write_file(&csv_path, &table.csv)?;
    files.push(csv_path);
    let mut md = String::from("## What the tunes say about the hyperparameters\n\n");
    md.push_str(
        "Each parameter's importance is its share of the fitness variance explained by its \
         main effect, by fANOVA over a random forest fitted to the tune's measured \
         evaluations (64 trees; failed, pruned and cached records left out; each parameter's \
         evaluated range mapped onto 0–1), as Optuna's default evaluator computes it. The \
         shares are of the main effects' total (interactions are not shown), and with tens of \
         evaluations they are rough: the ± is their spread over the trees.\n\n",
    );
    md.push_str(&table.markdown);
    let _ = writeln!(md, "\nCSV: [`{0}.csv`]({0}.csv)\n", table.stem);
    for tune in &study.tunes {
        let (slice_stem, parallel_stem) = stems(tune);
        if let Some(grid) = slice_grid(tune) {
            files.push(grid.save_svg(out, &slice_stem)?);
            let _ = writeln!(
                md,
                "![{0} on {1}: slice plots]({2}.svg)\n\n*{0} on {1}: fitness against each \
                 searched parameter, one dot per measured evaluation (dark: early), the chosen \
                 set a red diamond*\n",
                tune.method, tune.task, slice_stem
            );
        }
        if let Some(chart) = parallel_chart(tune) {
            files.push(chart.save_svg(out, &parallel_stem)?);
            let _ = writeln!(
                md,
                "![{0} on {1}: parallel coordinates]({2}.svg)\n\n*{0} on {1}: every measured \
                 evaluation across the parameters' evaluated ranges and its fitness (colour: \
                 fitness, yellow best), the chosen set in red*\n",
                tune.method, tune.task, parallel_stem
            );
        }
    }
    Ok((md, files))
}
