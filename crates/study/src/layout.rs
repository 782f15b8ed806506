//! Where `gadrl run` puts things, and `experiment.json`, the manifest a report starts from.
//!
//! ```text
//! <out>/experiment.json                        the manifest (this module's StudyManifest)
//! <out>/sessions.jsonl                         each `gadrl run` on it: command, commit,
//!                                              machine, start and end (study::provenance)
//! <out>/<method>/<task>/tune/                  a tune: evaluations.jsonl, state.json, best.json,
//!                                              reevaluations.jsonl, chosen.json (what the
//!                                              final runs use; or failed.json)
//! <out>/<method>/<task>/seed-<k>/              a final run: progress.csv, run.json
//!                                              (or failed.json with the reason)
//! <out>/sweeps/<sweep>/tune/                   a one-parameter sweep (grid), its evaluations
//! <out>/report/                                report.md, tables (CSV), figures (PNG, SVG)
//! ```
//!
//! A unit is finished when its directory says so ([`final_state`], [`tune_state`]); the
//! study runs only the units that are not.

use std::collections::BTreeMap;
use std::io;
use std::path::{Path, PathBuf};

use gadrl_core::{
    read_jsonl, write_atomic, BestRecord, Hyperparams, RunRecord, StopRule, TrainOutcome,
    TuneRecorder,
};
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
    /// Epoch cap of the final runs (they run to it unless `stop_at_target`) of a method without an env-step
    /// budget; [`StudyManifest::final_max_epochs`] gives each unit's.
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
    /// The cap of its final runs on each task, in the manifest's task order. Empty in an
    /// `experiment.json` written before env-step budgets: the study's `max_epochs` everywhere.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub final_caps: Vec<FinalCap>,
    /// The paper's row (Sehgal et al., Tables 5–8) the report sets this method beside, when
    /// it is not the method's own name (`paper_row = "GA+DDPG+HER"` for the paper's set).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub paper_row: Option<String>,
    /// Its agent's settings on single tasks (`agent_on`: task name → key paths), applied to
    /// its agent there (final runs and the base agent of a tune there). Empty in files written
    /// before it, and for a method with one agent everywhere.
    #[serde(default, skip_serializing_if = "BTreeMap::is_empty")]
    pub agent_on: BTreeMap<String, Hyperparams>,
    /// The tasks (names) it runs on; empty: every task (and in files written before it).
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub tasks: Vec<String>,
}

impl MethodEntry {
    /// Whether the method runs on the task named `task` (its `tasks`, or every task).
    pub fn runs_on(&self, task: &str) -> bool {
        self.tasks.is_empty() || self.tasks.iter().any(|t| t == task)
    }
}

/// The cap of a method's final runs on one task.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct FinalCap {
    /// Epochs its final runs train at most (to it, unless `stop_at_target`): the study's `max_epochs`, or
    /// `ceil(max_env_steps / steps_per_epoch)` with an env-step budget.
    pub max_epochs: u32,
    /// The env-step budget it comes from (absent: the study's `max_epochs`).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub max_env_steps: Option<u64>,
    /// With a budget: env steps of one epoch, the task's epoch episodes × its episode length
    /// × the agent's workers.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub steps_per_epoch: Option<u64>,
}

/// How a method is tuned.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct TuneEntry {
    /// The optimizer type (`ga`, `random_search`, …).
    pub optimizer: String,
    /// Tune once on this task (its name) and use the result on every task but those in
    /// `separately`; `None`: tune on each task.
    pub tune_on: Option<String>,
    /// With `tune_on`: the tasks (names) tuned on themselves instead, whose final runs use
    /// their own tune's choice (`tune_separately`). Empty in files written before it.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub separately: Vec<String>,
    /// Epoch cap of each evaluation.
    pub max_epochs: u32,
    /// Candidates re-run on fresh seeds before choosing (0: take the tune's best).
    pub reevaluate_top: usize,
    /// The searched keys.
    pub keys: Vec<String>,
}

impl TuneEntry {
    /// Whether the method has a tune on the task named `task`: on every task without
    /// `tune_on`, else on the `tune_on` task and on each of `separately`.
    pub fn tunes_on(&self, task: &str) -> bool {
        match &self.tune_on {
            None => true,
            Some(on) => on == task || self.separately.iter().any(|s| s == task),
        }
    }

