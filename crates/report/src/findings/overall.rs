//! The finding over all tasks: the method with the lowest IQM of epochs ÷ cap against the
//! runner-up, among the methods on the study's cap; those on an env-step budget's are named
//! as left out.

use std::fmt::Write;

use super::words::{ci_text, fraction_text, list, verdict_text};
use super::{Comparison, MethodRuns, OverallFinding};
use crate::format::sig3;
use crate::stats::Interval;
use crate::study::Study;
use crate::tables::AggregateRow;

/// What the all-tasks `aggregate` of `study` says; `None` when it has no method.
pub(super) fn overall_finding(study: &Study, aggregate: &[AggregateRow]) -> Option<OverallFinding> {
    if aggregate.is_empty() {
        return None;
    }
    // Epochs ÷ cap compares methods only on one scale: those with the study's cap on every
    // task. A method run to an env-step budget has another cap (PPO's 1,000 epochs against
    // DDPG+HER's 50), on which a small fraction says nothing about speed.
    let (same_cap, other_cap): (Vec<&AggregateRow>, Vec<&AggregateRow>) =
        aggregate.iter().partition(|a| {
            study
                .manifest
                .tasks
                .iter()
                .all(|t| study.cap_of(&a.method, &t.name) == study.manifest.max_epochs)
        });
    let rows: Vec<AggregateRow> = same_cap.into_iter().cloned().collect();
    let mut o = if rows.is_empty() {
        OverallFinding {
            lowest: Vec::new(),
            iqm: None,
            runner_up: None,
            sentence: String::new(),
        }
    } else {
        lowest_of(&rows)
    };
    if !other_cap.is_empty() {
        let names: Vec<String> = other_cap.iter().map(|a| a.method.clone()).collect();
        let left_out = left_out_text(&names, study.manifest.max_epochs);
        o.sentence = if o.sentence.is_empty() {
            format!("Over all tasks: {left_out}")
        } else {
            format!("{} {left_out}", o.sentence)
        };
    }
    Some(o)
}

/// "PPO is left out of this comparison: it is run to env-step budgets, …": why the methods
/// `names`, on caps of their own, are not compared with those on the study's `max_epochs`.
fn left_out_text(names: &[String], max_epochs: u32) -> String {
    let one = names.len() == 1;
    format!(
        "{} {} left out of this comparison: {} run to env-step budgets, whose caps in \
         epochs differ from the study's {max_epochs}, so {} epochs ÷ cap {} on another scale.",
        list(names),
        if one { "is" } else { "are" },
        if one { "it is" } else { "they are" },
        if one { "its" } else { "their" },
        if one { "is" } else { "are" },
    )
}

/// The finding over `rows` (at least one): the lowest IQM of epochs ÷ cap, a tie of those
/// that print the same, or that none is finite.
fn lowest_of(rows: &[AggregateRow]) -> OverallFinding {
    let low = rows
        .iter()
        .filter_map(|a| a.iqm.map(|i| i.estimate))
        .filter(|x| x.is_finite())
        .min_by(f64::total_cmp);
    let Some(low) = low else {
        return OverallFinding {
            lowest: Vec::new(),
            iqm: None,
            runner_up: None,
            sentence: "Over all tasks, no method has a finite IQM of epochs ÷ cap (more than a \
                       quarter of every method's runs never reached the target)."
                .into(),
        };
    };
    let printed = sig3(low);
    let lowest: Vec<&AggregateRow> = rows
        .iter()
        .filter(|a| a.iqm.is_some_and(|i| sig3(i.estimate) == printed))
        .collect();
    let iqm = lowest[0].iqm.expect("the lowest has an IQM");
    let names: Vec<String> = lowest.iter().map(|a| a.method.clone()).collect();
    if names.len() > 1 {
        return OverallFinding {
            sentence: format!(
                "Over all tasks, {} tie for the lowest IQM of epochs ÷ cap: {} each.",
                list(&names),
                fraction_text(iqm.estimate)
            ),
            lowest: names,
            iqm: Some(iqm),
            runner_up: None,
        };
    }
    let runner_up = runner_up_of(rows, lowest[0]);
    OverallFinding {
        sentence: single_lowest_sentence(&names[0], &iqm, runner_up.as_ref()),
        lowest: names,
        iqm: Some(iqm),
        runner_up,
    }
}

/// An aggregate row as a method's runs, to compare it.
fn as_runs(a: &AggregateRow) -> MethodRuns {
    MethodRuns {
        method: a.method.clone(),
        finished: a.finished,
        reached: a.reached,
        failed: 0,
        missing: a.not_finished,
        iqm: a.iqm,
    }
}

/// `lowest` against the next-lowest IQM of the other rows, when another has one.
fn runner_up_of(rows: &[AggregateRow], lowest: &AggregateRow) -> Option<Comparison> {
    let runner = rows
        .iter()
        .filter(|a| a.method != lowest.method && a.iqm.is_some())
        .min_by(|a, b| {
            let (x, y) = (a.iqm.map(|i| i.estimate), b.iqm.map(|i| i.estimate));
            x.unwrap_or(f64::INFINITY)
                .total_cmp(&y.unwrap_or(f64::INFINITY))
        });
    runner.and_then(|r| Comparison::new(&as_runs(lowest), &as_runs(r)))
}

/// "Over all tasks, GA+DDPG+HER has the lowest IQM of epochs ÷ cap, …; against the
/// runner-up …".
fn single_lowest_sentence(name: &str, iqm: &Interval, runner_up: Option<&Comparison>) -> String {
    let mut sentence = format!(
        "Over all tasks, {name} has the lowest IQM of epochs ÷ cap, {} {} (stratified by task)",
        fraction_text(iqm.estimate),
        ci_text(iqm)
    );
    match runner_up {
        Some(c) => {
            let _ = write!(
                sentence,
                "; against the runner-up {}, {} {}, {}.",
                c.other,
                fraction_text(c.other_iqm.estimate),
                ci_text(&c.other_iqm),
                verdict_text(c.verdict, "its interval", false)
            );
        }
        None => sentence.push('.'),
    }
    sentence
}
