//! Runs a [`StudyPlan`]: the tunes (each followed by choosing what the final runs use), the
//! sweeps, then every final run in parallel. Every unit's files are its own, so a killed
//! study resumes where it stopped: finished units are kept, a tune continues from its
//! checkpoint, a final run cut short starts again.

use std::path::Path;

use gadrl_core::{first_difference, CancelFlag, DirLock, TuneRecorder};

use crate::layout::{
    final_finished, read_json, read_reevaluations, write_json, StudyManifest, TuneOf, UnitFailure,
};
use crate::plan::{StudyPlan, TuneUnit};
use crate::provenance::{self, Build, Machine, SessionEvent};
use crate::runner::{io_err, Runner, StudyError, StudyObserver, StudyOptions, StudyOutcome};

/// Runs the whole study.
pub fn run_study(
    plan: &StudyPlan,
    options: &StudyOptions,
    cancel: &CancelFlag,
    observer: &dyn StudyObserver,
) -> Result<StudyOutcome, StudyError> {
    let _lock = open_study(plan, options)?;
    let started = provenance::now_unix();
    provenance::append(
        &options.out,
        &SessionEvent::Start {
            schema: provenance::SESSIONS_SCHEMA,
            at_unix: started,
            command: std::env::args().collect(),
            resume: options.resume,
            jobs: options.jobs,
            build: Build::this(),
            machine: Machine::this(),
        },
    )
    .map_err(io_err(format!("writing {}", provenance::SESSIONS_FILE)))?;
    let result = run_units(plan, options, cancel, observer);
    let outcome = match &result {
        Ok(_) => "finished".to_string(),
        Err(StudyError::Cancelled) => "cancelled".to_string(),
        Err(e) => format!("failed: {e}"),
    };
    let now = provenance::now_unix();
    let end = SessionEvent::End {
        schema: provenance::SESSIONS_SCHEMA,
        at_unix: now,
        wall_s: now - started,
        outcome,
    };
    // The study's own error wins over one writing its end line.
    let ended = provenance::append(&options.out, &end)
        .map_err(io_err(format!("writing {}", provenance::SESSIONS_FILE)));
    let outcome = result?;
    ended?;
    Ok(outcome)
}

fn run_units(
    plan: &StudyPlan,
    options: &StudyOptions,
    cancel: &CancelFlag,
    observer: &dyn StudyObserver,
) -> Result<StudyOutcome, StudyError> {
    let runner = Runner {
        plan,
        out: &options.out,
        options,
        cancel,
        observer,
    };
    if options.retry_failed {
        let retried = forget_failures(plan, &options.out)?;
        observer.on_advance(
            0,
            Some(&format!(
                "--retry-failed: {retried} failed unit{} will run again",
                if retried == 1 { "" } else { "s" }
            )),
        );
    }
    observer.on_start(work_total(plan), work_done(plan, &options.out));
    for unit in plan.tunes.iter().chain(&plan.sweeps) {
        runner.run_tune(unit)?;
    }
    runner.run_finals()
}

/// `--retry-failed`: removes the `failed.json` of every tune unit and final run of the plan, so
/// that they run again (a tune continues from its records). Returns how many there were.
fn forget_failures(plan: &StudyPlan, out: &Path) -> Result<usize, StudyError> {
    let tunes = plan
        .tunes
        .iter()
        .map(|u| plan.manifest.unit_dir(out, u.of, u.task));
    let finals = plan.finals.iter().map(|f| plan.manifest.final_path(out, f));
    let mut removed = 0;
    for dir in tunes.chain(finals) {
        let path = dir.join(UnitFailure::FILE);
        match std::fs::remove_file(&path) {
            Ok(()) => removed += 1,
            Err(e) if e.kind() == std::io::ErrorKind::NotFound => {}
            Err(e) => return Err(io_err(format!("removing {}", path.display()))(e)),
        }
    }
    Ok(removed)
}

