//! A study's tune units: the tune (new or resumed), then for a method the choice of what its
//! final runs use — the tune's best, or the best of its top k re-run on fresh seeds.

use std::fs::OpenOptions;
use std::io::{self, Write};
use std::path::Path;

use gadrl_core::{
    read_jsonl, Evaluation, Hyperparams, ObjectiveContext, Outcome, TrainOutcome, TuneError,
    TuneObserver, TuneRecorder, TuneSummary,
};
use serde::{Deserialize, Serialize};

use super::layout::{read_json, write_json, Chosen, Reevaluation, UnitFailure, STUDY_SCHEMA};
use super::plan::{TuneOf, TuneUnit};
use super::run::{executor, io_err, unit_dir, unit_label, Runner, StudyError, StudyObserver};

/// One re-evaluation run, a line of `reevaluations.jsonl` (kept so a resume does not redo it).
#[derive(Debug, Clone, Serialize, Deserialize)]
pub(super) struct ReevaluationRun {
    index: u64,
    seed: u64,
    outcome: Result<TrainOutcome, String>,
}

const REEVALUATIONS: &str = "reevaluations.jsonl";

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

pub(super) fn read_reevaluations(dir: &Path) -> io::Result<Vec<ReevaluationRun>> {
    read_jsonl(&dir.join(REEVALUATIONS))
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
        let dir = unit_dir(plan, unit, out);
        let label = unit_label(plan, unit);
        if dir.join(Chosen::FILE).exists() || dir.join(UnitFailure::FILE).exists() {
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
        let started =
            dir.join(TuneRecorder::STATE).exists() || dir.join(TuneRecorder::EVALUATIONS).exists();
        let (mut recorder, resumed) = if started {
            let (recorder, state, records) = TuneRecorder::resume(&dir)
                .map_err(io_err(format!("reopening {}", dir.display())))?;
            (recorder, Some((state, records)))
        } else {
            let recorder = TuneRecorder::create(&dir)
                .map_err(io_err(format!("creating {}", dir.display())))?;
            (recorder, None)
        };
        built
            .attach_executor(&dir, options.jobs > 1)
            .map_err(|e| StudyError::Input(e.to_string()))?;
        let mut tuner = built.tuner;
        tuner.set_parallel(options.jobs > 1);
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
            let runs = self.reevaluate(unit, dir, &top, seeds)?;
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
        &self,
        unit: &TuneUnit,
        dir: &Path,
        top: &[&Evaluation],
        seeds: &[u64],
    ) -> Result<Vec<ReevaluationRun>, StudyError> {
        let Runner {
            options,
            cancel,
            observer,
            ..
        } = *self;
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
}
