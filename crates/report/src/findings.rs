//! "What this run found": the report's first lines, in words, computed from the tables.
//!
//! [`findings`] is pure: from the epochs-to-target table ([`Measure::Epochs`]: per
//! (task, method) the IQM over all finished runs, never reached = +∞, with its 95 %
//! bootstrap interval) and the all-tasks aggregate it derives, per task,
//!
//! - which method reached the target in the fewest epochs (the lowest finite IQM; methods
//!   whose IQMs print the same, as the table prints them, are named as a tie), or that every
//!   method reached it in the first epoch on every run (the task separates nothing), or
//!   that no run reached it (the cap may be too low);
//! - the fastest's interval against each other method's: disjoint ([`Verdict::Below`]) or
//!   overlapping ([`Verdict::Overlap`]: the data do not separate them), with the ratio of
//!   the IQMs and their difference in epochs against the default `DDPG+HER` when the study
//!   has a method of that name;
//! - how many runs of each method reached the target, with the failed and missing ones;
//! - `GA+DDPG+HER` against its equal-budget control `RS+DDPG+HER`, when both exist;
//!
//! and over all tasks, the method with the lowest IQM of epochs ÷ cap against the runner-up.
//! Every finding keeps its numbers beside its sentences, so tests can check both.

use std::fmt::Write;

use crate::format::sig3;
use crate::measures::Measure;
use crate::stats::Interval;
use crate::study::Study;
use crate::tables::{AggregateRow, Cell, Tables};

/// The default method the others are set against, when a study has it.
pub const DEFAULT_METHOD: &str = "DDPG+HER";

/// The tuned method compared with its equal-budget control.
pub const TUNED_METHOD: &str = "GA+DDPG+HER";

/// The equal-budget control of [`TUNED_METHOD`]: the same budget spent by random search.
pub const CONTROL_METHOD: &str = "RS+DDPG+HER";

/// How one interval lies against another.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Verdict {
    /// They share at least one point: the data do not separate the two.
    Overlap,
    /// Disjoint, the first below the second (`a.hi < b.lo`).
    Below,
    /// Disjoint, the first above the second (`b.hi < a.lo`).
    Above,
}

impl Verdict {
    /// How `a`'s interval lies against `b`'s.
    pub fn of(a: &Interval, b: &Interval) -> Verdict {
        if a.hi < b.lo {
            Verdict::Below
        } else if b.hi < a.lo {
            Verdict::Above
        } else {
            Verdict::Overlap
        }
    }
}

/// One method's runs on one task.
#[derive(Debug, Clone, PartialEq)]
pub struct MethodRuns {
    /// Method name.
    pub method: String,
    /// Finished runs.
    pub finished: usize,
    /// Of those, runs that reached the target.
    pub reached: usize,
    /// Failed units.
    pub failed: usize,
    /// Units with no result.
    pub missing: usize,
    /// IQM of epochs to target (never = +∞) with its interval; `None` without finished runs.
    pub iqm: Option<Interval>,
}

/// Which method reached the target in the fewest epochs on a task.
#[derive(Debug, Clone, PartialEq)]
pub enum Fastest {
    /// The methods with the lowest finite IQM: one, or several whose IQMs print the same.
    Methods(Vec<String>),
    /// Every method with a finished run reached the target in the first epoch on every run.
    FirstEpochTie,
    /// No finished run of any method reached the target.
    NoneReached,
    /// Some runs reached it, but every method's IQM is ∞ (more than a quarter never did).
    NoFiniteIqm,
    /// No run has finished.
    NoFinishedRun,
}

/// One method's IQM against another's.
#[derive(Debug, Clone, PartialEq)]
pub struct Comparison {
    /// The method compared.
    pub method: String,
    /// Its IQM and interval.
    pub iqm: Interval,
    /// The method it is compared with.
    pub other: String,
    /// That one's IQM and interval.
    pub other_iqm: Interval,
    /// How `iqm`'s interval lies against `other_iqm`'s.
    pub verdict: Verdict,
}

