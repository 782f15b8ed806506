//! What is served: a study directory (`experiment.json`) or a tune directory (`state.json`),
//! read once into the list of its tunes and final-run groups; their files are read again on
//! every request.

use std::path::{Path, PathBuf};

use gadrl_core::{StopRule, TuneRecorder, TuneState};
use gadrl_study::layout::{final_dir, read_json, tune_dir, StudyManifest};
use gadrl_study::{ExperimentFile, StudyPlan};

use crate::error::ServeError;

/// One tune of the served directory.
#[derive(Debug, Clone)]
pub struct TuneRef {
    /// Its method's name (a tune directory's: its tune's name).
    pub method: String,
    /// Its task's name (empty for a tune directory).
    pub task: String,
    /// The method's position in the manifest (its colour).
    pub method_index: usize,
    /// Its directory.
    pub dir: PathBuf,
    /// The most candidates it asks, if its optimizer says.
    pub budget: Option<u64>,
    /// Re-evaluation runs after the search (top × seeds).
    pub reevaluations: u64,
    /// Its evaluations' epoch cap.
    pub max_epochs: Option<u32>,
    /// Its agent and workers (`ddpg_her×4`; empty for a tune directory): runs alike in cost.
    pub agent: String,
}

/// The final runs of one method on one task.
#[derive(Debug, Clone)]
pub struct FinalGroup {
    /// The method's name.
    pub method: String,
    /// The task's name.
    pub task: String,
    /// The method's position in the manifest.
    pub method_index: usize,
    /// The task's stop rule.
    pub stop: StopRule,
    /// Each seed and its run directory.
    pub runs: Vec<(u64, PathBuf)>,
    /// The runs' epoch cap.
    pub max_epochs: u32,
    /// Its agent and workers (`ddpg_her×4`): runs alike in cost.
    pub agent: String,
}

/// The served directory.
#[derive(Debug, Clone)]
pub struct Source {
    /// The directory given.
    pub dir: PathBuf,
    /// `study` or `tune`.
    pub kind: &'static str,
    /// The study's or tune's name.
    pub name: String,
    /// The study's manifest (none for a tune directory).
    pub manifest: Option<StudyManifest>,
    /// Its tunes, in manifest order.
    pub tunes: Vec<TuneRef>,
    /// Its final-run groups, methods then tasks in manifest order.
    pub finals: Vec<FinalGroup>,
    /// Whether final runs stop at the target (`stop_at_target`).
    pub stop_at_target: bool,
    /// Why the tunes' budgets are unknown, when the plan could not be rebuilt.
    pub plan_note: Option<String>,
}

impl Source {
    /// Reads `dir`: a study directory (`experiment.json`), a tune directory (`state.json`),
    /// or a `gadrl tune --out` directory holding `tune/`.
    pub fn open(dir: &Path) -> Result<Self, ServeError> {
        if !dir.is_dir() {
            return Err(ServeError::NotADirectory(dir.to_path_buf()));
        }
        let manifest_path = dir.join(StudyManifest::FILE);
        if manifest_path.exists() {
            let manifest: StudyManifest = read_json(&manifest_path)
                .map_err(|e| ServeError::Read(manifest_path.clone(), e.to_string()))?
                .ok_or_else(|| ServeError::Read(manifest_path.clone(), "vanished".into()))?;
            return Ok(Self::of_study(dir, manifest));
        }
        for candidate in [dir.to_path_buf(), dir.join("tune")] {
            if candidate.join(TuneRecorder::STATE).exists()
                || candidate.join(TuneRecorder::EVALUATIONS).exists()
            {
                return Ok(Self::of_tune(dir, &candidate));
            }
        }
        Err(ServeError::NotAStudy(dir.to_path_buf()))
    }

