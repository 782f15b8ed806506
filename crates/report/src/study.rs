//! A study directory read into memory: the manifest, every final run, tune and sweep.

use std::io;
use std::path::{Path, PathBuf};

use gadrl_core::{
    read_jsonl, read_progress, BestRecord, Evaluation, ProgressCsv, ProgressRow, RunRecord,
};

use crate::error::ReportError;
use gadrl_study::layout::{
    final_dir, read_json, sweep_dir, tune_dir, Chosen, StudyManifest, SweepEntry, UnitFailure,
    STUDY_SCHEMA,
};
use gadrl_study::provenance::{read_sessions, Session, SESSIONS_FILE};

/// Everything a report is made from.
#[derive(Debug, Clone)]
pub struct Study {
    /// The study directory.
    pub dir: PathBuf,
    /// `experiment.json`.
    pub manifest: StudyManifest,
    /// Every (method, task, final seed), methods, then tasks, then seeds in manifest order.
    pub finals: Vec<FinalRun>,
    /// Every tune of a tuned method, in manifest order (one per task, or the `tune_on` one and
    /// each task tuned separately, in task order).
    pub tunes: Vec<TuneData>,
    /// Every sweep, in manifest order.
    pub sweeps: Vec<SweepData>,
    /// `sessions.jsonl`: the `gadrl run` sessions that wrote it (empty for older studies).
    pub sessions: Vec<Session>,
}

/// One final run of a (method, task, seed).
#[derive(Debug, Clone)]
pub struct FinalRun {
    /// The method's name.
    pub method: String,
    /// The task's name.
    pub task: String,
    /// The seed.
    pub seed: u64,
    /// What its directory holds.
    pub state: RunState,
}

/// What a final run's directory holds.
#[derive(Debug, Clone)]
pub enum RunState {
    /// `run.json` and `progress.csv`: it finished.
    Finished {
        /// `run.json`.
        record: Box<RunRecord>,
        /// `progress.csv`'s complete rows.
        rows: Vec<ProgressRow>,
    },
    /// `failed.json`: it could not finish.
    Failed {
        /// Why.
        reason: String,
    },
    /// Neither: not run yet, still running, or lost.
    Missing,
}

/// One tune's files.
#[derive(Debug, Clone)]
pub struct TuneData {
    /// The tuned method's name.
    pub method: String,
    /// The task it was tuned on.
    pub task: String,
    /// `evaluations.jsonl`, sorted by ask index (empty if the file is absent).
    pub evaluations: Vec<Evaluation>,
    /// `best.json`, if written.
    pub best: Option<BestRecord>,
    /// `chosen.json`, if written.
    pub chosen: Option<Chosen>,
}

/// One sweep's evaluations.
#[derive(Debug, Clone)]
pub struct SweepData {
    /// Its manifest entry.
    pub entry: SweepEntry,
    /// `evaluations.jsonl`, sorted by ask index (empty if absent).
    pub evaluations: Vec<Evaluation>,
}

fn io_error(path: &Path) -> impl FnOnce(io::Error) -> ReportError + '_ {
    move |source| ReportError::Io {
        path: path.to_path_buf(),
        source,
    }
}

/// Reads a JSON file, `None` if it does not exist.
fn json<T: serde::de::DeserializeOwned>(path: &Path) -> Result<Option<T>, ReportError> {
    read_json(path).map_err(|e| match e.kind() {
        io::ErrorKind::InvalidData => ReportError::Parse {
            path: path.to_path_buf(),
            message: e.to_string(),
        },
        _ => io_error(path)(e),
    })
}

/// Reads `evaluations.jsonl` (a last line a kill cut short is ignored), sorted by index;
/// empty if the file does not exist.
pub fn read_evaluations(path: &Path) -> Result<Vec<Evaluation>, ReportError> {
    let mut out: Vec<Evaluation> = read_jsonl(path).map_err(|e| match e.kind() {
        io::ErrorKind::InvalidData => ReportError::Parse {
            path: path.to_path_buf(),
            message: e.to_string(),
        },
        _ => io_error(path)(e),
    })?;
    out.sort_by_key(|e| e.index);
    Ok(out)
}