impl Comparison {
    fn new(method: &MethodRuns, other: &MethodRuns) -> Option<Comparison> {
        let (a, b) = (method.iqm?, other.iqm?);
        Some(Comparison {
            method: method.method.clone(),
            iqm: a,
            other: other.method.clone(),
            other_iqm: b,
            verdict: Verdict::of(&a, &b),
        })
    }

    /// `iqm ÷ other_iqm`, when both are finite and the other positive.
    pub fn ratio(&self) -> Option<f64> {
        let (a, b) = (self.iqm.estimate, self.other_iqm.estimate);
        (a.is_finite() && b.is_finite() && b > 0.0).then(|| a / b)
    }

    /// `other_iqm − iqm` in epochs (positive: `method` took fewer), when both are finite.
    pub fn difference(&self) -> Option<f64> {
        let (a, b) = (self.iqm.estimate, self.other_iqm.estimate);
        (a.is_finite() && b.is_finite()).then_some(b - a)
    }
}

/// What one task's epochs-to-target cells say.
#[derive(Debug, Clone, PartialEq)]
pub struct TaskFinding {
    /// Task name.
    pub task: String,
    /// Every method's runs, in manifest order.
    pub methods: Vec<MethodRuns>,
    /// Which method was fastest to the target.
    pub fastest: Fastest,
    /// Each of the fastest methods against each other method with finished runs (empty
    /// unless `fastest` is [`Fastest::Methods`]).
    pub against: Vec<Comparison>,
    /// [`TUNED_METHOD`] against [`CONTROL_METHOD`], when both have finished runs here and
    /// some run reached the target.
    pub control: Option<Comparison>,
    /// The sentences, in order.
    pub sentences: Vec<String>,
}

/// What the all-tasks aggregate says.
#[derive(Debug, Clone, PartialEq)]
pub struct OverallFinding {
    /// The methods with the lowest finite IQM of epochs ÷ cap (several: a tie, as printed);
    /// empty when no method's is finite.
    pub lowest: Vec<String>,
    /// The lowest one's IQM, when there is one.
    pub iqm: Option<Interval>,
    /// The lowest against the runner-up (the next-lowest IQM), when there is a single lowest
    /// and another method with finished runs.
    pub runner_up: Option<Comparison>,
    /// The sentence.
    pub sentence: String,
}

/// Everything "What this run found" says.
#[derive(Debug, Clone, PartialEq)]
pub struct Findings {
    /// One per task, in manifest order.
    pub tasks: Vec<TaskFinding>,
    /// Over all tasks, when the study has a method.
    pub overall: Option<OverallFinding>,
}

impl Findings {
    /// Every sentence, tasks first.
    pub fn sentences(&self) -> Vec<String> {
        let mut out: Vec<String> = self
            .tasks
            .iter()
            .flat_map(|t| t.sentences.iter().cloned())
            .collect();
        out.extend(self.overall.as_ref().map(|o| o.sentence.clone()));
        out
    }
}

