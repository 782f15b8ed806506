//! A study's tune units: the tune (new or resumed), then for a method the choice of what its
//! final runs use — the tune's best, or the best of its top k re-run on fresh seeds.

use std::path::Path;

use gadrl_core::{
    Evaluation, FailureCause, Fitness, Hyperparams, Objective, ObjectiveContext, Outcome, Scored,
    TrainOutcome, TuneError, TuneObserver, TuneRecorder, TuneSummary,
};

use crate::layout::{
    read_reevaluations, tune_search_finished, tune_state, write_json, Chosen, Reevaluation,
    ReevaluationRun, TuneOf, UnitFailure, UnitState, STUDY_SCHEMA,
};
use crate::plan::{StudyPlan, TuneUnit};
use crate::runner::{io_err, Runner, StudyError, StudyObserver};

/// How a tune unit is named in progress lines.
fn unit_label(plan: &StudyPlan, unit: &TuneUnit) -> String {
    match unit.of {
        TuneOf::Method(m) => format!("{} on {}", plan.methods[m].name, plan.tasks[unit.task].name),
        TuneOf::Sweep(s) => format!("sweep {}", plan.manifest.sweeps[s].name),
    }
}

/// Passes a tune's progress on to the study's observer.
struct TuneForward<'a> {
    label: &'a str,
    observer: &'a dyn StudyObserver,
}

impl TuneObserver for TuneForward<'_> {
    fn on_status(&mut self, status: &str) {
        self.observer
            .on_status(&format!("{}: {status}", self.label));
    }

    fn on_evaluation(&mut self, e: &Evaluation, summary: &TuneSummary) {
        self.observer.on_advance(1, None);
        self.observer.on_status(&format!(
            "{}: evaluation {} (#{} fitness {:.4})",
            self.label, summary.cost.evaluations, e.index, e.fitness
        ));
    }
}

impl Runner<'_> {
    /// A tune unit: the tune (new or resumed), then, for a method, the choice of what its final
    /// runs use (`chosen.json`, or `failed.json` when nothing can be chosen).
    pub(super) fn run_tune(&self, unit: &TuneUnit) -> Result<(), StudyError> {
        let Runner {
            plan,
            out,
            options,
            cancel,
            observer,
            ..
        } = *self;
        let dir = plan.manifest.unit_dir(out, unit.of, unit.task);
        let label = unit_label(plan, unit);
        if tune_state(&dir) != UnitState::Pending {
            return Ok(());
        }
        let mut built = unit
            .file
            .build()
            .map_err(|e| StudyError::Input(e.to_string()))?;
        let tune_err = |source| StudyError::Tune {
            unit: label.clone(),
            source,
        };
        // A unit's tune continues from whatever its directory holds.
        let (mut recorder, resumed) =
            TuneRecorder::open(&dir, true).map_err(io_err(format!("opening {}", dir.display())))?;
        built
            .attach_executor(&dir, options.jobs > 1, cancel)
            .map_err(|e| StudyError::Input(e.to_string()))?;
        let mut tuner = built.tuner;
        tuner.set_parallel(options.jobs > 1);
        let finished_before = tune_search_finished(&dir);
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
        let TuneOf::Method(method) = unit.of else {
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
        self.choose(unit, method, &dir, &summary)?;
        Ok(())
    }

    /// Chooses the hyperparameters a tuned method's final runs use: the tune's best, or the best
    /// of its top k re-run on fresh seeds (the best of many noisy evaluations is biased).
    fn choose(
        &self,
        unit: &TuneUnit,
        method: usize,
        dir: &Path,
        summary: &TuneSummary,
    ) -> Result<(), StudyError> {
        let Runner { plan, observer, .. } = *self;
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
        let mut reevaluated = Vec::new();
        if settings.reevaluate_top > 0 {
            let records =
                TuneRecorder::read_evaluations(dir).map_err(io_err("reading evaluations.jsonl"))?;
            let top = top_candidates(&records, settings.reevaluate_top);
            let seeds = &settings.reevaluate_seeds;
            let runs = self.reevaluate(unit, dir, &top, seeds)?;
            reevaluated = score(&top, seeds, &runs, unit.file.tune.fitness.as_ref());
        }
        let chosen = pick(best, reevaluated);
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
        &self,
        unit: &TuneUnit,
        dir: &Path,
        top: &[&Evaluation],
        seeds: &[u64],
    ) -> Result<Vec<ReevaluationRun>, StudyError> {
        let Runner {
            cancel, observer, ..
        } = *self;
        let runs = read_reevaluations(dir).map_err(io_err("reading reevaluations.jsonl"))?;
        let jobs = pending_reevaluations(top, seeds, &runs);
        if jobs.is_empty() {
            return Ok(runs);
        }
        let objective = reevaluation_objective(unit)?;
        let mut log = ReevaluationLog {
            file: gadrl_core::open_jsonl_append(&dir.join(ReevaluationRun::FILE))
                .map_err(io_err("opening reevaluations.jsonl"))?,
            runs,
            observer,
            failure: None,
            lost: None,
        };
        self.executor().run(
            &jobs,
            |(_, hp, seed)| {
                (!cancel.is_cancelled()).then(|| reevaluation_run(objective.as_ref(), hp, *seed))
            },
            |k, result| log.ended(&jobs[k], result),
        );
        if let Some(e) = log.failure {
            return Err(io_err("appending to reevaluations.jsonl")(e));
        }
        if cancel.is_cancelled() {
            return Err(StudyError::Cancelled);
        }
        if let Some(reason) = log.lost {
            return Err(StudyError::Unfinished(reason));
        }
        Ok(log.runs)
    }
}

/// A re-evaluation to run: the candidate's index, its hyperparameters and the seed.
type ReevaluationJob = (u64, Hyperparams, u64);