    /// The task (its name) whose tune's choice the final runs on `task` use.
    pub fn tune_for<'a>(&'a self, task: &'a str) -> &'a str {
        match &self.tune_on {
            Some(on) if !self.separately.iter().any(|s| s == task) => on,
            _ => task,
        }
    }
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

/// One re-evaluation run, a line of `reevaluations.jsonl` in a tune directory (appended as it
/// finishes, so a resume does not redo it).
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct ReevaluationRun {
    /// The candidate's evaluation index in the tune.
    pub index: u64,
    /// The fresh seed.
    pub seed: u64,
    /// The training outcome, or why the run failed.
    pub outcome: Result<TrainOutcome, String>,
}

/// `failed.json`: a unit that could not finish, and why.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct UnitFailure {
    /// Layout version.
    pub schema: u32,
    /// What went wrong.
    pub reason: String,
}

/// One final run: a method and a task (indices into the manifest's lists) and a seed.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct FinalUnit {
    /// The method's index.
    pub method: usize,
    /// The task's index.
    pub task: usize,
    /// The seed.
    pub seed: u64,
}

/// Whose tune a tune unit is.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum TuneOf {
    /// A tuned method's (its index).
    Method(usize),
    /// A sweep's (its index).
    Sweep(usize),
}

/// What a unit's directory says of it.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum UnitState {
    /// Not run yet, running, or cut short (a final run starts again, a tune continues).
    Pending,
    /// Finished: a final run's `run.json`, a tuned method's `chosen.json`.
    Done,
    /// Finished without a result: `failed.json`.
    Failed,
}

impl StudyManifest {
    /// The file name inside the study directory.
    pub const FILE: &'static str = "experiment.json";

    /// The directory of final run `f` in the study directory `out`.
    pub fn final_path(&self, out: &Path, f: &FinalUnit) -> PathBuf {
        final_dir(
            out,
            &self.methods[f.method].name,
            &self.tasks[f.task].name,
            f.seed,
        )
    }

    /// The directory of the tune of `of` (a method on task `task`, or a sweep) in `out`.
    pub fn unit_dir(&self, out: &Path, of: TuneOf, task: usize) -> PathBuf {
        match of {
            TuneOf::Method(m) => tune_dir(out, &self.methods[m].name, &self.tasks[task].name),
            TuneOf::Sweep(s) => sweep_dir(out, &self.sweeps[s].name),
        }
    }

    /// The tasks (indices) method `method` has a tune on, in task order; none if untuned.
    pub fn tuned_tasks(&self, method: usize) -> Vec<usize> {
        let m = &self.methods[method];
        let Some(tune) = &m.tune else {
            return Vec::new();
        };
        (0..self.tasks.len())
            .filter(|&t| tune.tunes_on(&self.tasks[t].name) && m.runs_on(&self.tasks[t].name))
            .collect()
    }

    /// Whether method `method` runs on task `task` (indices).
    pub fn runs_on(&self, method: usize, task: usize) -> bool {
        self.methods[method].runs_on(&self.tasks[task].name)
    }

    /// The task (index) whose tune's choice the final runs of method `method` on task `task`
    /// use: its `tune_on` task, or `task` itself (tuned on each task, or separately); `None`
    /// for an untuned method, or a `tune_on` naming no task of the manifest.
    pub fn tune_task(&self, method: usize, task: usize) -> Option<usize> {
        let tune = self.methods[method].tune.as_ref()?;
        let name = tune.tune_for(&self.tasks[task].name);
        self.tasks.iter().position(|t| t.name == name)
    }

    /// The epoch cap of the final runs of method `method` on task `task`.
    pub fn final_max_epochs(&self, method: usize, task: usize) -> u32 {
        self.methods[method]
            .final_caps
            .get(task)
            .map_or(self.max_epochs, |c| c.max_epochs)
    }
}