/// The findings of `study` from its `tables` (pure).
pub fn findings(study: &Study, tables: &Tables) -> Findings {
    let cells: &[Cell] = tables
        .measures
        .iter()
        .find(|t| t.measure == Measure::Epochs)
        .map_or(&[], |t| &t.cells);
    let tasks = study
        .manifest
        .tasks
        .iter()
        .map(|t| {
            let methods: Vec<MethodRuns> = cells
                .iter()
                .filter(|c| c.task == t.name)
                .map(|c| MethodRuns {
                    method: c.method.clone(),
                    finished: c.finished,
                    reached: c.reached,
                    failed: c.failed.len(),
                    missing: c.missing.len(),
                    iqm: c.iqm,
                })
                .collect();
            let all_first = methods.iter().any(|m| m.finished > 0)
                && cells
                    .iter()
                    .filter(|c| c.task == t.name && c.finished > 0)
                    .all(|c| c.reached == c.finished && c.mean == Some(1.0));
            let caps: Vec<u32> = methods
                .iter()
                .map(|m| study.cap_of(&m.method, &t.name))
                .collect();
            task_finding(&t.name, methods, all_first, &caps)
        })
        .collect();
    // Epochs ÷ cap compares methods only on one scale: those with the study's cap on every
    // task. A method run to an env-step budget has another cap (PPO's 1,000 epochs against
    // DDPG+HER's 50), on which a small fraction says nothing about speed.
    let (same_cap, other_cap): (Vec<&AggregateRow>, Vec<&AggregateRow>) =
        tables.aggregate.iter().partition(|a| {
            study
                .manifest
                .tasks
                .iter()
                .all(|t| study.cap_of(&a.method, &t.name) == study.manifest.max_epochs)
        });
    let overall =
        (!tables.aggregate.is_empty()).then(|| {
            let rows: Vec<AggregateRow> = same_cap.into_iter().cloned().collect();
            let mut o = if rows.is_empty() {
                OverallFinding {
                    lowest: Vec::new(),
                    iqm: None,
                    runner_up: None,
                    sentence: String::new(),
                }
            } else {
                overall(&rows)
            };
            if !other_cap.is_empty() {
                let names: Vec<String> = other_cap.iter().map(|a| a.method.clone()).collect();
                let left_out =
                    format!(
                "{} {} left out of this comparison: {} run to env-step budgets, whose caps in \
                 epochs differ from the study's {}, so {} epochs ÷ cap {} on another scale.",
                list(&names),
                if names.len() == 1 { "is" } else { "are" },
                if names.len() == 1 { "it is" } else { "they are" },
                study.manifest.max_epochs,
                if names.len() == 1 { "its" } else { "their" },
                if names.len() == 1 { "is" } else { "are" },
            );
                o.sentence = if o.sentence.is_empty() {
                    format!("Over all tasks: {left_out}")
                } else {
                    format!("{} {left_out}", o.sentence)
                };
            }
            o
        });
    Findings { tasks, overall }
}

/// An IQM of epochs as the tables print it: three significant digits, `not reached (∞)`.
fn epochs_text(x: f64) -> String {
    if x.is_finite() {
        format!("{} epochs", sig3(x))
    } else {
        "not reached (∞)".into()
    }
}

/// `[95 % CI lo, hi]`, the ends as the tables print them.
fn ci_text(i: &Interval) -> String {
    format!("[95 % CI {}, {}]", sig3(i.lo), sig3(i.hi))
}

/// `a`, `a and b`, `a, b and c`.
fn list(names: &[String]) -> String {
    match names {
        [] => String::new(),
        [one] => one.clone(),
        [init @ .., last] => format!("{} and {last}", init.join(", ")),
    }
}

