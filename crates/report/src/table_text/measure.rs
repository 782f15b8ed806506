//! The four measure tables: per (task, method), the runs that reached the target, the mean
//! ± std over them, the paper's statistic (never = cap), the IQM over all runs with its
//! interval, and the units that did not finish.

use std::collections::BTreeMap;

use super::{value_fine, TableText};
use crate::format::{csv_opt, csv_text, markdown_table, sig3, truncate, whole};
use crate::measures::Measure;
use crate::stats::Interval;
use crate::tables::{Cell, MeasureTable};

/// A value of `measure` as the tables print it: counts whole, others to three significant
/// digits.
fn value(measure: Measure, x: f64) -> String {
    if measure.is_count() {
        whole(x)
    } else {
        sig3(x)
    }
}

/// `seed 3`, `seeds 4, 5`.
fn seeds_text(seeds: &[u64]) -> String {
    let list: Vec<String> = seeds.iter().map(u64::to_string).collect();
    let word = if seeds.len() == 1 { "seed" } else { "seeds" };
    format!("{word} {}", list.join(", "))
}

/// `failed: <reason> (seed 3)` per distinct reason, then `missing (seeds 4, 5)`.
fn not_finished_text(cell_failed: &[(u64, String)], missing: &[u64]) -> String {
    let mut by_reason: BTreeMap<&str, Vec<u64>> = BTreeMap::new();
    for (seed, reason) in cell_failed {
        by_reason.entry(reason.as_str()).or_default().push(*seed);
    }
    let mut parts: Vec<String> = by_reason
        .iter()
        .map(|(reason, seeds)| format!("failed: {} ({})", truncate(reason), seeds_text(seeds)))
        .collect();
    if !missing.is_empty() {
        parts.push(format!("missing ({})", seeds_text(missing)));
    }
    parts.join("; ")
}

/// `mean ± std` over the cell's runs that reached the target, divided by `per`; `missing`,
/// `failed` or `—` without one.
fn mean_text(measure: Measure, c: &Cell, per: f64) -> String {
    match (c.mean, c.std) {
        (Some(m), Some(s)) => format!("{} ± {}", value(measure, m / per), value(measure, s / per)),
        (Some(m), None) => value(measure, m / per),
        _ if c.finished == 0 && c.failed.is_empty() && !c.missing.is_empty() => "missing".into(),
        _ if c.finished == 0 && !c.failed.is_empty() => "failed".into(),
        _ => "—".into(),
    }
}

/// `mean [lo, hi]` of the paper's statistic, divided by `per`.
fn capped_text(measure: Measure, capped: Option<&Interval>, per: f64) -> String {
    match capped {
        None => "—".into(),
        Some(i) => format!(
            "{} [{}, {}]",
            value_fine(measure, i.estimate / per),
            value_fine(measure, i.lo / per),
            value_fine(measure, i.hi / per)
        ),
    }
}

/// The IQM (`not reached (∞)` when infinite) and its interval `[lo, hi]`.
fn iqm_text(measure: Measure, iqm: Option<&Interval>) -> (String, String) {
    match iqm {
        None => ("—".into(), "—".into()),
        Some(i) => {
            let point = if i.estimate.is_finite() {
                value(measure, i.estimate)
            } else {
                "not reached (∞)".into()
            };
            (
                point,
                format!("[{}, {}]", value(measure, i.lo), value(measure, i.hi)),
            )
        }
    }
}

/// Whether a measure's table shows per-worker columns: episodes and env steps, when a
/// method of the table runs several workers per epoch.
fn shows_per_worker(t: &MeasureTable) -> bool {
    t.measure.is_count() && t.cells.iter().any(|c| c.workers > 1)
}

/// A measure's table.
pub fn measure_table(t: &MeasureTable) -> TableText {
    let per_worker = shows_per_worker(t);
    let rows: Vec<Vec<String>> = t
        .cells
        .iter()
        .map(|c| markdown_row(t.measure, c, per_worker))
        .collect();
    let csv_rows: Vec<Vec<String>> = t.cells.iter().map(|c| csv_row(t.measure, c)).collect();
    TableText {
        stem: format!("measure-{}", t.measure.key()),
        markdown: markdown_table(&markdown_header(per_worker), &rows),
        csv: csv_text(&CSV_HEADER, &csv_rows),
    }
}

/// The Markdown columns, with the per-worker ones when `per_worker`.
fn markdown_header(per_worker: bool) -> Vec<&'static str> {
    let mut header = vec!["task", "method", "reached / runs"];
    if per_worker {
        header.extend([
            "mean ± std (reached runs), all workers",
            "workers",
            "mean ± std (reached runs), per worker",
            "mean, never = cap [95 % CI], all workers",
            "mean, never = cap [95 % CI], per worker",
        ]);
    } else {
        header.extend(["mean ± std (reached runs)", "mean, never = cap [95 % CI]"]);
    }
    header.extend([
        "IQM (all runs, never = ∞)",
        "95 % CI of the IQM",
        "not finished",
    ]);
    header
}

/// A cell's Markdown row, with the per-worker columns when `per_worker`.
fn markdown_row(m: Measure, c: &Cell, per_worker: bool) -> Vec<String> {
    let (point, ci) = iqm_text(m, c.iqm.as_ref());
    let n = c.workers as f64;
    let mut row = vec![
        c.task.clone(),
        c.method.clone(),
        format!("{} / {}", c.reached, c.finished),
        mean_text(m, c, 1.0),
    ];
    if per_worker {
        row.push(c.workers.to_string());
        row.push(mean_text(m, c, n));
    }
    row.push(capped_text(m, c.capped.as_ref(), 1.0));
    if per_worker {
        row.push(capped_text(m, c.capped.as_ref(), n));
    }
    row.extend([point, ci, not_finished_text(&c.failed, &c.missing)]);
    row
}

/// The CSV columns (every one on every measure table).
const CSV_HEADER: [&str; 20] = [
    "task",
    "method",
    "runs",
    "reached",
    "never",
    "failed",
    "missing",
    "mean",
    "std",
    "iqm",
    "iqm_lo",
    "iqm_hi",
    "capped_mean",
    "capped_lo",
    "capped_hi",
    "workers",
    "per_worker_mean",
    "per_worker_std",
    "per_worker_capped_mean",
    "failures",
];

/// A cell's CSV row: full precision, the per-worker values of counts only.
fn csv_row(m: Measure, c: &Cell) -> Vec<String> {
    let failures: Vec<String> = c
        .failed
        .iter()
        .map(|(s, r)| format!("seed {s}: {r}"))
        .collect();
    let n = c.workers as f64;
    let per = |x: Option<f64>| csv_opt(x.map(|v| v / n));
    vec![
        c.task.clone(),
        c.method.clone(),
        c.finished.to_string(),
        c.reached.to_string(),
        (c.finished - c.reached).to_string(),
        c.failed.len().to_string(),
        c.missing.len().to_string(),
        csv_opt(c.mean),
        csv_opt(c.std),
        csv_opt(c.iqm.map(|i| i.estimate)),
        csv_opt(c.iqm.map(|i| i.lo)),
        csv_opt(c.iqm.map(|i| i.hi)),
        csv_opt(c.capped.map(|i| i.estimate)),
        csv_opt(c.capped.map(|i| i.lo)),
        csv_opt(c.capped.map(|i| i.hi)),
        c.workers.to_string(),
        per(c.mean.filter(|_| m.is_count())),
        per(c.std.filter(|_| m.is_count())),
        per(c.capped.map(|i| i.estimate).filter(|_| m.is_count())),
        failures.join("; "),
    ]
}