impl ReevaluationRun {
    /// The file name inside a tune directory.
    pub const FILE: &'static str = "reevaluations.jsonl";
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

/// A final run's state: `run.json` (done), `failed.json` (failed), or neither.
pub fn final_state(dir: &Path) -> UnitState {
    if dir.join(RunRecord::FILE).exists() {
        UnitState::Done
    } else if dir.join(UnitFailure::FILE).exists() {
        UnitState::Failed
    } else {
        UnitState::Pending
    }
}

/// Whether a final run is finished (done or failed): a study does not run it again.
pub fn final_finished(dir: &Path) -> bool {
    final_state(dir) != UnitState::Pending
}

/// A tuned method's tune unit's state: `chosen.json` (done), `failed.json` (failed), or
/// neither (a sweep's tune, which chooses nothing, stays pending: a resume asks its finished
/// grid again, which runs nothing).
pub fn tune_state(dir: &Path) -> UnitState {
    if dir.join(Chosen::FILE).exists() {
        UnitState::Done
    } else if dir.join(UnitFailure::FILE).exists() {
        UnitState::Failed
    } else {
        UnitState::Pending
    }
}

/// Whether the tune in `dir` had asked and recorded all its candidates (`best.json` says so).
pub fn tune_search_finished(dir: &Path) -> bool {
    read_json::<BestRecord>(&dir.join(TuneRecorder::BEST))
        .ok()
        .flatten()
        .is_some_and(|b| b.finished)
}

/// The re-evaluation runs recorded in the tune directory `dir` (none if it has none).
pub fn read_reevaluations(dir: &Path) -> io::Result<Vec<ReevaluationRun>> {
    read_jsonl(&dir.join(ReevaluationRun::FILE))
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

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_manifest_written_before_budgets_caps_every_unit_at_max_epochs() {
        let old = serde_json::json!({
            "schema": 1,
            "gadrl_version": "0.1.0",
            "name": "old",
            "config": {},
            "max_epochs": 60,
            "final_seeds": [0],
            "tasks": [{ "name": "reach", "task_type": "point_reach",
                        "stop": { "rule": "first_reach", "threshold": 0.85 } }],
            "methods": [{ "name": "PPO", "agent_type": "ppo", "workers": 1,
                          "defaults": {}, "tune": null }]
        });
        let manifest: StudyManifest = serde_json::from_value(old).unwrap();
        assert!(manifest.methods[0].final_caps.is_empty());
        assert_eq!(manifest.final_max_epochs(0, 0), 60);
        let out = Path::new("out");
        let f = FinalUnit {
            method: 0,
            task: 0,
            seed: 3,
        };
        assert_eq!(
            manifest.final_path(out, &f),
            final_dir(out, "PPO", "reach", 3)
        );
    }

    #[test]
    fn a_task_tuned_separately_uses_its_own_tune_and_older_manifests_read_without_it() {
        let task = |name: &str| {
            serde_json::json!({ "name": name, "task_type": "point_reach",
                                "stop": { "rule": "first_reach", "threshold": 0.85 } })
        };
        let tune = serde_json::json!({ "optimizer": "ga", "tune_on": "push", "max_epochs": 5,
                                       "reevaluate_top": 0, "keys": ["gamma"] });
        let method = |name: &str, tune: &serde_json::Value| {
            serde_json::json!({ "name": name, "agent_type": "ddpg_her", "workers": 1,
                                "defaults": {}, "tune": tune })
        };
        let old = serde_json::json!({
            "schema": 1, "gadrl_version": "0.1.0", "name": "old", "config": {},
            "max_epochs": 60, "final_seeds": [0],
            "tasks": [task("reach"), task("push"), task("aubo")],
            "methods": [method("once", &tune), method("each", &serde_json::json!({
                "optimizer": "ga", "tune_on": null, "max_epochs": 5, "reevaluate_top": 0,
                "keys": [] })), method("fixed", &serde_json::Value::Null)]
        });
        let mut manifest: StudyManifest = serde_json::from_value(old).unwrap();
        assert!(manifest.methods[0]
            .tune
            .as_ref()
            .unwrap()
            .separately
            .is_empty());
        assert!(manifest.methods[0].agent_on.is_empty());
        assert_eq!(manifest.tuned_tasks(0), [1]);
        assert_eq!(
            (0..3).map(|t| manifest.tune_task(0, t)).collect::<Vec<_>>(),
            [Some(1), Some(1), Some(1)]
        );
        assert_eq!(manifest.tuned_tasks(1), [0, 1, 2]);
        assert_eq!(manifest.tune_task(1, 2), Some(2));
        assert!(manifest.tuned_tasks(2).is_empty());
        assert_eq!(manifest.tune_task(2, 0), None);

        manifest.methods[0].tune.as_mut().unwrap().separately = vec!["aubo".into()];
        assert_eq!(manifest.tuned_tasks(0), [1, 2]);
        assert_eq!(
            (0..3).map(|t| manifest.tune_task(0, t)).collect::<Vec<_>>(),
            [Some(1), Some(1), Some(2)]
        );
        let again: StudyManifest =
            serde_json::from_value(serde_json::to_value(&manifest).unwrap()).unwrap();
        assert_eq!(again, manifest);
    }
}
