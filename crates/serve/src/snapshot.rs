//! The served directory as it is now: each unit's state, what it has done, the time spent
//! and an estimate of what is left (`/api/study`).
//!
//! States: a tune is `missing` (nothing yet), `tuning` (evaluations being recorded),
//! `re-evaluating` (its search finished, `chosen.json` not yet written), `done` or `failed`;
//! a final run is `missing`, `running` (`progress.csv` but no `run.json`), `done` or
//! `failed`. A unit that would be running while no `gadrl` process holds the directory's lock
//! (no heartbeat for a minute) is `stopped`: cut short, and `gadrl run` resumes it.

use std::collections::HashMap;
use std::path::Path;
use std::time::{SystemTime, UNIX_EPOCH};

use gadrl_core::{BestRecord, DirLock, Evaluation, ProgressCsv, RunRecord, TuneRecorder};
use gadrl_study::estimate::TUNE_LOW_SHARE;
use gadrl_study::layout::{read_json, Chosen, ReevaluationRun, UnitFailure};
use gadrl_study::provenance::{read_sessions, SessionEvent};
use serde::Serialize;

use crate::cache::FileCache;
use crate::source::{FinalGroup, Source, TuneRef};

/// `/api/study`.
#[derive(Debug, Clone, Serialize)]
pub struct Snapshot {
    /// `study` or `tune`.
    pub kind: &'static str,
    /// Its name.
    pub name: String,
    /// Whether a `gadrl` process holds the directory now (a heartbeat within a minute).
    pub live: bool,
    /// Seconds since the lock's last heartbeat, if there is a lock file.
    pub heartbeat_age_s: Option<f64>,
    /// Wall seconds of every session so far (a live one up to now).
    pub spent_s: f64,
    /// What is left, in wall seconds at the last session's `--jobs`, if anything is priced.
    pub left_s: Option<Range>,
    /// How `left_s` was made, and what it could not price.
    pub left_basis: String,
    /// Units unfinished with nothing alike run yet, left out of `left_s` (a lower bound then).
    pub unpriced: usize,
    /// Units finished (done or failed) and all of them.
    pub units_finished: usize,
    /// All units: tunes and final runs.
    pub units_total: usize,
    /// Why tune budgets are unknown, if they are.
    pub plan_note: Option<String>,
    /// The tunes.
    pub tunes: Vec<TuneUnit>,
    /// The final-run groups.
    pub finals: Vec<FinalUnits>,
    /// The report's files (`report/`), once written.
    pub report: Vec<String>,
}

/// A low and a high estimate.
#[derive(Debug, Clone, Copy, Serialize, PartialEq)]
pub struct Range {
    /// At the least.
    pub low: f64,
    /// At the most.
    pub high: f64,
}

/// One tune.
#[derive(Debug, Clone, Serialize)]
pub struct TuneUnit {
    /// Its position in the list (`/api/tune/<id>`).
    pub id: usize,
    /// Its method.
    pub method: String,
    /// Its task.
    pub task: String,
    /// Its state.
    pub state: &'static str,
    /// Evaluation records so far.
    pub evaluations: usize,
    /// The most it asks, if known.
    pub budget: Option<u64>,
    /// Re-evaluation runs recorded, and planned.
    pub reevaluations: (usize, u64),
    /// The best measured fitness so far.
    pub best_fitness: Option<f64>,
    /// The chosen candidate's index, once chosen.
    pub chosen: Option<u64>,
    /// Core-seconds its evaluations took.
    pub core_s: f64,
    /// Changes whenever its files do (the page redraws its charts then).
    pub version: String,
}

/// The final runs of one method on one task.
#[derive(Debug, Clone, Serialize)]
pub struct FinalUnits {
    /// Its position in the list (`/api/finals/<id>`).
    pub id: usize,
    /// The method.
    pub method: String,
    /// The task.
    pub task: String,
    /// Each run.
    pub runs: Vec<FinalRunUnit>,
    /// Changes whenever its files do.
    pub version: String,
}

/// One final run.
#[derive(Debug, Clone, Serialize)]
pub struct FinalRunUnit {
    /// Its seed.
    pub seed: u64,
    /// Its state.
    pub state: &'static str,
    /// Epochs recorded in `progress.csv`.
    pub epochs: u32,
    /// Its epoch cap.
    pub max_epochs: u32,
    /// Why it failed.
    pub reason: Option<String>,
}

fn now_unix() -> f64 {
    SystemTime::now()
        .duration_since(UNIX_EPOCH)
        .map_or(0.0, |d| d.as_secs_f64())
}

