//! The tables as Markdown (for `report.md`) and CSV (one file each, full precision).

use std::collections::BTreeMap;

use crate::format::{
    csv_number, csv_opt, csv_text, markdown_table, sig3, truncate, value_text, whole,
};
use crate::measures::Measure;
use crate::stats::Interval;
use crate::tables::{Cell, MeasureTable, RunResult, Tables};

/// One table in both forms.
#[derive(Debug, Clone, PartialEq)]
pub struct TableText {
    /// The CSV file's stem inside `report/`.
    pub stem: String,
    /// The Markdown table (no heading).
    pub markdown: String,
    /// The CSV file's text.
    pub csv: String,
}

fn value(measure: Measure, x: f64) -> String {
    if measure.is_count() {
        whole(x)
    } else {
        sig3(x)
    }
}

fn seeds_text(seeds: &[u64]) -> String {
    let list: Vec<String> = seeds.iter().map(u64::to_string).collect();
    let word = if seeds.len() == 1 { "seed" } else { "seeds" };
    format!("{word} {}", list.join(", "))
}

/// `failed: <reason> (seed 3)` per distinct reason, then `missing (seeds 4, 5)`.
pub fn not_finished_text(cell_failed: &[(u64, String)], missing: &[u64]) -> String {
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

/// A count that may be a mean: whole when it is one, else three significant digits.
fn value_fine(measure: Measure, x: f64) -> String {
    if measure.is_count() && x.fract() == 0.0 {
        whole(x)
    } else {
        sig3(x)
    }
}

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
    let m = t.measure;
    let per_worker = shows_per_worker(t);
    let rows: Vec<Vec<String>> = t
        .cells
        .iter()
        .map(|c| {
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
        })
        .collect();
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
    let markdown = markdown_table(&header, &rows);
    let csv_rows: Vec<Vec<String>> = t
        .cells
        .iter()
        .map(|c| {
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
        })
        .collect();
    let csv = csv_text(
        &[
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
        ],
        &csv_rows,
    );
    TableText {
        stem: format!("measure-{}", m.key()),
        markdown,
        csv,
    }
}

/// Every final run (CSV only; the Markdown lists them too, for checking by hand).
pub fn runs_table(t: &Tables) -> TableText {
    let rows: Vec<Vec<String>> = t
        .runs
        .iter()
        .map(|r| {
            let (status, at, epochs_run, reason) = match &r.result {
                RunResult::Reached(at) => ("reached", Some(at), String::new(), String::new()),
                RunResult::Never { epochs_run } => {
                    ("never", None, epochs_run.to_string(), String::new())
                }
                RunResult::Failed(reason) => ("failed", None, String::new(), reason.clone()),
                RunResult::Missing => ("missing", None, String::new(), String::new()),
            };
            vec![
                r.method.clone(),
                r.task.clone(),
                r.seed.to_string(),
                status.to_string(),
                at.map(|a| a.epochs.to_string()).unwrap_or_default(),
                at.map(|a| a.episodes.to_string()).unwrap_or_default(),
                at.map(|a| a.env_steps.to_string()).unwrap_or_default(),
                at.map(|a| csv_number(a.wall_s)).unwrap_or_default(),
                epochs_run,
                reason,
            ]
        })
        .collect();
    let csv = csv_text(
        &[
            "method",
            "task",
            "seed",
            "status",
            "epochs_to_target",
            "episodes_to_target",
            "env_steps_to_target",
            "wall_s_to_target",
            "epochs_run",
            "reason",
        ],
        &rows,
    );
    let md_rows: Vec<Vec<String>> = rows
        .iter()
        .map(|r| {
            let mut r = r.clone();
            r[7] = r[7].parse::<f64>().map(sig3).unwrap_or_default();
            r[9] = truncate(&r[9]);
            r
        })
        .collect();
    let markdown = markdown_table(
        &[
            "method",
            "task",
            "seed",
            "status",
            "epochs",
            "episodes",
            "env steps",
            "time (s)",
            "epochs run",
            "reason",
        ],
        &md_rows,
    );
    TableText {
        stem: "runs".into(),
        markdown,
        csv,
    }
}

