//! The tunes' tables: the searched keys (default against chosen), the chosen candidates,
//! the re-evaluated ones, and what each tune cost.

use super::TableText;
use crate::format::{csv_number, csv_opt, csv_text, markdown_table, sig3, value_text};
use crate::tables::Tables;

/// A hyperparameter's value as text, `none` without one.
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

/// A fitness to three significant digits, `failed` when not finite (−∞).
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
