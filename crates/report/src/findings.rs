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

use crate::measures::Measure;
use crate::stats::Interval;
use crate::study::Study;
use crate::tables::{Cell, Tables};

mod overall;
mod task;
mod words;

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
    /// `method` against `other`, when both have an IQM.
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
        .map(|t| task::task_finding(study, cells, &t.name))
        .collect();
    Findings {
        tasks,
        overall: overall::overall_finding(study, &tables.aggregate),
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
mod tests;