/// Creates (or, resuming, checks) the study directory and its manifest; holds its lock.
fn open_study(plan: &StudyPlan, options: &StudyOptions) -> Result<DirLock, StudyError> {
    let out = &options.out;
    let manifest_path = out.join(StudyManifest::FILE);
    let exists = manifest_path.exists();
    if exists && !options.resume {
        return Err(StudyError::Input(format!(
            "--out: {} already holds a study (continue it with --resume, or pick another --out)",
            out.display()
        )));
    }
    if !exists && options.resume {
        return Err(StudyError::Input(format!(
            "--resume: {} holds no study to continue",
            out.display()
        )));
    }
    // A new study never writes into someone else's files: its directory is new or empty.
    if !exists {
        if let Ok(mut entries) = std::fs::read_dir(out) {
            if let Some(Ok(entry)) = entries.next() {
                return Err(StudyError::Input(format!(
                    "--out: {} is not empty (it holds {:?}) and holds no study: pick a new or \
                     empty directory",
                    out.display(),
                    entry.file_name()
                )));
            }
        } else if out.exists() && !out.is_dir() {
            return Err(StudyError::Input(format!(
                "--out: {} is not a directory",
                out.display()
            )));
        }
    }
    std::fs::create_dir_all(out).map_err(|e| {
        StudyError::Input(format!(
            "--out: cannot write results to {}: {e}",
            out.display()
        ))
    })?;
    let lock = DirLock::acquire(out).map_err(|e| StudyError::Input(format!("--out: {e}")))?;
    if exists {
        let old: StudyManifest = read_json(&manifest_path)
            .map_err(|e| StudyError::Input(format!("--resume: {e}")))?
            .ok_or_else(|| StudyError::Input("--resume: experiment.json vanished".into()))?;
        if old.gadrl_version != gadrl_core::VERSION {
            return Err(StudyError::Input(format!(
                "--resume: {} holds a study started by gadrl {}, this is gadrl {}: its results \
                 would mix two versions' (finish it with gadrl {}, or start a new study)",
                out.display(),
                old.gadrl_version,
                gadrl_core::VERSION,
                old.gadrl_version
            )));
        }
        if let Some(key) = first_difference(&old.config, &plan.manifest.config) {
            return Err(StudyError::Input(format!(
                "--resume: {} holds a study of a different config (first difference at `{key}`)",
                out.display()
            )));
        }
    } else {
        write_json(&manifest_path, &plan.manifest).map_err(io_err("writing experiment.json"))?;
    }
    Ok(lock)
}

fn reevaluation_items(plan: &StudyPlan, unit: &TuneUnit) -> u64 {
    let TuneOf::Method(m) = unit.of else {
        return 0;
    };
    plan.methods[m]
        .tune
        .as_ref()
        .map_or(0, |t| (t.reevaluate_top * t.reevaluate_seeds.len()) as u64)
}

fn work_total(plan: &StudyPlan) -> u64 {
    let tunes: u64 = plan
        .tunes
        .iter()
        .chain(&plan.sweeps)
        .map(|u| u.max_candidates.unwrap_or(0) + reevaluation_items(plan, u))
        .sum();
    tunes + plan.finals.len() as u64
}

fn work_done(plan: &StudyPlan, out: &Path) -> u64 {
    let tunes: u64 = plan
        .tunes
        .iter()
        .chain(&plan.sweeps)
        .map(|u| {
            let dir = plan.manifest.unit_dir(out, u.of, u.task);
            let records = TuneRecorder::read_evaluations(&dir).map_or(0, |r| r.len() as u64);
            let reevaluated = read_reevaluations(&dir).map_or(0, |r| r.len() as u64);
            records + reevaluated
        })
        .sum();
    let finals = plan
        .finals
        .iter()
        .filter(|f| final_finished(&plan.manifest.final_path(out, f)))
        .count();
    tunes + finals as u64
}