/// The probability of improvement of each pair of tuned methods.
pub fn improvement_table(rows: &[crate::improvement::ImprovementRow]) -> TableText {
    let (mut md, mut csv) = (Vec::new(), Vec::new());
    for r in rows {
        let pair = [r.x.clone(), r.y.clone(), r.tasks.to_string()];
        md.push(
            [
                pair.to_vec(),
                vec![
                    format!("{:.2}", r.p.estimate),
                    format!("[{:.2}, {:.2}]", r.p.lo, r.p.hi),
                ],
            ]
            .concat(),
        );
        csv.push(
            [
                pair.to_vec(),
                vec![
                    r.p.estimate.to_string(),
                    r.p.lo.to_string(),
                    r.p.hi.to_string(),
                ],
            ]
            .concat(),
        );
    }
    TableText {
        stem: "improvement".into(),
        markdown: markdown_table(&["X", "Y", "tasks", "P(X > Y)", "95 % CI"], &md),
        csv: csv_text(&["x", "y", "tasks", "p", "p_lo", "p_hi"], &csv),
    }
}

/// The all-tasks aggregate per method.
pub fn aggregate_table(t: &Tables) -> TableText {
    let mut md = Vec::new();
    let mut csv = Vec::new();
    for a in &t.aggregate {
        let (point, ci) = match &a.iqm {
            None => ("—".into(), "—".into()),
            Some(i) => (
                if i.estimate.is_finite() {
                    sig3(i.estimate)
                } else {
                    "not reached (∞)".into()
                },
                format!("[{}, {}]", sig3(i.lo), sig3(i.hi)),
            ),
        };
        md.push(vec![
            a.method.clone(),
            format!("{} / {}", a.reached, a.finished),
            a.not_finished.to_string(),
            point,
            ci,
        ]);
        csv.push(vec![
            a.method.clone(),
            a.finished.to_string(),
            a.reached.to_string(),
            a.not_finished.to_string(),
            csv_opt(a.iqm.map(|i| i.estimate)),
            csv_opt(a.iqm.map(|i| i.lo)),
            csv_opt(a.iqm.map(|i| i.hi)),
        ]);
    }
    TableText {
        stem: "aggregate".into(),
        markdown: markdown_table(
            &[
                "method",
                "reached / runs",
                "failed or missing",
                "IQM of epochs ÷ cap",
                "95 % CI (stratified by task)",
            ],
            &md,
        ),
        csv: csv_text(
            &[
                "method",
                "runs",
                "reached",
                "not_finished",
                "iqm",
                "iqm_lo",
                "iqm_hi",
            ],
            &csv,
        ),
    }
}

fn opt_value(v: Option<&serde_json::Value>, none: &str) -> String {
    v.map_or_else(|| none.to_string(), value_text)
}

/// Searched keys: defaults against chosen values.
pub fn hyperparam_table(t: &Tables) -> TableText {
    let rows: Vec<Vec<String>> = t
        .hyperparams
        .iter()
        .map(|h| {
            vec![
                h.method.clone(),
                h.tuned_on.clone(),
                h.key.clone(),
                opt_value(h.default.as_ref(), ""),
                opt_value(h.chosen.as_ref(), ""),
            ]
        })
        .collect();
    let md: Vec<Vec<String>> = rows
        .iter()
        .map(|r| {
            let mut r = r.clone();
            if r[3].is_empty() {
                r[3] = "(agent default)".into();
            }
            if r[4].is_empty() {
                r[4] = "not chosen yet".into();
            }
            r
        })
        .collect();
    TableText {
        stem: "hyperparams".into(),
        markdown: markdown_table(&["method", "tuned on", "key", "default", "chosen"], &md),
        csv: csv_text(&["method", "tuned_on", "key", "default", "chosen"], &rows),
    }
}

fn fitness_text(f: f64) -> String {
    if f.is_finite() {
        sig3(f)
    } else {
        "failed".into()
    }
}

/// Per tune: the chosen candidate, its tune fitness and its re-evaluated fitness.
pub fn choice_table(t: &Tables) -> TableText {
    let md: Vec<Vec<String>> = t
        .choices
        .iter()
        .map(|c| {
            vec![
                c.method.clone(),
                c.tuned_on.clone(),
                c.optimizer.clone(),
                match (c.index, c.any_reached) {
                    (None, _) => "not chosen yet".into(),
                    (Some(i), true) => i.to_string(),
                    (Some(i), false) => {
                        format!("{i} (no evaluation reached the target: an arbitrary pick)")
                    }
                },
                c.tune_fitness.map_or("—".into(), fitness_text),
                match (c.reevaluated_fitness, c.reevaluated) {
                    (Some(f), n) => format!("{} (chosen among {n} re-evaluated)", fitness_text(f)),
                    (None, 0) => "not re-evaluated".into(),
                    (None, n) => format!("not among the {n} re-evaluated"),
                },
            ]
        })
        .collect();
    let csv: Vec<Vec<String>> = t
        .choices
        .iter()
        .map(|c| {
            vec![
                c.method.clone(),
                c.tuned_on.clone(),
                c.optimizer.clone(),
                c.index.map(|i| i.to_string()).unwrap_or_default(),
                csv_opt(c.tune_fitness.filter(|f| f.is_finite())),
                csv_opt(c.reevaluated_fitness.filter(|f| f.is_finite())),
                c.reevaluated.to_string(),
                c.any_reached.to_string(),
            ]
        })
        .collect();
    TableText {
        stem: "choice".into(),
        markdown: markdown_table(
            &[
                "method",
                "tuned on",
                "optimizer",
                "chosen evaluation",
                "tune fitness (one noisy run, biased high)",
                "re-evaluated fitness (fresh seeds)",
            ],
            &md,
        ),
        csv: csv_text(
            &[
                "method",
                "tuned_on",
                "optimizer",
                "index",
                "tune_fitness",
                "reevaluated_fitness",
                "reevaluated_candidates",
                "any_reached",
            ],
            &csv,
        ),
    }
}

