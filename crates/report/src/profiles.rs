//! Performance profiles (rliable's, Agarwal et al., 2021), one figure per task,
//! `profile-<task>`: per method, the fraction of its finished final runs that had reached
//! the target within x training env steps (all workers), a step curve over a log x axis
//! from the task's first epoch (the fewest env steps a run of the task had after its first
//! epoch, where every curve starts at 0: no run can reach the target sooner) to the
//! method's budget on the task (the most env steps one of its runs ran), where it stops:
//! what happened beyond it was not measured. A run that
//! never reached the target never counts, so a curve ends below 1 by the share of such runs.
//! Failed and missing runs are left out. The curves are drawn from the one ending highest
//! to the one ending lowest (the legend in that order), so a curve that stays at 0 is not
//! hidden under the others' start. No band: with n runs a step is 1/n, and seven methods'
//! bootstrap bands laid over each other hide the steps; the uncertainty of the same runs is
//! drawn in `intervals-env_steps` and `probability-of-improvement`.
//!
//! rliable's profile is the fraction of runs scoring above τ, over τ; here the score is
//! "reached the target within x env steps", so the profile is the empirical distribution of
//! env steps to the target. One figure per task, not pooled: the tasks' env steps differ by
//! orders of magnitude and pooling would need a normalisation (by which method's steps?)
//! that the report has no ground for; per task the x axis is the env-steps table's own unit.

use crate::figures::{log_range, method_index, FigureSpec};
use crate::format::file_stem;
use crate::plot::{Line, LineChart, Marks, Scale, PALETTE, SERIES_WIDTH};
use crate::study::{RunState, Study};
use crate::summary::{budget, runs_of};
use crate::tables::{RunResult, Tables};

/// One method's profile on a task: env steps to the target of its runs that reached it
/// (sorted), its finished runs and its budget.
struct Profile {
    k: usize,
    name: String,
    reached: Vec<f64>,
    finished: usize,
    budget: f64,
}

/// The step curve of a profile from `start`: `(start, 0)`, then at each distinct value the
/// fraction before and after it, then `(budget, final fraction)`.
fn step_curve(p: &Profile, start: f64) -> Vec<(f64, f64)> {
    let n = p.finished.max(1) as f64;
    let mut points = vec![(start, 0.0)];
    let mut before = 0.0;
    let mut distinct = p.reached.clone();
    distinct.dedup();
    for v in distinct {
        let after = p.reached.iter().filter(|r| **r <= v).count() as f64 / n;
        points.push((v, before));
        points.push((v, after));
        before = after;
    }
    points.push((p.budget, before));
    points
}

/// The profiles of every method with a finished run on `task`.
fn profiles(study: &Study, tables: &Tables, task: &str) -> Vec<Profile> {
    study
        .manifest
        .methods
        .iter()
        .filter_map(|m| {
            let runs = runs_of(tables, &m.name, task);
            let budget = budget(&runs)?;
            let mut reached: Vec<f64> = runs
                .iter()
                .filter_map(|r| match &r.result {
                    RunResult::Reached(at) => Some(at.env_steps as f64),
                    _ => None,
                })
                .collect();
            reached.sort_by(f64::total_cmp);
            let finished = runs
                .iter()
                .filter(|r| matches!(r.result, RunResult::Reached(_) | RunResult::Never { .. }))
                .count();
            Some(Profile {
                k: method_index(study, &m.name),
                name: m.name.clone(),
                reached,
                finished,
                budget,
            })
        })
        .collect()
}

/// The fewest env steps a finished final run on `task` had after its first epoch.
fn first_epoch(study: &Study, task: &str) -> Option<f64> {
    study
        .finals
        .iter()
        .filter(|r| r.task == task)
        .filter_map(|r| match &r.state {
            RunState::Finished { rows, .. } => rows.first().map(|r| r.env_steps as f64),
            _ => None,
        })
        .reduce(f64::min)
}

/// The performance profile of every task with a finished final run.
pub fn profile_figures(study: &Study, tables: &Tables) -> Vec<FigureSpec> {
    let mut out = Vec::new();
    for task in &study.manifest.tasks {
        let mut profiles = profiles(study, tables, &task.name);
        if profiles.is_empty() {
            continue;
        }
        let start = first_epoch(study, &task.name)
            .into_iter()
            .chain(profiles.iter().flat_map(|p| p.reached.first().copied()))
            .reduce(f64::min)
            .unwrap_or(1.0);
        let x_range = log_range(profiles.iter().map(|p| p.budget).chain([start]));
        // Highest final fraction first (stable: manifest order among equals).
        let fraction = |p: &Profile| p.reached.len() as f64 / p.finished.max(1) as f64;
        profiles.sort_by(|a, b| fraction(b).total_cmp(&fraction(a)));
        let lines = profiles
            .iter()
            .map(|p| {
                let points = step_curve(p, start);
                Line {
                    label: format!("{} ({}/{} reached)", p.name, p.reached.len(), p.finished),
                    colour: PALETTE[p.k % PALETTE.len()],
                    points,
                    width: SERIES_WIDTH,
                    marker: 0,
                    band: Vec::new(),
                }
            })
            .collect();
        out.push(FigureSpec {
            stem: format!("profile-{}", file_stem(&task.name)),
            caption: format!(
                "{}: performance profile (rliable's) — per method, the fraction of its \
                 finished final runs that had reached the target within x training env steps \
                 (all workers, log axis); a curve stops at the method's budget on the task \
                 and ends below 1 by the share of runs that never reached the target (drawn \
                 from the highest ending to the lowest; the intervals of the same runs are in \
                 the interval estimates)",
                task.name
            ),
            chart: LineChart {
                title: format!("{} — runs at the target by env steps", task.name),
                x_desc: "training env steps (log)".into(),
                y_desc: "fraction of runs at the target".into(),
                x_range,
                y_range: (-0.02, 1.02),
                integer_x: false,
                x_scale: Scale::Log,
                y_scale: Scale::Linear,
                lines,
                reference: None,
                marks: Marks::default(),
            },
        });
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_profile_steps_up_at_each_reached_value_and_stops_at_the_budget() {
        // Four runs: two reached at 2k, one at 5k, one never; budget 50k.
        let p = Profile {
            k: 0,
            name: "m".into(),
            reached: vec![2000.0, 2000.0, 5000.0],
            finished: 4,
            budget: 50_000.0,
        };
        assert_eq!(
            step_curve(&p, 1000.0),
            vec![
                (1000.0, 0.0),
                (2000.0, 0.0),
                (2000.0, 0.5),
                (5000.0, 0.5),
                (5000.0, 0.75),
                (50_000.0, 0.75)
            ]
        );
        // None reached: flat at 0 up to the budget.
        let none = Profile {
            reached: vec![],
            ..p
        };
        assert_eq!(
            step_curve(&none, 1000.0),
            vec![(1000.0, 0.0), (50_000.0, 0.0)]
        );
    }
}