impl FinalRun {
    /// Reads the run directory of (`method`, `task`, `seed`) under `study_dir`.
    pub fn load(
        study_dir: &Path,
        method: &str,
        task: &str,
        seed: u64,
    ) -> Result<Self, ReportError> {
        let dir = final_dir(study_dir, method, task, seed);
        let state = if let Some(f) = json::<UnitFailure>(&dir.join(UnitFailure::FILE))? {
            RunState::Failed { reason: f.reason }
        } else if dir.join(RunRecord::FILE).exists() {
            let record = RunRecord::read(&dir).map_err(|e| ReportError::Parse {
                path: dir.join(RunRecord::FILE),
                message: e.to_string(),
            })?;
            let csv = dir.join(ProgressCsv::FILE);
            let rows = read_progress(&csv).map_err(|e| match e.kind() {
                io::ErrorKind::InvalidData => ReportError::Parse {
                    path: csv.clone(),
                    message: e.to_string(),
                },
                _ => io_error(&csv)(e),
            })?;
            RunState::Finished {
                record: Box::new(record),
                rows,
            }
        } else {
            RunState::Missing
        };
        Ok(Self {
            method: method.to_string(),
            task: task.to_string(),
            seed,
            state,
        })
    }
}

impl TuneData {
    /// Reads the tune directory of (`method`, `task`) under `study_dir`.
    pub fn load(study_dir: &Path, method: &str, task: &str) -> Result<Self, ReportError> {
        let dir = tune_dir(study_dir, method, task);
        Ok(Self {
            method: method.to_string(),
            task: task.to_string(),
            evaluations: read_evaluations(&dir.join("evaluations.jsonl"))?,
            best: json(&dir.join("best.json"))?,
            chosen: json(&dir.join(Chosen::FILE))?,
        })
    }
}

impl Study {
    /// Reads a study directory: `experiment.json` must exist; absent unit files count as
    /// missing, unreadable ones are errors naming the file.
    pub fn load(dir: &Path) -> Result<Self, ReportError> {
        let manifest_path = dir.join(StudyManifest::FILE);
        let manifest: StudyManifest =
            json(&manifest_path)?.ok_or(ReportError::NoManifest(manifest_path.clone()))?;
        if manifest.schema != STUDY_SCHEMA {
            return Err(ReportError::Parse {
                path: manifest_path,
                message: format!(
                    "schema {} is not one this gadrl reads (it reads schema {STUDY_SCHEMA}; \
                     the study was written by gadrl {})",
                    manifest.schema, manifest.gadrl_version
                ),
            });
        }
        let mut finals = Vec::new();
        let mut tunes = Vec::new();
        for (mi, m) in manifest.methods.iter().enumerate() {
            // Only the tasks it runs on: its other cells are not run, not missing.
            for t in manifest.tasks.iter().filter(|t| m.runs_on(&t.name)) {
                for &seed in &manifest.final_seeds {
                    finals.push(FinalRun::load(dir, &m.name, &t.name, seed)?);
                }
            }
            // Each task, or the `tune_on` one and those tuned separately.
            for task in manifest.tuned_tasks(mi) {
                tunes.push(TuneData::load(dir, &m.name, &manifest.tasks[task].name)?);
            }
        }
        let sweeps = manifest
            .sweeps
            .iter()
            .map(|s| {
                Ok(SweepData {
                    entry: s.clone(),
                    evaluations: read_evaluations(
                        &sweep_dir(dir, &s.name).join("evaluations.jsonl"),
                    )?,
                })
            })
            .collect::<Result<_, ReportError>>()?;
        let sessions = read_sessions(dir).map_err(|source| ReportError::Io {
            path: dir.join(SESSIONS_FILE),
            source,
        })?;
        Ok(Self {
            dir: dir.to_path_buf(),
            manifest,
            finals,
            tunes,
            sweeps,
            sessions,
        })
    }

    /// The final runs of (`method`, `task`), in seed order.
    pub fn runs_of<'a>(
        &'a self,
        method: &'a str,
        task: &'a str,
    ) -> impl Iterator<Item = &'a FinalRun> {
        self.finals
            .iter()
            .filter(move |r| r.method == method && r.task == task)
    }
}