/// How a re-evaluation run ended: `Ok` with its outcome (`Err`: the candidate failed), or
/// `Err` where the machine failed it (no result of the candidate).
type ReevaluationEnd = Result<Result<TrainOutcome, String>, String>;

/// Each of `top` on each of `seeds`, but those `runs` already holds.
fn pending_reevaluations(
    top: &[&Evaluation],
    seeds: &[u64],
    runs: &[ReevaluationRun],
) -> Vec<ReevaluationJob> {
    top.iter()
        .flat_map(|e| {
            seeds
                .iter()
                .map(move |&s| (e.index, e.hyperparams.clone(), s))
        })
        .filter(|(i, _, s)| !runs.iter().any(|r| r.index == *i && r.seed == *s))
        .collect()
}

/// The objective of `unit`'s tune, as its evaluations ran it.
fn reevaluation_objective(unit: &TuneUnit) -> Result<Box<dyn Objective>, StudyError> {
    let t = &unit.file.tune;
    unit.file
        .objective
        .build(&ObjectiveContext {
            max_epochs: t.max_epochs,
            stop: t.stop,
            run_to_cap: t.fitness.needs_full_curve(),
        })
        .map_err(|e| StudyError::Input(format!("invalid config: {e}")))
}

/// One re-evaluation run of `hp` on `seed`.
fn reevaluation_run(objective: &dyn Objective, hp: &Hyperparams, seed: u64) -> ReevaluationEnd {
    match objective.evaluate(hp, seed, None) {
        Ok(Outcome::Train(o)) => Ok(Ok(o)),
        Ok(Outcome::Value(_)) => Ok(Err("the objective gave no training run".to_string())),
        Err(e) if e.cause == FailureCause::Machine => Err(e.reason),
        Err(e) => Ok(Err(e.reason)),
    }
}

/// `reevaluations.jsonl` as the runs end, and what stops the study once all have ended.
struct ReevaluationLog<'a> {
    file: std::fs::File,
    /// The runs recorded, those there before first.
    runs: Vec<ReevaluationRun>,
    observer: &'a dyn StudyObserver,
    /// The first append that failed.
    failure: Option<std::io::Error>,
    /// The first run the machine failed (the backend, I/O, a panic): it is no result, so it
    /// is not recorded, and the study stops unfinished so that a resume runs it again.
    lost: Option<String>,
}

impl ReevaluationLog<'_> {
    /// Records how `job` ended (`result`: `None` if it never started, `Err` if it panicked).
    fn ended(&mut self, job: &ReevaluationJob, result: Result<Option<ReevaluationEnd>, String>) {
        let (index, _, seed) = *job;
        let outcome = match result {
            Ok(None) => return,
            Ok(Some(Ok(o))) => o,
            Ok(Some(Err(reason))) | Err(reason) => {
                self.lost.get_or_insert(format!(
                    "re-evaluation of candidate #{index} on seed {seed}: {reason}"
                ));
                return;
            }
        };
        let run = ReevaluationRun {
            index,
            seed,
            outcome,
        };
        if let Err(e) = gadrl_core::append_jsonl(&mut self.file, &run) {
            self.failure.get_or_insert(e);
        }
        self.observer.on_advance(1, None);
        self.runs.push(run);
    }
}

/// The tune's `k` best candidates by measured fitness, best first (ties: the earlier asked);
/// cache hits, pruned and failed evaluations are left out.
fn top_candidates(records: &[Evaluation], k: usize) -> Vec<&Evaluation> {
    let mut top: Vec<&Evaluation> = records
        .iter()
        .filter(|e| e.cached_of.is_none() && e.has_measured_fitness())
        .collect();
    top.sort_by(|a, b| b.fitness.total_cmp(&a.fitness).then(a.index.cmp(&b.index)));
    top.truncate(k);
    top
}

/// Scores each of `top` by `fitness` over its re-evaluation `runs` on `seeds`, in `top`'s
/// order; a candidate with a run missing or failed scores −∞.
fn score(
    top: &[&Evaluation],
    seeds: &[u64],
    runs: &[ReevaluationRun],
    fitness: &dyn Fitness,
) -> Vec<Reevaluation> {
    top.iter()
        .map(|e| {
            let ok: Vec<TrainOutcome> = seeds
                .iter()
                .filter_map(|s| runs.iter().find(|r| r.index == e.index && r.seed == *s))
                .filter_map(|r| r.outcome.as_ref().ok().cloned())
                .collect();
            let fitness = if ok.len() == seeds.len() {
                fitness.score(&ok)
            } else {
                f64::NEG_INFINITY
            };
            Reevaluation {
                index: e.index,
                hyperparams: e.hyperparams.clone(),
                tune_fitness: e.fitness,
                seeds: seeds.to_vec(),
                epochs_to_target: ok.iter().map(|o| o.epochs_to_target).collect(),
                fitness,
            }
        })
        .collect()
}

/// What the final runs use: the best re-evaluated fitness (ties go to the better tune fitness,
/// listed first), or the tune's best when no re-evaluation has a finite fitness.
fn pick(best: &Scored, reevaluated: Vec<Reevaluation>) -> Chosen {
    let pick = reevaluated
        .iter()
        .filter(|r| r.fitness.is_finite())
        .min_by(|a, b| b.fitness.total_cmp(&a.fitness));
    let (index, hyperparams, tune_fitness) = match pick {
        Some(r) => (r.index, r.hyperparams.clone(), r.tune_fitness),
        None => (best.index, best.hyperparams.clone(), best.fitness),
    };
    Chosen {
        schema: STUDY_SCHEMA,
        index,
        hyperparams,
        tune_fitness,
        reevaluated,
    }
}