fn plural(n: usize, one: &str, many: &str) -> String {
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
fn counts_sentence(methods: &[MethodRuns]) -> String {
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
fn ratio_text(c: &Comparison) -> String {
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
fn verdict_text(v: Verdict, subject: &str, plural: bool) -> String {
    let verb = if plural { "lie" } else { "lies" };
    match v {
        Verdict::Overlap => "the intervals overlap, so the data do not separate them".into(),
        Verdict::Below => format!("{subject} {verb} below"),
        Verdict::Above => format!("{subject} {verb} above"),
    }
}

/// The verdict of a group of tied methods against one other: below (above) when every one
/// of theirs is, else overlapping.
fn group_verdict(cs: &[&Comparison]) -> Verdict {
    if cs.iter().all(|c| c.verdict == Verdict::Below) {
        Verdict::Below
    } else if cs.iter().all(|c| c.verdict == Verdict::Above) {
        Verdict::Above
    } else {
        Verdict::Overlap
    }
}

fn task_finding(
    task: &str,
    methods: Vec<MethodRuns>,
    all_first: bool,
    caps: &[u32],
) -> TaskFinding {
    let finished: usize = methods.iter().map(|m| m.finished).sum();
    let reached: usize = methods.iter().map(|m| m.reached).sum();
    let lost = methods.iter().any(|m| m.failed + m.missing > 0);
    let mut sentences = Vec::new();
    let lowest = methods
        .iter()
        .filter_map(|m| m.iqm.map(|i| i.estimate))
        .filter(|x| x.is_finite())
        .min_by(f64::total_cmp);
    let fastest = if finished == 0 {
        Fastest::NoFinishedRun
    } else if all_first {
        Fastest::FirstEpochTie
    } else if reached == 0 {
        Fastest::NoneReached
    } else if let Some(low) = lowest {
        let printed = sig3(low);
        Fastest::Methods(
            methods
                .iter()
                .filter(|m| m.iqm.is_some_and(|i| sig3(i.estimate) == printed))
                .map(|m| m.method.clone())
                .collect(),
        )
    } else {
        Fastest::NoFiniteIqm
    };
    let mut against = Vec::new();
    match &fastest {
        Fastest::NoFinishedRun => {
            sentences.push(format!("On {task}, no run has finished yet."));
        }
        Fastest::FirstEpochTie => {
            sentences.push(format!(
                "On {task}, every method reached the target in the first epoch on every seed \
                 ({}): the task separates nothing (a tie at epoch 1).",
                plural(finished, "run", "runs")
            ));
        }
        Fastest::NoneReached => {
            let (lo, hi) = (caps.iter().min(), caps.iter().max());
            let cap = match (lo, hi) {
                (Some(lo), Some(hi)) if lo != hi => format!("the caps of {lo}–{hi} epochs"),
                (Some(c), _) => format!("the cap of {c} epochs"),
                _ => "the cap".into(),
            };
            sentences.push(format!(
                "On {task}, no method reached the target in any of the {} within {cap}: the \
                 cap may be too low.",
                plural(finished, "finished run", "finished runs")
            ));
        }
        Fastest::NoFiniteIqm => {
            sentences.push(format!(
                "On {task}, no method has a finite IQM (more than a quarter of each method's \
                 runs never reached the target), so none is named fastest."
            ));
        }
        Fastest::Methods(names) => {
            let first = methods.iter().find(|m| m.method == names[0]);
            let iqm = first.and_then(|m| m.iqm).expect("the fastest has an IQM");
            sentences.push(if names.len() == 1 {
                format!(
                    "On {task}, {} reached the target in the fewest epochs: IQM {} {}.",
                    names[0],
                    epochs_text(iqm.estimate),
                    ci_text(&iqm)
                )
            } else {
                format!(
                    "On {task}, {} tie for the fewest epochs to the target: IQM {} each.",
                    list(names),
                    epochs_text(iqm.estimate)
                )
            });
            for f in methods.iter().filter(|m| names.contains(&m.method)) {
                for o in methods.iter().filter(|m| !names.contains(&m.method)) {
                    against.extend(Comparison::new(f, o));
                }
            }
            let (subject, many) = if names.len() == 1 {
                ("its interval", false)
            } else {
                ("their intervals", true)
            };
            // The pair the control sentence compares is left to it.
            let skip = match names.as_slice() {
                [one] if one == TUNED_METHOD => Some(CONTROL_METHOD),
                [one] if one == CONTROL_METHOD => Some(TUNED_METHOD),
                _ => None,
            };
            let has_control = methods.iter().any(|m| m.method == TUNED_METHOD)
                && methods.iter().any(|m| m.method == CONTROL_METHOD);
            let mut clauses = Vec::new();
            let mut grouped: Vec<(Verdict, Vec<String>)> = Vec::new();
            for o in methods.iter().filter(|m| !names.contains(&m.method)) {
                if has_control && skip == Some(o.method.as_str()) {
                    continue;
                }
                let cs: Vec<&Comparison> = against.iter().filter(|c| c.other == o.method).collect();
                if cs.is_empty() {
                    continue;
                }
                let v = group_verdict(&cs);
                if o.method == DEFAULT_METHOD {
                    let ratio = if names.len() == 1 {
                        ratio_text(cs[0])
                    } else {
                        String::new()
                    };
                    clauses.insert(
                        0,
                        format!(
                            "against the default {DEFAULT_METHOD}, IQM {} {}{ratio}: {}",
                            epochs_text(cs[0].other_iqm.estimate),
                            ci_text(&cs[0].other_iqm),
                            verdict_text(v, subject, many)
                        ),
                    );
                    continue;
                }
                match grouped.iter_mut().find(|(g, _)| *g == v) {
                    Some((_, names)) => names.push(o.method.clone()),
                    None => grouped.push((v, vec![o.method.clone()])),
                }
            }
            clauses.extend(grouped.iter().map(|(v, others)| {
                format!(
                    "against {} {}",
                    list(others),
                    verdict_text(*v, subject, many)
                )
            }));
            if !clauses.is_empty() {
                let text = clauses.join("; ");
                sentences.push(format!("A{}.", &text[1..]));
            }
        }
    }
    // The counts, unless every finished run reached the target in epoch 1 (the sentence
    // above says so) or none finished, and no unit failed or is missing.
    let show_counts = match fastest {
        Fastest::FirstEpochTie | Fastest::NoFinishedRun => lost,
        _ => true,
    };
    if show_counts {
        sentences.push(counts_sentence(&methods));
    }
    let informative = matches!(fastest, Fastest::Methods(_) | Fastest::NoFiniteIqm);
    let control = if informative {
        let tuned = methods.iter().find(|m| m.method == TUNED_METHOD);
        let rs = methods.iter().find(|m| m.method == CONTROL_METHOD);
        tuned.zip(rs).and_then(|(a, b)| Comparison::new(a, b))
    } else {
        None
    };
    if let Some(c) = &control {
        sentences.push(format!(
            "{TUNED_METHOD} against its equal-budget control {CONTROL_METHOD}: IQM {} {} \
             against {} {}{}; {}.",
            epochs_text(c.iqm.estimate),
            ci_text(&c.iqm),
            epochs_text(c.other_iqm.estimate),
            ci_text(&c.other_iqm),
            ratio_text(c),
            verdict_text(c.verdict, &format!("{TUNED_METHOD}'s interval"), false)
        ));
    }
    TaskFinding {
        task: task.to_string(),
        methods,
        fastest,
        against,
        control,
        sentences,
    }
}

/// An aggregate IQM as the table prints it.
fn fraction_text(x: f64) -> String {
    if x.is_finite() {
        sig3(x)
    } else {
        "not reached (∞)".into()
    }
}

fn overall(rows: &[AggregateRow]) -> OverallFinding {
    let as_runs = |a: &AggregateRow| MethodRuns {
        method: a.method.clone(),
        finished: a.finished,
        reached: a.reached,
        failed: 0,
        missing: a.not_finished,
        iqm: a.iqm,
    };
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
    let runner = rows
        .iter()
        .filter(|a| a.method != names[0] && a.iqm.is_some())
        .min_by(|a, b| {
            let (x, y) = (a.iqm.map(|i| i.estimate), b.iqm.map(|i| i.estimate));
            x.unwrap_or(f64::INFINITY)
                .total_cmp(&y.unwrap_or(f64::INFINITY))
        });
    let runner_up = runner.and_then(|r| Comparison::new(&as_runs(lowest[0]), &as_runs(r)));
    let mut sentence = format!(
        "Over all tasks, {} has the lowest IQM of epochs ÷ cap, {} {} (stratified by task)",
        names[0],
        fraction_text(iqm.estimate),
        ci_text(&iqm)
    );
    match &runner_up {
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
    OverallFinding {
        lowest: names,
        iqm: Some(iqm),
        runner_up,
        sentence,
    }
}

/// The "What this run found" section of `report.md` (heading, one line on how, one bullet
/// per task, one over all tasks).
pub fn findings_markdown(f: &Findings) -> String {
    let mut out = String::new();
    let _ = writeln!(out, "## What this run found\n");
    let _ = writeln!(
        out,
        "From the epochs-to-target table: per task and method the IQM over all runs (never \
         reached = ∞) with its 95 % bootstrap CI; where two intervals overlap, the data do \
         not separate the two methods.\n"
    );
    for t in &f.tasks {
        let _ = writeln!(out, "- {}", t.sentences.join(" "));
    }
    if let Some(o) = &f.overall {
        let _ = writeln!(out, "- {}", o.sentence);
    }
    out.push('\n');
    out
}

#[cfg(test)]
mod tests {
    use std::path::PathBuf;

    use gadrl_core::{Hyperparams, StopRule};

    use super::*;
    use crate::tables::{AggregateRow, MeasureTable};
    use gadrl_study::layout::{MethodEntry, StudyManifest, TaskEntry, STUDY_SCHEMA};

    const CAP: u32 = 6;

    fn study(tasks: &[&str], methods: &[&str]) -> Study {
        Study {
            dir: PathBuf::from("unused"),
            manifest: StudyManifest {
                schema: STUDY_SCHEMA,
                gadrl_version: "0.1.0".into(),
                name: "constructed".into(),
                config: serde_json::json!({}),
                max_epochs: CAP,
                final_seeds: vec![1, 2, 3, 4],
                tasks: tasks
                    .iter()
                    .map(|t| TaskEntry {
                        name: t.to_string(),
                        task_type: format!("rapier.{t}"),
                        stop: StopRule::FirstReach { threshold: 0.9 },
                    })
                    .collect(),
                methods: methods
                    .iter()
                    .map(|m| MethodEntry {
                        name: m.to_string(),
                        agent_type: "ddpg_her".into(),
                        workers: 1,
                        defaults: Hyperparams::new(),
                        tune: None,
                        final_caps: Vec::new(),
                        paper_row: None,
                        agent_on: Default::default(),
                    })
                    .collect(),
                sweeps: Vec::new(),
            },
            finals: Vec::new(),
            tunes: Vec::new(),
            sweeps: Vec::new(),
            sessions: Vec::new(),
        }
    }

    fn interval(estimate: f64, lo: f64, hi: f64) -> Interval {
        Interval { estimate, lo, hi }
    }

    /// A cell of `finished` runs, `reached` of them, with the given mean and IQM.
    fn cell(
        task: &str,
        method: &str,
        (reached, finished): (usize, usize),
        mean: Option<f64>,
        iqm: Interval,
    ) -> Cell {
        Cell {
            task: task.into(),
            method: method.into(),
            finished,
            reached,
            failed: Vec::new(),
            missing: Vec::new(),
            mean,
            std: None,
            iqm: Some(iqm),
            capped: None,
            workers: 1,
        }
    }

    fn tables(cells: Vec<Cell>, aggregate: Vec<AggregateRow>) -> Tables {
        Tables {
            runs: Vec::new(),
            measures: vec![MeasureTable {
                measure: Measure::Epochs,
                cells,
            }],
            paper: Vec::new(),
            aggregate,
            hyperparams: Vec::new(),
            choices: Vec::new(),
            reevaluations: Vec::new(),
            costs: Vec::new(),
            warnings: Vec::new(),
        }
    }

    fn aggregate(method: &str, iqm: Interval) -> AggregateRow {
        AggregateRow {
            method: method.into(),
            finished: 4,
            reached: 4,
            not_finished: 0,
            iqm: Some(iqm),
        }
    }

    #[test]
    fn every_method_at_epoch_one_is_a_tie_that_separates_nothing() {
        let methods = [TUNED_METHOD, CONTROL_METHOD, DEFAULT_METHOD];
        let s = study(&["reach"], &methods);
        let one = interval(1.0, 1.0, 1.0);
        let mut cells: Vec<Cell> = methods
            .iter()
            .map(|m| cell("reach", m, (4, 4), Some(1.0), one))
            .collect();
        let agg = methods
            .iter()
            .map(|m| aggregate(m, interval(1.0 / 6.0, 1.0 / 6.0, 1.0 / 6.0)));
        let f = findings(&s, &tables(cells.clone(), agg.clone().collect()));
        let t = &f.tasks[0];
        assert_eq!(t.fastest, Fastest::FirstEpochTie);
        assert!(t.against.is_empty() && t.control.is_none());
        assert_eq!(
            t.sentences,
            vec![
                "On reach, every method reached the target in the first epoch on every seed \
                 (12 runs): the task separates nothing (a tie at epoch 1)."
                    .to_string()
            ]
        );
        let o = f.overall.as_ref().unwrap();
        assert_eq!(o.lowest, methods.map(String::from).to_vec());
        assert_eq!(
            o.sentence,
            "Over all tasks, GA+DDPG+HER, RS+DDPG+HER and DDPG+HER tie for the lowest IQM of \
             epochs ÷ cap: 0.167 each."
        );
        // A failed unit is counted, not hidden.
        cells[1].failed = vec![(3, "boom".into())];
        cells[1].finished = 3;
        cells[1].reached = 3;
        let f = findings(&s, &tables(cells, agg.collect()));
        let t = &f.tasks[0];
        assert_eq!(t.fastest, Fastest::FirstEpochTie);
        assert_eq!(
            t.sentences[1],
            "GA+DDPG+HER and DDPG+HER reached it in 4 of 4 runs; RS+DDPG+HER (1 failed) \
             reached it in 3 of 3 runs."
        );
    }

    #[test]
    fn no_method_reaching_the_target_says_the_cap_may_be_too_low() {
        let methods = ["PPO", "A2C", "DDPG"];
        let s = study(&["push"], &methods);
        let never = interval(f64::INFINITY, f64::INFINITY, f64::INFINITY);
        let cells = methods
            .iter()
            .map(|m| cell("push", m, (0, 4), None, never))
            .collect();
        let agg = methods.iter().map(|m| aggregate(m, never)).collect();
        let f = findings(&s, &tables(cells, agg));
        let t = &f.tasks[0];
        assert_eq!(t.fastest, Fastest::NoneReached);
        assert!(t.against.is_empty());
        assert_eq!(
            t.sentences,
            vec![
                "On push, no method reached the target in any of the 12 finished runs within \
                 the cap of 6 epochs: the cap may be too low."
                    .to_string(),
                "PPO, A2C and DDPG never reached it in 4 runs.".to_string(),
            ]
        );
        let o = f.overall.unwrap();
        assert!(o.lowest.is_empty() && o.runner_up.is_none());
        assert!(
            o.sentence.contains("no method has a finite IQM"),
            "{}",
            o.sentence
        );
    }

    #[test]
    fn the_fastest_against_the_default_the_others_and_the_control() {
        let methods = [TUNED_METHOD, CONTROL_METHOD, DEFAULT_METHOD, "PPO", "A2C"];
        let s = study(&["slide"], &methods);
        let never = interval(f64::INFINITY, f64::INFINITY, f64::INFINITY);
        let mut cells = vec![
            cell(
                "slide",
                TUNED_METHOD,
                (4, 4),
                Some(3.0),
                interval(3.0, 2.0, 4.0),
            ),
            cell(
                "slide",
                CONTROL_METHOD,
                (4, 4),
                Some(4.5),
                interval(4.5, 3.5, 5.0),
            ),
            cell(
                "slide",
                DEFAULT_METHOD,
                (4, 4),
                Some(8.0),
                interval(8.0, 6.0, 10.0),
            ),
            cell("slide", "PPO", (0, 4), None, never),
            cell(
                "slide",
                "A2C",
                (3, 4),
                Some(4.0),
                interval(4.0, 3.0, f64::INFINITY),
            ),
        ];
        cells[3].missing = vec![4];
        cells[3].finished = 3;
        let agg = vec![
            aggregate(TUNED_METHOD, interval(0.5, 0.4, 0.6)),
            aggregate(CONTROL_METHOD, interval(0.75, 0.55, 0.9)),
            aggregate(DEFAULT_METHOD, interval(1.3, 1.0, 1.6)),
        ];
        let f = findings(&s, &tables(cells, agg));
        let t = &f.tasks[0];
        assert_eq!(t.fastest, Fastest::Methods(vec![TUNED_METHOD.into()]));
        let verdicts: Vec<(&str, Verdict)> = t
            .against
            .iter()
            .map(|c| (c.other.as_str(), c.verdict))
            .collect();
        assert_eq!(
            verdicts,
            vec![
                (CONTROL_METHOD, Verdict::Overlap),
                (DEFAULT_METHOD, Verdict::Below),
                ("PPO", Verdict::Below),
                ("A2C", Verdict::Overlap),
            ]
        );
        let default = &t.against[1];
        assert_eq!(default.ratio(), Some(3.0 / 8.0));
        assert_eq!(default.difference(), Some(5.0));
        assert_eq!(
            t.sentences,
            vec![
                "On slide, GA+DDPG+HER reached the target in the fewest epochs: IQM 3.00 epochs \
                 [95 % CI 2.00, 4.00]."
                    .to_string(),
                "Against the default DDPG+HER, IQM 8.00 epochs [95 % CI 6.00, 10.0], a ratio \
                 of 0.375 (5.00 epochs fewer): its interval lies below; against PPO its \
                 interval lies below; against A2C the intervals overlap, so the data do not \
                 separate them."
                    .to_string(),
                "GA+DDPG+HER, RS+DDPG+HER and DDPG+HER reached it in 4 of 4 runs; PPO \
                 (1 missing) never reached it in 3 runs; A2C reached it in 3 of 4 runs."
                    .to_string(),
                "GA+DDPG+HER against its equal-budget control RS+DDPG+HER: IQM 3.00 epochs \
                 [95 % CI 2.00, 4.00] against 4.50 epochs [95 % CI 3.50, 5.00], a ratio of \
                 0.667 (1.50 epochs fewer); the intervals overlap, so the data do not \
                 separate them."
                    .to_string(),
            ]
        );
        let o = f.overall.unwrap();
        assert_eq!(o.lowest, vec![TUNED_METHOD.to_string()]);
        let r = o.runner_up.as_ref().unwrap();
        assert_eq!(
            (r.other.as_str(), r.verdict),
            (CONTROL_METHOD, Verdict::Overlap)
        );
        assert_eq!(
            o.sentence,
            "Over all tasks, GA+DDPG+HER has the lowest IQM of epochs ÷ cap, 0.500 \
             [95 % CI 0.400, 0.600] (stratified by task); against the runner-up RS+DDPG+HER, \
             0.750 [95 % CI 0.550, 0.900], the intervals overlap, so the data do not separate \
             them."
        );
    }

    #[test]
    fn intervals_compare_with_infinite_ends() {
        let a = interval(3.0, 2.0, 4.0);
        assert_eq!(
            Verdict::of(&a, &interval(5.0, 4.5, f64::INFINITY)),
            Verdict::Below
        );
        assert_eq!(Verdict::of(&a, &interval(4.0, 4.0, 5.0)), Verdict::Overlap);
        assert_eq!(
            Verdict::of(&interval(9.0, 8.0, f64::INFINITY), &a),
            Verdict::Above
        );
        let never = interval(f64::INFINITY, f64::INFINITY, f64::INFINITY);
        assert_eq!(Verdict::of(&never, &never), Verdict::Overlap);
    }
}