/// A short digest of `parts`, for versions.
fn digest(parts: impl Iterator<Item = String>) -> String {
    use std::hash::{Hash, Hasher};
    let mut h = std::collections::hash_map::DefaultHasher::new();
    for p in parts {
        p.hash(&mut h);
    }
    format!("{:016x}", h.finish())
}

/// A file's size and modification time, for versions ("" when absent).
pub fn stamp(path: &Path) -> String {
    match std::fs::metadata(path) {
        Ok(m) => {
            let t = m
                .modified()
                .ok()
                .and_then(|t| t.duration_since(UNIX_EPOCH).ok())
                .map_or(0, |d| d.as_nanos());
            format!("{}.{}", m.len(), t)
        }
        Err(_) => String::new(),
    }
}

/// What a tune's directory says now.
pub struct TuneNow {
    /// Its state.
    pub state: &'static str,
    /// Its evaluation records.
    pub evaluations: std::sync::Arc<Vec<Evaluation>>,
    /// `best.json`.
    pub best: Option<BestRecord>,
    /// `chosen.json`.
    pub chosen: Option<Chosen>,
    /// Re-evaluation runs recorded.
    pub reevaluated: usize,
    /// Changes whenever its files do.
    pub version: String,
}

/// Reads a tune's directory.
pub fn tune_now(t: &TuneRef, live: bool, cache: &FileCache) -> TuneNow {
    let evaluations = cache.evaluations(&t.dir.join(TuneRecorder::EVALUATIONS));
    let best: Option<BestRecord> = read_json(&t.dir.join(TuneRecorder::BEST)).ok().flatten();
    let chosen: Option<Chosen> = read_json(&t.dir.join(Chosen::FILE)).ok().flatten();
    let reevaluated = std::fs::read(t.dir.join(ReevaluationRun::FILE))
        .map_or(0, |b| b.iter().filter(|&&c| c == b'\n').count());
    let running = |s| if live { s } else { "stopped" };
    let state = if chosen.is_some() {
        "done"
    } else if t.dir.join(UnitFailure::FILE).exists() {
        "failed"
    } else if best.as_ref().is_some_and(|b| b.finished) && t.reevaluations > 0 {
        running("re-evaluating")
    } else if best.as_ref().is_some_and(|b| b.finished) {
        // A sweep's grid, or a tune directory: finished when its search is.
        "done"
    } else if !evaluations.is_empty() || t.dir.join(TuneRecorder::STATE).exists() {
        running("tuning")
    } else {
        "missing"
    };
    let version = digest(
        [
            TuneRecorder::EVALUATIONS,
            TuneRecorder::BEST,
            Chosen::FILE,
            ReevaluationRun::FILE,
            UnitFailure::FILE,
        ]
        .iter()
        .map(|f| stamp(&t.dir.join(f))),
    );
    TuneNow {
        state,
        evaluations,
        best,
        chosen,
        reevaluated,
        version,
    }
}

/// What a final run's directory says now: its state, its rows, why it failed.
pub fn run_now(
    dir: &Path,
    live: bool,
    cache: &FileCache,
) -> (
    &'static str,
    std::sync::Arc<Vec<gadrl_core::ProgressRow>>,
    Option<String>,
) {
    let rows = cache.progress(&dir.join(ProgressCsv::FILE));
    if dir.join(RunRecord::FILE).exists() {
        ("done", rows, None)
    } else if let Ok(Some(f)) = read_json::<UnitFailure>(&dir.join(UnitFailure::FILE)) {
        ("failed", rows, Some(f.reason))
    } else if dir.join(ProgressCsv::FILE).exists() {
        (if live { "running" } else { "stopped" }, rows, None)
    } else {
        ("missing", rows, None)
    }
}

/// The version of a final-run group: its runs' files.
fn group_version(g: &FinalGroup) -> String {
    digest(g.runs.iter().flat_map(|(_, d)| {
        [
            stamp(&d.join(ProgressCsv::FILE)),
            stamp(&d.join(RunRecord::FILE)),
            stamp(&d.join(UnitFailure::FILE)),
        ]
    }))
}

/// Whether a `gadrl` process holds `dir` now, and its heartbeat's age.
pub fn liveness(dir: &Path) -> (bool, Option<f64>) {
    let age = DirLock::heartbeat_age(dir);
    (age.is_some_and(|a| a < DirLock::STALE_AFTER_S), age)
}

/// Seconds per epoch and epochs, summed: what priced runs so far cost.
#[derive(Default, Clone, Copy)]
struct Pace {
    seconds: f64,
    epochs: f64,
}

impl Pace {
    fn add(&mut self, seconds: f64, epochs: f64) {
        self.seconds += seconds;
        self.epochs += epochs;
    }

