//! Every final run, one row each: its status and its measures at the target.

use super::TableText;
use crate::format::{csv_number, csv_text, markdown_table, sig3, truncate};
use crate::tables::{RunResult, Tables};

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
