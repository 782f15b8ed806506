//! Per method over all tasks: the aggregate IQM of epochs ÷ cap, and the probability of
//! improvement of each pair of tuned methods.

use super::TableText;
use crate::format::{csv_opt, csv_text, markdown_table, sig3};
use crate::improvement::ImprovementRow;
use crate::tables::Tables;

/// The probability of improvement of each pair of tuned methods.
pub fn improvement_table(rows: &[ImprovementRow]) -> TableText {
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