    fn epoch_s(self) -> Option<f64> {
        (self.epochs > 0.0).then(|| self.seconds / self.epochs)
    }
}

/// The served directory now.
pub fn snapshot(source: &Source, cache: &FileCache) -> Snapshot {
    let (live, heartbeat_age_s) = if source.kind == "study" {
        liveness(&source.dir)
    } else {
        // `gadrl tune` locks its `<out>` directory, the tune's parent.
        let own = liveness(&source.tunes[0].dir);
        if own.1.is_some() {
            own
        } else {
            source.tunes[0].dir.parent().map_or((false, None), liveness)
        }
    };
    // What has run first: each unit's files now, and what an epoch has cost so far, per
    // unit and per agent (with its workers) and task over every unit, so that a unit with
    // nothing run yet is priced at the pace of runs alike.
    let group_runs: Vec<Vec<_>> = source
        .finals
        .iter()
        .map(|g| {
            g.runs
                .iter()
                .map(|(_, d)| run_now(d, live, cache))
                .collect()
        })
        .collect();
    let tune_nows: Vec<TuneNow> = source
        .tunes
        .iter()
        .map(|t| tune_now(t, live, cache))
        .collect();
    let mut like: HashMap<(&str, &str), Pace> = HashMap::new();
    let mut group_paces = Vec::new();
    for (g, runs) in source.finals.iter().zip(&group_runs) {
        let mut pace = Pace::default();
        for (_, rows, _) in runs {
            if let Some(last) = rows.last() {
                pace.add(last.wall_s, f64::from(last.epoch));
            }
        }
        like.entry((&g.agent, &g.task))
            .or_default()
            .add(pace.seconds, pace.epochs);
        group_paces.push(pace);
    }
    for (t, now) in source.tunes.iter().zip(&tune_nows) {
        if t.agent.is_empty() {
            continue;
        }
        let entry = like.entry((&t.agent, &t.task)).or_default();
        for e in now.evaluations.iter().filter(|e| e.cached_of.is_none()) {
            entry.add(e.wall_s, f64::from(e.epochs_trained));
        }
    }
    // A unit's own pace, else that of runs alike; whether it was borrowed.
    let pace_of = |own: Pace, agent: &str, task: &str| {
        own.epoch_s().map(|s| (s, false)).or_else(|| {
            like.get(&(agent, task))
                .and_then(|p| p.epoch_s())
                .map(|s| (s, true))
        })
    };

    let mut finished = 0;
    let mut total = 0;
    let mut left = Range {
        low: 0.0,
        high: 0.0,
    };
    let mut unpriced = 0usize;
    let mut borrowed = 0usize;

    let mut finals = Vec::new();
    for (id, ((g, now), &own)) in source
        .finals
        .iter()
        .zip(group_runs)
        .zip(&group_paces)
        .enumerate()
    {
        let mut runs = Vec::new();
        let mut stopped_at = Vec::new();
        for ((seed, _), (state, rows, reason)) in g.runs.iter().zip(now) {
            if state == "done" {
                stopped_at.push(rows.last().map_or(0, |r| r.epoch));
            }
            runs.push(FinalRunUnit {
                seed: *seed,
                state,
                epochs: rows.last().map_or(0, |r| r.epoch),
                max_epochs: g.max_epochs,
                reason,
            });
        }
        stopped_at.sort_unstable();
        let typical_end = if source.stop_at_target && !stopped_at.is_empty() {
            stopped_at[stopped_at.len() / 2]
        } else {
            g.max_epochs
        };
        let pace = pace_of(own, &g.agent, &g.task);
        for r in &runs {
            total += 1;
            if matches!(r.state, "done" | "failed") {
                finished += 1;
                continue;
            }
            let Some((epoch_s, lent)) = pace else {
                unpriced += 1;
                continue;
            };
            borrowed += usize::from(lent);
            let high = f64::from(g.max_epochs.saturating_sub(r.epochs));
            let low = f64::from(typical_end.saturating_sub(r.epochs)).min(high);
            left.low += low * epoch_s;
            left.high += high * epoch_s;
        }
        finals.push(FinalUnits {
            id,
            method: g.method.clone(),
            task: g.task.clone(),
            runs,
            version: group_version(g),
        });
    }

    let mut tunes = Vec::new();
    for (id, (t, now)) in source.tunes.iter().zip(tune_nows).enumerate() {
        total += 1;
        let core_s: f64 = now.evaluations.iter().map(|e| e.wall_s).sum();
        let measured = now
            .evaluations
            .iter()
            .filter(|e| e.cached_of.is_none())
            .count();
        if matches!(now.state, "done" | "failed") {
            finished += 1;
        } else {
            // Evaluations left at this tune's own mean so far; before its first, at the pace
            // of its pair's final runs (its method on its task) or of runs alike, over a share
            // of its cap, as `gadrl run --estimate` prices a tune.
            let own_group = source
                .finals
                .iter()
                .position(|g| g.method == t.method && g.task == t.task)
                .map_or_else(Pace::default, |g| group_paces[g]);
            let epoch_pace = pace_of(own_group, &t.agent, &t.task);
            let per_eval = if measured > 0 {
                Some((core_s / measured as f64, core_s / measured as f64))
            } else {
                match (epoch_pace, t.max_epochs) {
                    (Some((s, lent)), Some(cap)) => {
                        borrowed += usize::from(lent);
                        Some((s * f64::from(cap) * TUNE_LOW_SHARE, s * f64::from(cap)))
                    }
                    _ => None,
                }
            };
            match (per_eval, t.budget) {
                (Some((lo, hi)), Some(budget)) => {
                    let n = budget.saturating_sub(now.evaluations.len() as u64) as f64;
                    left.low += n * lo;
                    left.high += n * hi;
                    let reeval = t.reevaluations.saturating_sub(now.reevaluated as u64) as f64;
                    if let (Some((s, _)), Some(cap)) = (epoch_pace, t.max_epochs) {
                        left.low += reeval * s * f64::from(cap) * TUNE_LOW_SHARE;
                        left.high += reeval * s * f64::from(cap);
                    }
                }
                _ => unpriced += 1,
            }
        }
        tunes.push(TuneUnit {
            id,
            method: t.method.clone(),
            task: t.task.clone(),
            state: now.state,
            evaluations: now.evaluations.len(),
            budget: t.budget,
            reevaluations: (now.reevaluated, t.reevaluations),
            best_fitness: now
                .best
                .as_ref()
                .map(|b| b.fitness)
                .filter(|f| f.is_finite()),
            chosen: now.chosen.as_ref().map(|c| c.index),
            core_s,
            version: now.version,
        });
    }

    let sessions = read_sessions(&source.dir).unwrap_or_default();
    let now = now_unix();
    let mut spent_s = 0.0;
    let mut jobs = 1usize;
    for s in &sessions {
        if let SessionEvent::Start {
            at_unix, jobs: j, ..
        } = &s.start
        {
            jobs = (*j).max(1);
            spent_s += match &s.end {
                Some((wall, _)) => *wall,
                None if live => (now - at_unix).max(0.0),
                None => 0.0,
            };
        }
    }
    if sessions.is_empty() {
        spent_s = tunes.iter().map(|t| t.core_s).sum();
    }
    let all_finished = finished == total;
    let left_s = (!all_finished && (left.high > 0.0 || unpriced == 0)).then(|| Range {
        low: left.low / jobs as f64,
        high: left.high / jobs as f64,
    });
    let left_basis = if all_finished {
        "every unit has finished".to_string()
    } else {
        let mut basis = format!(
            "each unit's epochs left priced at the seconds per epoch its own runs took so far \
             (a tune's: its evaluations'), as `gadrl run --estimate` prices them, over {jobs} \
             job{} (the last session's --jobs)",
            if jobs == 1 { "" } else { "s" },
        );
        if borrowed > 0 {
            basis += &format!(
                "; {borrowed} unit(s) with nothing run yet at the pace of runs alike (the same \
                 agent and workers on the same task)"
            );
        }
        if unpriced > 0 {
            basis += &format!(
                "; {unpriced} unit(s) with nothing alike run yet are not priced: at least this \
                 much is left"
            );
        }
        basis
    };
    let report = report_files(&source.dir);
    Snapshot {
        kind: source.kind,
        name: source.name.clone(),
        live,
        heartbeat_age_s,
        spent_s,
        left_s,
        left_basis,
        unpriced,
        units_finished: finished,
        units_total: total,
        plan_note: source.plan_note.clone(),
        tunes,
        finals,
        report,
    }
}

/// The plain files in `<dir>/report/` (names only, sorted); empty before a report.
pub fn report_files(dir: &Path) -> Vec<String> {
    let mut names: Vec<String> = std::fs::read_dir(dir.join("report"))
        .map(|entries| {
            entries
                .filter_map(Result::ok)
                .filter(|e| e.file_type().is_ok_and(|t| t.is_file()))
                .filter_map(|e| e.file_name().into_string().ok())
                .filter(|n| crate::routes::plain_name(n))
                .collect()
        })
        .unwrap_or_default();
    names.sort();
    names
}
