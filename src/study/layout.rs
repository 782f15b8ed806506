//! Where `gadrl run` puts things, and `experiment.json`, the manifest a report starts from.
//!
//! ```text
//! <out>/experiment.json                        the manifest (this module's StudyManifest)
//! <out>/<method>/<task>/tune/                  a tune: evaluations.jsonl, state.json, best.json,
//!                                              chosen.json (what the final runs use)
//! <out>/<method>/<task>/seed-<k>/              a final run: progress.csv, run.json
//!                                              (or failed.json with the reason)
//! <out>/sweeps/<sweep>/tune/                   a one-parameter sweep (grid), its evaluations
//! <out>/report/                                report.md, tables (CSV), figures (PNG, SVG)
//! ```

use std::io;
use std::path::{Path, PathBuf};

use gadrl_core::{write_atomic, Hyperparams, StopRule};
use serde::{Deserialize, Serialize};

/// Version of `experiment.json`, `chosen.json` and `failed.json`.
pub const STUDY_SCHEMA: u32 = 1;

/// `<out>/experiment.json`: what the study is, written before its first unit runs.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct StudyManifest {
    /// Layout version.
    pub schema: u32,
    /// gadrl version that wrote it.
    pub gadrl_version: String,
    /// The experiment's name.
    pub name: String,
    /// The resolved experiment file; a resume must match it.
    pub config: serde_json::Value,
    /// Epoch cap of the final runs (they always run to it).
    pub max_epochs: u32,
    /// Seeds of the final runs (disjoint from every tuning seed).
    pub final_seeds: Vec<u64>,
    /// The tasks, in config order.
    pub tasks: Vec<TaskEntry>,
    /// The methods, in config order.
    pub methods: Vec<MethodEntry>,
    /// The one-parameter sweeps.
    #[serde(default)]
    pub sweeps: Vec<SweepEntry>,
}

/// One task of a study.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct TaskEntry {
    /// Its directory name (the task type unless the config names it).
    pub name: String,
    /// The task type, e.g. `rapier.fetch_push`.
    pub task_type: String,
    /// When a run reached the target on it.
    pub stop: StopRule,
}

/// One method of a study.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct MethodEntry {
    /// Its name, also its directory (`GA+DDPG+HER`).
    pub name: String,
    /// The agent type (`ddpg_her`).
    pub agent_type: String,
    /// Emulated workers per epoch of the agent (the paper's DDPG+HER: 4 MPI workers).
    pub workers: usize,
    /// The agent's values of the searched keys before tuning (the defaults).
    pub defaults: Hyperparams,
    /// How it is tuned, if it is.
    pub tune: Option<TuneEntry>,
}

/// How a method is tuned.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct TuneEntry {
    /// The optimizer type (`ga`, `random_search`, …).
    pub optimizer: String,
    /// Tune once on this task (its name) and use the result on every task; `None`: tune on
    /// each task.
    pub tune_on: Option<String>,
    /// Epoch cap of each evaluation.
    pub max_epochs: u32,
    /// Candidates re-run on fresh seeds before choosing (0: take the tune's best).
    pub reevaluate_top: usize,
    /// The searched keys.
    pub keys: Vec<String>,
}

/// A one-parameter sweep (the paper's Fig. 1).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct SweepEntry {
    /// Its name, also its directory under `sweeps/`.
    pub name: String,
    /// The task it runs on (its name).
    pub task: String,
    /// The swept key.
    pub key: String,
}

/// `chosen.json` in a tune directory: the hyperparameters the final runs use, and how they
/// were chosen.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Chosen {
    /// Layout version.
    pub schema: u32,
    /// The chosen candidate's evaluation index in the tune.
    pub index: u64,
    /// Its hyperparameters.
    pub hyperparams: Hyperparams,
    /// Its fitness in the tune (one noisy measurement, the best of many: biased high).
    #[serde(with = "gadrl_core::fitness_serde")]
    pub tune_fitness: f64,
    /// The re-evaluated candidates (empty without `reevaluate_top`), best tune fitness first.
    pub reevaluated: Vec<Reevaluation>,
}

/// One candidate re-run on fresh seeds.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Reevaluation {
    /// Its evaluation index in the tune.
    pub index: u64,
    /// Its hyperparameters.
    pub hyperparams: Hyperparams,
    /// Its fitness in the tune.
    #[serde(with = "gadrl_core::fitness_serde")]
    pub tune_fitness: f64,
    /// The fresh seeds.
    pub seeds: Vec<u64>,
    /// Epochs to target per fresh seed (null: never within the tune's cap).
    pub epochs_to_target: Vec<Option<u32>>,
    /// The fitness over the fresh seeds.
    #[serde(with = "gadrl_core::fitness_serde")]
    pub fitness: f64,
}

/// `failed.json`: a unit that could not finish, and why.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct UnitFailure {
    /// Layout version.
    pub schema: u32,
    /// What went wrong.
    pub reason: String,
}

impl StudyManifest {
    /// The file name inside the study directory.
    pub const FILE: &'static str = "experiment.json";
}

impl Chosen {
    /// The file name inside a tune directory.
    pub const FILE: &'static str = "chosen.json";
}

impl UnitFailure {
    /// The file name inside a unit's directory.
    pub const FILE: &'static str = "failed.json";
}

/// `<out>/<method>/<task>/seed-<seed>`.
pub fn final_dir(out: &Path, method: &str, task: &str, seed: u64) -> PathBuf {
    out.join(method).join(task).join(format!("seed-{seed}"))
}

/// `<out>/<method>/<task>/tune`.
pub fn tune_dir(out: &Path, method: &str, task: &str) -> PathBuf {
    out.join(method).join(task).join("tune")
}

/// `<out>/sweeps/<sweep>/tune`.
pub fn sweep_dir(out: &Path, sweep: &str) -> PathBuf {
    out.join("sweeps").join(sweep).join("tune")
}

/// `<out>/report`.
pub fn report_dir(out: &Path) -> PathBuf {
    out.join("report")
}

/// Writes `value` as pretty JSON to `path`, atomically.
pub fn write_json<T: Serialize>(path: &Path, value: &T) -> io::Result<()> {
    let mut bytes = serde_json::to_vec_pretty(value).map_err(io::Error::other)?;
    bytes.push(b'\n');
    write_atomic(path, &bytes)
}

/// Reads JSON from `path`; `Ok(None)` if the file does not exist.
pub fn read_json<T: serde::de::DeserializeOwned>(path: &Path) -> io::Result<Option<T>> {
    match std::fs::read(path) {
        Ok(bytes) => serde_json::from_slice(&bytes).map(Some).map_err(|e| {
            io::Error::new(
                io::ErrorKind::InvalidData,
                format!("{}: {e}", path.display()),
            )
        }),
        Err(e) if e.kind() == io::ErrorKind::NotFound => Ok(None),
        Err(e) => Err(e),
    }
}
