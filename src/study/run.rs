//! Runs a [`StudyPlan`]: the tunes (each followed by choosing what the final runs use), the
//! sweeps, then every final run in parallel. Every unit's files are its own, so a killed
//! study resumes where it stopped: finished units are kept, a tune continues from its
//! checkpoint, a final run cut short starts again.

use std::io;
use std::path::{Path, PathBuf};

use gadrl_core::{first_difference, CancelFlag, DirLock, LocalPool, TuneError, TuneRecorder};

use super::final_runs::{final_finished, final_path};
use super::layout::{read_json, sweep_dir, tune_dir, write_json, StudyManifest};
use super::plan::{StudyPlan, TuneOf, TuneUnit};
use super::tune_units::read_reevaluations;

/// How to run a study.
#[derive(Debug, Clone)]
pub struct StudyOptions {
    /// The study directory.
    pub out: PathBuf,
    /// Continue the study in `out`.
    pub resume: bool,
    /// Units (final runs, evaluations) run at once.
    pub jobs: usize,
}

/// Hears of a study's progress; called from worker threads too.
pub trait StudyObserver: Sync {
    /// Before any work: the work items in all (evaluations, re-evaluation runs, final runs)
    /// and how many are already done (a resume).
    fn on_start(&self, _total: u64, _done: u64) {}
    /// `n` more work items are done; `line` describes a finished unit, if one finished.
    fn on_advance(&self, _n: u64, _line: Option<&str>) {}
    /// What is running now (a unit and its epoch).
    fn on_status(&self, _status: &str) {}
}

impl StudyObserver for () {}

/// Why a study stopped.
#[derive(Debug, thiserror::Error)]
pub enum StudyError {
    /// The directory cannot hold this study (exists without `--resume`, holds another
    /// config, …): bad input, nothing was run.
    #[error("{0}")]
    Input(String),
    /// Writing or reading the study's files failed.
    #[error("{context}: {source}")]
    Io {
        /// What was being done.
        context: String,
        /// The I/O error.
        source: io::Error,
    },
    /// A tune could not go on.
    #[error("tune of {unit}: {source}")]
    Tune {
        /// Which tune.
        unit: String,
        /// Why.
        source: TuneError,
    },
    /// The cancellation flag was set; finished work is kept.
    #[error("cancelled; the finished units and evaluations are kept (resume to go on)")]
    Cancelled,
}

pub(super) fn io_err(context: impl Into<String>) -> impl FnOnce(io::Error) -> StudyError {
    let context = context.into();
    move |source| StudyError::Io { context, source }
}

/// What a finished study did.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct StudyOutcome {
    /// Final runs that finished.
    pub finals_ok: usize,
    /// Final runs that failed (with `failed.json`).
    pub finals_failed: usize,
}

/// Runs the whole study.
pub fn run_study(
    plan: &StudyPlan,
    options: &StudyOptions,
    cancel: &CancelFlag,
    observer: &dyn StudyObserver,
) -> Result<StudyOutcome, StudyError> {
    let _lock = open_study(plan, options)?;
    let runner = Runner {
        plan,
        out: &options.out,
        options,
        cancel,
        observer,
    };
    observer.on_start(work_total(plan), work_done(plan, &options.out));
    for unit in plan.tunes.iter().chain(&plan.sweeps) {
        runner.run_tune(unit)?;
    }
    runner.run_finals()
}

/// A study being run: its plan, where it goes, how, and who hears of it.
#[derive(Clone, Copy)]
pub(super) struct Runner<'a> {
    pub plan: &'a StudyPlan,
    pub out: &'a Path,
    pub options: &'a StudyOptions,
    pub cancel: &'a CancelFlag,
    pub observer: &'a dyn StudyObserver,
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

pub(super) fn unit_dir(plan: &StudyPlan, unit: &TuneUnit, out: &Path) -> PathBuf {
    match unit.of {
        TuneOf::Method(m) => tune_dir(out, &plan.methods[m].name, &plan.tasks[unit.task].name),
        TuneOf::Sweep(s) => sweep_dir(out, &plan.manifest.sweeps[s].name),
    }
}

pub(super) fn unit_label(plan: &StudyPlan, unit: &TuneUnit) -> String {
    match unit.of {
        TuneOf::Method(m) => format!("{} on {}", plan.methods[m].name, plan.tasks[unit.task].name),
        TuneOf::Sweep(s) => format!("sweep {}", plan.manifest.sweeps[s].name),
    }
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
            let dir = unit_dir(plan, u, out);
            let records = TuneRecorder::read_evaluations(&dir).map_or(0, |r| r.len() as u64);
            let reevaluated = read_reevaluations(&dir).map_or(0, |r| r.len() as u64);
            records + reevaluated
        })
        .sum();
    let finals = plan
        .finals
        .iter()
        .filter(|f| final_finished(&final_path(plan, out, f)))
        .count();
    tunes + finals as u64
}

pub(super) fn executor(options: &StudyOptions) -> LocalPool {
    if options.jobs > 1 {
        LocalPool::parallel()
    } else {
        LocalPool::sequential()
    }
}