/// Every re-evaluated candidate.
pub fn reevaluation_table(t: &Tables) -> TableText {
    let epochs = |e: &[Option<u32>]| {
        e.iter()
            .map(|x| x.map_or("never".into(), |v| v.to_string()))
            .collect::<Vec<String>>()
            .join(" ")
    };
    let seeds = |s: &[u64]| s.iter().map(u64::to_string).collect::<Vec<_>>().join(" ");
    let md: Vec<Vec<String>> = t
        .reevaluations
        .iter()
        .map(|r| {
            vec![
                r.method.clone(),
                r.tuned_on.clone(),
                r.index.to_string(),
                fitness_text(r.tune_fitness),
                fitness_text(r.fitness),
                epochs(&r.epochs_to_target),
                if r.chosen {
                    "✓".into()
                } else {
                    String::new()
                },
            ]
        })
        .collect();
    let csv: Vec<Vec<String>> = t
        .reevaluations
        .iter()
        .map(|r| {
            vec![
                r.method.clone(),
                r.tuned_on.clone(),
                r.index.to_string(),
                r.chosen.to_string(),
                csv_opt(Some(r.tune_fitness).filter(|f| f.is_finite())),
                csv_opt(Some(r.fitness).filter(|f| f.is_finite())),
                seeds(&r.seeds),
                epochs(&r.epochs_to_target),
            ]
        })
        .collect();
    TableText {
        stem: "reevaluations".into(),
        markdown: markdown_table(
            &[
                "method",
                "tuned on",
                "evaluation",
                "tune fitness",
                "re-evaluated fitness",
                "epochs to target per fresh seed",
                "chosen",
            ],
            &md,
        ),
        csv: csv_text(
            &[
                "method",
                "tuned_on",
                "index",
                "chosen",
                "tune_fitness",
                "fitness",
                "seeds",
                "epochs_to_target",
            ],
            &csv,
        ),
    }
}

/// What each tune cost.
pub fn cost_table(t: &Tables) -> TableText {
    let mut md = Vec::new();
    let mut csv = Vec::new();
    for c in &t.costs {
        let k = &c.counters;
        let saved = c.epochs_saved_pruned + c.epochs_saved_cached;
        // The columns both forms share, then each form's own.
        let shared = vec![
            c.method.clone(),
            c.tuned_on.clone(),
            c.optimizer.clone(),
            k.evaluations.to_string(),
            k.evaluated.to_string(),
            k.cache_hits.to_string(),
            k.pruned.to_string(),
            k.failed.to_string(),
            k.epochs_trained.to_string(),
        ];
        let mut row = shared.clone();
        row.extend([
            format!(
                "{saved} ({} pruned + {} cached)",
                c.epochs_saved_pruned, c.epochs_saved_cached
            ),
            sig3(c.core_hours),
        ]);
        md.push(row);
        let mut row = shared;
        row.extend([
            c.epochs_saved_pruned.to_string(),
            c.epochs_saved_cached.to_string(),
            saved.to_string(),
            csv_number(c.core_hours),
        ]);
        csv.push(row);
    }
    TableText {
        stem: "cost".into(),
        markdown: markdown_table(
            &[
                "method",
                "tuned on",
                "optimizer",
                "evaluations",
                "run",
                "cache hits",
                "pruned",
                "failed",
                "epochs trained",
                "epochs saved",
                "core-hours",
            ],
            &md,
        ),
        csv: csv_text(
            &[
                "method",
                "tuned_on",
                "optimizer",
                "evaluations",
                "evaluated",
                "cache_hits",
                "pruned",
                "failed",
                "epochs_trained",
                "epochs_saved_pruned",
                "epochs_saved_cached",
                "epochs_saved",
                "core_hours",
            ],
            &csv,
        ),
    }
}