    fn of_study(dir: &Path, manifest: StudyManifest) -> Self {
        // The plan gives each tune's budget: the experiment file it was made from, planned
        // again (nothing is written). A study written by a build with other plugins may not
        // plan here; its budgets are then unknown.
        let plan = serde_json::from_value::<ExperimentFile>(manifest.config.clone())
            .map_err(|e| e.to_string())
            .and_then(|file| StudyPlan::build(&file).map_err(|e| e.to_string()));
        let stop_at_target = manifest
            .config
            .pointer("/experiment/stop_at_target")
            .and_then(serde_json::Value::as_bool)
            .unwrap_or(false);
        let mut tunes = Vec::new();
        let mut finals = Vec::new();
        for (mi, m) in manifest.methods.iter().enumerate() {
            for ti in manifest.tuned_tasks(mi) {
                let task = &manifest.tasks[ti].name;
                let planned = plan.as_ref().ok().and_then(|p| {
                    p.tunes
                        .iter()
                        .find(|u| u.of == gadrl_study::layout::TuneOf::Method(mi) && u.task == ti)
                });
                let reevaluations = plan
                    .as_ref()
                    .ok()
                    .and_then(|p| p.methods[mi].tune.as_ref())
                    .map_or(0, |t| (t.reevaluate_top * t.reevaluate_seeds.len()) as u64);
                tunes.push(TuneRef {
                    method: m.name.clone(),
                    task: task.clone(),
                    method_index: mi,
                    dir: tune_dir(dir, &m.name, task),
                    budget: planned.and_then(|u| u.max_candidates),
                    reevaluations,
                    max_epochs: m.tune.as_ref().map(|t| t.max_epochs),
                    agent: agent_of(m),
                });
            }
            for (ti, t) in manifest.tasks.iter().enumerate() {
                if !m.runs_on(&t.name) {
                    continue;
                }
                finals.push(FinalGroup {
                    method: m.name.clone(),
                    task: t.name.clone(),
                    method_index: mi,
                    stop: t.stop,
                    runs: manifest
                        .final_seeds
                        .iter()
                        .map(|&s| (s, final_dir(dir, &m.name, &t.name, s)))
                        .collect(),
                    max_epochs: manifest.final_max_epochs(mi, ti),
                    agent: agent_of(m),
                });
            }
        }
        Self {
            dir: dir.to_path_buf(),
            kind: "study",
            name: manifest.name.clone(),
            plan_note: plan.err(),
            manifest: Some(manifest),
            tunes,
            finals,
            stop_at_target,
        }
    }

    fn of_tune(dir: &Path, tune: &Path) -> Self {
        let state: Option<TuneState> = read_json(&tune.join(TuneRecorder::STATE)).ok().flatten();
        let config = state.as_ref().map(|s| &s.config);
        let name = config
            .and_then(|c| c.pointer("/tune/name"))
            .and_then(serde_json::Value::as_str)
            .unwrap_or("tune")
            .to_string();
        let built = config.map(|c| {
            serde_json::from_value::<gadrl_study::tune_file::TuneFile>(c.clone())
                .map_err(|e| e.to_string())
                .and_then(|f| f.build().map_err(|e| e.to_string()))
        });
        let (budget, plan_note) = match built {
            Some(Ok(b)) => (b.tuner.max_candidates(), None),
            Some(Err(e)) => (None, Some(e)),
            None => (None, Some("no state.json yet".into())),
        };
        let max_epochs = config
            .and_then(|c| c.pointer("/tune/max_epochs"))
            .and_then(serde_json::Value::as_u64)
            .and_then(|e| u32::try_from(e).ok());
        Self {
            dir: dir.to_path_buf(),
            kind: "tune",
            name: name.clone(),
            manifest: None,
            tunes: vec![TuneRef {
                method: name,
                task: String::new(),
                method_index: 0,
                dir: tune.to_path_buf(),
                budget,
                reevaluations: 0,
                max_epochs,
                agent: String::new(),
            }],
            finals: Vec::new(),
            stop_at_target: false,
            plan_note,
        }
    }
}

/// What makes two methods' runs cost alike per epoch: their agent and its workers.
fn agent_of(m: &gadrl_study::layout::MethodEntry) -> String {
    format!("{}×{}", m.agent_type, m.workers)
}
