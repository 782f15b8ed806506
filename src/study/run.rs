//! Runs a [`StudyPlan`]: the tunes (each followed by choosing what the final runs use), the
//! sweeps, then every final run in parallel. Every unit's files are its own, so a killed
//! study resumes where it stopped: finished units are kept, a tune continues from its
//! checkpoint, a final run cut short starts again.

use std::fs::OpenOptions;
use std::io::{self, Write};
use std::path::{Path, PathBuf};
use std::sync::Mutex;

use gadrl_core::{
    first_difference, CancelFlag, DirLock, Evaluation, Executor, Hyperparams, ObjectiveContext,
    Outcome, ProgressCsv, RunRecord, TrainError, TrainOutcome, Trainer, TrainerConfig, TuneError,
    TuneObserver, TuneRecorder, TuneSummary,
};
use serde::{Deserialize, Serialize};

use super::layout::{
    final_dir, read_json, sweep_dir, tune_dir, write_json, Chosen, Reevaluation, StudyManifest,
    UnitFailure, STUDY_SCHEMA,
};
use super::plan::{FinalUnit, StudyPlan, TuneUnit};
use crate::run_dir::{train_run, RunError, RunSpec};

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

fn io_err(context: impl Into<String>) -> impl FnOnce(io::Error) -> StudyError {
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

/// One re-evaluation run, a line of `reevaluations.jsonl` (kept so a resume does not redo it).
#[derive(Debug, Clone, Serialize, Deserialize)]
struct ReevaluationRun {
    index: u64,
    seed: u64,
    outcome: Result<TrainOutcome, String>,
}

const REEVALUATIONS: &str = "reevaluations.jsonl";

/// Runs the whole study.
pub fn run_study(
    plan: &StudyPlan,
    options: &StudyOptions,
    cancel: &CancelFlag,
    observer: &dyn StudyObserver,
) -> Result<StudyOutcome, StudyError> {
    let out = &options.out;
    let _lock = open_study(plan, options)?;
    let total = work_total(plan);
    observer.on_start(total, work_done(plan, out));
    for unit in &plan.tunes {
        run_tune(plan, unit, out, options, cancel, observer)?;
    }
    for unit in &plan.sweeps {
        run_tune(plan, unit, out, options, cancel, observer)?;
    }
    run_finals(plan, out, options, cancel, observer)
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

fn unit_dir(plan: &StudyPlan, unit: &TuneUnit, out: &Path) -> PathBuf {
    match (unit.method, unit.sweep) {
        (Some(m), _) => tune_dir(out, &plan.methods[m].name, &plan.tasks[unit.task].name),
        (None, Some(s)) => sweep_dir(out, &plan.manifest.sweeps[s].name),
        (None, None) => out.join("tune"),
    }
}

fn unit_label(plan: &StudyPlan, unit: &TuneUnit) -> String {
    match (unit.method, unit.sweep) {
        (Some(m), _) => format!("{} on {}", plan.methods[m].name, plan.tasks[unit.task].name),
        (_, Some(s)) => format!("sweep {}", plan.manifest.sweeps[s].name),
        _ => "tune".into(),
    }
}

fn reevaluation_items(plan: &StudyPlan, unit: &TuneUnit) -> u64 {
    unit.method
        .and_then(|m| plan.methods[m].tune.as_ref())
        .map_or(0, |t| (t.reevaluate_top * t.reevaluate_seeds.len()) as u64)
}

fn work_total(plan: &StudyPlan) -> u64 {
    let tunes: u64 = plan
        .tunes
        .iter()
        .chain(&plan.sweeps)
        .map(|u| {
            let candidates = u
                .file
                .build()
                .ok()
                .and_then(|b| b.tuner.max_candidates())
                .unwrap_or(0);
            candidates + reevaluation_items(plan, u)
        })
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

/// Passes a tune's progress on to the study's observer.
struct TuneForward<'a> {
    label: &'a str,
    observer: &'a dyn StudyObserver,
}

impl TuneObserver for TuneForward<'_> {
    fn on_evaluation(&mut self, e: &Evaluation, summary: &TuneSummary) {
        self.observer.on_advance(1, None);
        self.observer.on_status(&format!(
            "{}: evaluation {} (#{} fitness {:.4})",
            self.label, summary.cost.evaluations, e.index, e.fitness
        ));
    }
}

/// A tune unit: the tune (new or resumed), then, for a method, the choice of what its final
/// runs use (`chosen.json`, or `failed.json` when nothing can be chosen).
fn run_tune(
    plan: &StudyPlan,
    unit: &TuneUnit,
    out: &Path,
    options: &StudyOptions,
    cancel: &CancelFlag,
    observer: &dyn StudyObserver,
) -> Result<(), StudyError> {
    let dir = unit_dir(plan, unit, out);
    let label = unit_label(plan, unit);
    if dir.join(Chosen::FILE).exists() || dir.join(UnitFailure::FILE).exists() {
        return Ok(());
    }
    let built = unit
        .file
        .build()
        .map_err(|e| StudyError::Input(e.to_string()))?;
    let mut tuner = built.tuner;
    tuner.set_parallel(options.jobs > 1);
    let tune_err = |source| StudyError::Tune {
        unit: label.clone(),
        source,
    };
    let started =
        dir.join(TuneRecorder::STATE).exists() || dir.join(TuneRecorder::EVALUATIONS).exists();
    let (mut recorder, resumed) = if started {
        let (recorder, state, records) =
            TuneRecorder::resume(&dir).map_err(io_err(format!("reopening {}", dir.display())))?;
        (recorder, Some((state, records)))
    } else {
        let recorder =
            TuneRecorder::create(&dir).map_err(io_err(format!("creating {}", dir.display())))?;
        (recorder, None)
    };
    let finished_before = read_json::<gadrl_core::BestRecord>(&dir.join(TuneRecorder::BEST))
        .ok()
        .flatten()
        .is_some_and(|b| b.finished);
    let mut forward = TuneForward {
        label: &label,
        observer,
    };
    let summary = match tuner.run(&mut recorder, resumed, &mut forward, cancel) {
        Ok(s) => s,
        Err(TuneError::Cancelled) => return Err(StudyError::Cancelled),
        Err(e) => return Err(tune_err(e)),
    };
    drop(recorder);
    let Some(method) = unit.method else {
        if !finished_before {
            observer.on_advance(
                0,
                Some(&format!(
                    "{label}: {} values swept",
                    summary.cost.evaluations
                )),
            );
        }
        return Ok(());
    };
    choose(
        plan, unit, method, &dir, &summary, options, cancel, observer,
    )?;
    Ok(())
}

fn read_reevaluations(dir: &Path) -> io::Result<Vec<ReevaluationRun>> {
    let text = match std::fs::read_to_string(dir.join(REEVALUATIONS)) {
        Ok(t) => t,
        Err(e) if e.kind() == io::ErrorKind::NotFound => return Ok(Vec::new()),
        Err(e) => return Err(e),
    };
    Ok(text
        .split_inclusive('\n')
        .filter(|l| l.ends_with('\n'))
        .filter_map(|l| serde_json::from_str(l.trim_end()).ok())
        .collect())
}

/// Chooses the hyperparameters a tuned method's final runs use: the tune's best, or the best
/// of its top k re-run on fresh seeds (the best of many noisy evaluations is biased).
#[allow(clippy::too_many_arguments)]
fn choose(
    plan: &StudyPlan,
    unit: &TuneUnit,
    method: usize,
    dir: &Path,
    summary: &TuneSummary,
    options: &StudyOptions,
    cancel: &CancelFlag,
    observer: &dyn StudyObserver,
) -> Result<(), StudyError> {
    let label = unit_label(plan, unit);
    let Some(best) = &summary.best else {
        let failure = UnitFailure {
            schema: STUDY_SCHEMA,
            reason: "no candidate of the tune got a measured fitness (every evaluation failed)"
                .into(),
        };
        write_json(&dir.join(UnitFailure::FILE), &failure)
            .map_err(io_err("writing failed.json"))?;
        observer.on_advance(
            0,
            Some(&format!("{label}: tune failed ({})", failure.reason)),
        );
        return Ok(());
    };
    let settings = plan.methods[method]
        .tune
        .as_ref()
        .expect("a tune unit's method is tuned");
    let mut chosen = Chosen {
        schema: STUDY_SCHEMA,
        index: best.index,
        hyperparams: best.hyperparams.clone(),
        tune_fitness: best.fitness,
        reevaluated: Vec::new(),
    };
    if settings.reevaluate_top > 0 {
        let records =
            TuneRecorder::read_evaluations(dir).map_err(io_err("reading evaluations.jsonl"))?;
        let mut top: Vec<&Evaluation> = records
            .iter()
            .filter(|e| e.cached_of.is_none() && e.has_measured_fitness())
            .collect();
        top.sort_by(|a, b| b.fitness.total_cmp(&a.fitness).then(a.index.cmp(&b.index)));
        top.truncate(settings.reevaluate_top);
        let seeds = &settings.reevaluate_seeds;
        let runs = reevaluate(unit, dir, &top, seeds, options, cancel, observer)?;
        let fitness = unit.file.tune.fitness.as_ref();
        for e in &top {
            let outcomes: Vec<&Result<TrainOutcome, String>> = seeds
                .iter()
                .filter_map(|s| runs.iter().find(|r| r.index == e.index && r.seed == *s))
                .map(|r| &r.outcome)
                .collect();
            let ok: Vec<TrainOutcome> = outcomes
                .iter()
                .filter_map(|o| o.as_ref().ok().cloned())
                .collect();
            let score = if ok.len() == seeds.len() {
                fitness.score(&ok)
            } else {
                f64::NEG_INFINITY
            };
            chosen.reevaluated.push(Reevaluation {
                index: e.index,
                hyperparams: e.hyperparams.clone(),
                tune_fitness: e.fitness,
                seeds: seeds.clone(),
                epochs_to_target: ok.iter().map(|o| o.epochs_to_target).collect(),
                fitness: score,
            });
        }
        // The best re-evaluated fitness; ties go to the better tune fitness (listed first).
        if let Some(pick) = chosen
            .reevaluated
            .iter()
            .filter(|r| r.fitness.is_finite())
            .min_by(|a, b| b.fitness.total_cmp(&a.fitness))
        {
            chosen.index = pick.index;
            chosen.hyperparams = pick.hyperparams.clone();
            chosen.tune_fitness = pick.tune_fitness;
        }
    }
    write_json(&dir.join(Chosen::FILE), &chosen).map_err(io_err("writing chosen.json"))?;
    observer.on_advance(
        0,
        Some(&format!(
            "{label}: tuned, {} evaluations, chose #{} (tune fitness {:.4})",
            summary.cost.evaluations, chosen.index, chosen.tune_fitness
        )),
    );
    Ok(())
}

/// Runs the top candidates on the fresh seeds (each run appended to `reevaluations.jsonl` as
/// it finishes; those already there are not run again).
fn reevaluate(
    unit: &TuneUnit,
    dir: &Path,
    top: &[&Evaluation],
    seeds: &[u64],
    options: &StudyOptions,
    cancel: &CancelFlag,
    observer: &dyn StudyObserver,
) -> Result<Vec<ReevaluationRun>, StudyError> {
    let mut runs = read_reevaluations(dir).map_err(io_err("reading reevaluations.jsonl"))?;
    let jobs: Vec<(u64, Hyperparams, u64)> = top
        .iter()
        .flat_map(|e| {
            seeds
                .iter()
                .map(move |&s| (e.index, e.hyperparams.clone(), s))
        })
        .filter(|(i, _, s)| !runs.iter().any(|r| r.index == *i && r.seed == *s))
        .collect();
    if jobs.is_empty() {
        return Ok(runs);
    }
    let t = &unit.file.tune;
    let objective = unit
        .file
        .objective
        .build(&ObjectiveContext {
            max_epochs: t.max_epochs,
            stop: t.stop,
            run_to_cap: t.fitness.needs_full_curve(),
        })
        .map_err(|e| StudyError::Input(format!("invalid config: {e}")))?;
    let mut log = OpenOptions::new()
        .create(true)
        .append(true)
        .open(dir.join(REEVALUATIONS))
        .map_err(io_err("opening reevaluations.jsonl"))?;
    let executor = executor(options);
    let mut failure = None;
    executor.run(
        &jobs,
        |(_, hp, seed)| {
            (!cancel.is_cancelled()).then(|| match objective.evaluate(hp, *seed, None) {
                Ok(Outcome::Train(o)) => Ok(o),
                Ok(Outcome::Value(_)) => Err("the objective gave no training run".to_string()),
                Err(e) => Err(e.0),
            })
        },
        |k, result| {
            let outcome = match result {
                Ok(None) => return,
                Ok(Some(o)) => o,
                Err(panic) => Err(panic),
            };
            let run = ReevaluationRun {
                index: jobs[k].0,
                seed: jobs[k].2,
                outcome,
            };
            let line = serde_json::to_string(&run)
                .map_err(io::Error::other)
                .and_then(|l| writeln!(log, "{l}").and_then(|()| log.flush()));
            if let Err(e) = line {
                failure.get_or_insert(e);
            }
            observer.on_advance(1, None);
            runs.push(run);
        },
    );
    if let Some(e) = failure {
        return Err(io_err("appending to reevaluations.jsonl")(e));
    }
    if cancel.is_cancelled() {
        return Err(StudyError::Cancelled);
    }
    Ok(runs)
}

fn executor(options: &StudyOptions) -> Executor {
    if options.jobs > 1 {
        Executor::parallel()
    } else {
        Executor::sequential()
    }
}

fn final_path(plan: &StudyPlan, out: &Path, f: &FinalUnit) -> PathBuf {
    final_dir(
        out,
        &plan.methods[f.method].name,
        &plan.tasks[f.task].name,
        f.seed,
    )
}

fn final_finished(dir: &Path) -> bool {
    dir.join(RunRecord::FILE).exists() || dir.join(UnitFailure::FILE).exists()
}

/// The hyperparameters a final run of `f` uses, or why it cannot run.
fn final_hyperparams(plan: &StudyPlan, out: &Path, f: &FinalUnit) -> Result<Hyperparams, String> {
    let method = &plan.methods[f.method];
    let Some(tune) = &method.tune else {
        return Ok(Hyperparams::new());
    };
    let task = tune.tune_on.unwrap_or(f.task);
    let dir = tune_dir(out, &method.name, &plan.tasks[task].name);
    if let Some(failure) =
        read_json::<UnitFailure>(&dir.join(UnitFailure::FILE)).map_err(|e| e.to_string())?
    {
        return Err(format!("its tune failed: {}", failure.reason));
    }
    match read_json::<Chosen>(&dir.join(Chosen::FILE)).map_err(|e| e.to_string())? {
        Some(chosen) => Ok(chosen.hyperparams),
        None => Err(format!("{} holds no chosen hyperparameters", dir.display())),
    }
}

/// How a final run ended.
enum FinalEnd {
    /// Finished: its run.json.
    Done(Box<RunRecord>),
    /// Failed, with the reason.
    Failed(String),
    /// Stopped by the cancellation flag between epochs; redone on resume.
    Cancelled,
}

/// One final run into its directory.
fn final_run(
    plan: &StudyPlan,
    out: &Path,
    f: &FinalUnit,
    hp: &Hyperparams,
    observer: &dyn StudyObserver,
    cancel: &CancelFlag,
) -> FinalEnd {
    match try_final_run(plan, out, f, hp, observer, cancel) {
        Ok(record) => FinalEnd::Done(Box::new(record)),
        Err(RunError::Train(TrainError::Cancelled)) => FinalEnd::Cancelled,
        Err(e) => FinalEnd::Failed(e.to_string()),
    }
}

fn try_final_run(
    plan: &StudyPlan,
    out: &Path,
    f: &FinalUnit,
    hp: &Hyperparams,
    observer: &dyn StudyObserver,
    cancel: &CancelFlag,
) -> Result<RunRecord, RunError> {
    let setup = RunError::Setup;
    let method = &plan.methods[f.method];
    let task = &plan.tasks[f.task];
    let dir = final_path(plan, out, f);
    std::fs::create_dir_all(&dir).map_err(|e| setup(format!("creating {}: {e}", dir.display())))?;
    let _lock = DirLock::acquire(&dir).map_err(|e| setup(e.to_string()))?;
    // A run a kill cut short starts again.
    let _ = std::fs::remove_file(dir.join(ProgressCsv::FILE));
    let env = super::plan::task_with(task.env.as_ref(), &method.task_set)
        .map_err(|e| setup(e.to_string()))?;
    let agent = hp
        .apply(&method.agent)
        .map_err(|e| setup(format!("the chosen hyperparameters: {e}")))?;
    let trainer = Trainer::new(TrainerConfig {
        stop: task.stop,
        ..plan.trainer.clone()
    })
    .cancelled_by(cancel.clone());
    let spec = RunSpec {
        task: env.as_ref(),
        agent: agent.as_ref(),
        trainer: &trainer,
        seed: f.seed,
        hyperparams: hp,
        task_set: &method.task_set,
        save_agent: false,
    };
    let label = format!("{} on {} seed {}", method.name, task.name, f.seed);
    let max = plan.trainer.max_epochs;
    let (record, _) = train_run(&dir, &spec, &mut |r| {
        observer.on_status(&format!(
            "{label}: epoch {}/{max}, success {:.2}",
            r.epoch, r.test_success_rate
        ));
    })?;
    Ok(record)
}

/// Every final run not yet finished, in parallel; a failed one gets `failed.json`.
fn run_finals(
    plan: &StudyPlan,
    out: &Path,
    options: &StudyOptions,
    cancel: &CancelFlag,
    observer: &dyn StudyObserver,
) -> Result<StudyOutcome, StudyError> {
    let pending: Vec<FinalUnit> = plan
        .finals
        .iter()
        .copied()
        .filter(|f| !final_finished(&final_path(plan, out, f)))
        .collect();
    let io_failure = Mutex::new(None);
    executor(options).run(
        &pending,
        |f| {
            if cancel.is_cancelled() {
                return None;
            }
            Some(match final_hyperparams(plan, out, f) {
                Ok(hp) => final_run(plan, out, f, &hp, observer, cancel),
                Err(reason) => FinalEnd::Failed(reason),
            })
        },
        |k, result| {
            let f = &pending[k];
            let dir = final_path(plan, out, f);
            let label = format!(
                "{} on {} seed {}",
                plan.methods[f.method].name, plan.tasks[f.task].name, f.seed
            );
            let line = match result {
                Ok(None) | Ok(Some(FinalEnd::Cancelled)) => return,
                Ok(Some(FinalEnd::Done(run))) => match run.outcome.epochs_to_target {
                    Some(e) => format!("{label}: target at epoch {e}"),
                    None => format!(
                        "{label}: target not reached in {} epochs",
                        run.outcome.epochs_run
                    ),
                },
                Ok(Some(FinalEnd::Failed(reason))) | Err(reason) => {
                    let failure = UnitFailure {
                        schema: STUDY_SCHEMA,
                        reason: reason.clone(),
                    };
                    let written = std::fs::create_dir_all(&dir)
                        .and_then(|()| write_json(&dir.join(UnitFailure::FILE), &failure));
                    if let Err(e) = written {
                        if let Ok(mut slot) = io_failure.lock() {
                            slot.get_or_insert(e);
                        }
                    }
                    format!("{label}: failed ({reason})")
                }
            };
            observer.on_advance(1, Some(&line));
        },
    );
    if let Some(e) = io_failure.into_inner().ok().flatten() {
        return Err(io_err("writing failed.json")(e));
    }
    if cancel.is_cancelled() {
        return Err(StudyError::Cancelled);
    }
    let mut outcome = StudyOutcome::default();
    for f in &plan.finals {
        let dir = final_path(plan, out, f);
        if dir.join(RunRecord::FILE).exists() {
            outcome.finals_ok += 1;
        } else if dir.join(UnitFailure::FILE).exists() {
            outcome.finals_failed += 1;
        }
    }
    Ok(outcome)
}
