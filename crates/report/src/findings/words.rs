//! The words the findings are made of: numbers as the tables print them, lists of names,
//! the runs each method finished, and what a verdict says.

use super::{Comparison, MethodRuns, Verdict};
use crate::format::sig3;
use crate::stats::Interval;

/// An IQM of epochs as the tables print it: three significant digits, `not reached (∞)`.
pub(super) fn epochs_text(x: f64) -> String {
    if x.is_finite() {
        format!("{} epochs", sig3(x))
    } else {
        "not reached (∞)".into()
    }
}

/// `[95 % CI lo, hi]`, the ends as the tables print them.
pub(super) fn ci_text(i: &Interval) -> String {
    format!("[95 % CI {}, {}]", sig3(i.lo), sig3(i.hi))
}

/// `a`, `a and b`, `a, b and c`.
pub(super) fn list(names: &[String]) -> String {
    match names {
        [] => String::new(),
        [one] => one.clone(),
        [init @ .., last] => format!("{} and {last}", init.join(", ")),
    }
}

/// `1 run`, `2 runs`: `n` with the word for its number.
pub(super) fn plural(n: usize, one: &str, many: &str) -> String {
    format!("{n} {}", if n == 1 { one } else { many })
}

/// `GA+DDPG+HER (1 failed, 2 missing)`.
fn name_with_losses(m: &MethodRuns) -> String {
    let mut parts = Vec::new();
    if m.failed > 0 {
        parts.push(format!("{} failed", m.failed));
    }
    if m.missing > 0 {
        parts.push(format!("{} missing", m.missing));
    }
    if parts.is_empty() {
        m.method.clone()
    } else {
        format!("{} ({})", m.method, parts.join(", "))
    }
}

/// "A and B reached it in 4 of 4 runs; C never reached it in 4 runs."
pub(super) fn counts_sentence(methods: &[MethodRuns]) -> String {
    let mut groups: Vec<((usize, usize), Vec<String>)> = Vec::new();
    for m in methods {
        let key = (m.reached, m.finished);
        match groups.iter_mut().find(|(k, _)| *k == key) {
            Some((_, names)) => names.push(name_with_losses(m)),
            None => groups.push((key, vec![name_with_losses(m)])),
        }
    }
    let clauses: Vec<String> = groups
        .iter()
        .map(|((reached, finished), names)| {
            let who = list(names);
            if *finished == 0 {
                format!("{who} finished no run")
            } else if *reached == 0 {
                format!(
                    "{who} never reached it in {}",
                    plural(*finished, "run", "runs")
                )
            } else {
                format!(
                    "{who} reached it in {reached} of {}",
                    plural(*finished, "run", "runs")
                )
            }
        })
        .collect();
    format!("{}.", clauses.join("; "))
}

/// ", a ratio of 0.500 (4.00 epochs fewer)", or nothing when either IQM is ∞.
pub(super) fn ratio_text(c: &Comparison) -> String {
    match (c.ratio(), c.difference()) {
        (Some(r), Some(d)) => {
            let diff = if d > 0.0 {
                format!("{} fewer", epochs_text(d))
            } else if d < 0.0 {
                format!("{} more", epochs_text(-d))
            } else {
                "no difference in epochs".into()
            };
            format!(", a ratio of {} ({diff})", sig3(r))
        }
        _ => String::new(),
    }
}

/// What a verdict says, with `subject` the first interval (`its interval`, `their
/// intervals`, `GA+DDPG+HER's interval`).
pub(super) fn verdict_text(v: Verdict, subject: &str, plural: bool) -> String {
    let verb = if plural { "lie" } else { "lies" };
    match v {
        Verdict::Overlap => "the intervals overlap, so the data do not separate them".into(),
        Verdict::Below => format!("{subject} {verb} below"),
        Verdict::Above => format!("{subject} {verb} above"),
    }
}

/// An aggregate IQM as the table prints it.
pub(super) fn fraction_text(x: f64) -> String {
    if x.is_finite() {
        sig3(x)
    } else {
        "not reached (∞)".into()
    }
}
