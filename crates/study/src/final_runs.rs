//! A study's final runs: every (method, task, seed) not yet finished, in parallel, each into
//! its own directory; one its hyperparameters failed (divergence) gets `failed.json`; a
//! cancelled one — or one the machine stopped (a full disk, a lock the filesystem refused or
//! lost, the physics backend failing, a panic), which says nothing of the method — starts
//! again on resume.

use gadrl_core::{
    DirLock, FailureCause, Hyperparams, RunRecord, TrainError, Trainer, TrainerConfig,
};

use crate::layout::{
    final_finished, final_state, read_json, write_json, Chosen, FinalUnit, TuneOf, UnitFailure,
    UnitState, STUDY_SCHEMA,
};
use crate::plan::task_with;
use crate::run_dir::{train_run, RunError, RunSpec};
use crate::runner::{io_err, Runner, StudyError, StudyOutcome};

/// What of the final runs' ends stops the study once all have ended: the first of each.
#[derive(Default)]
struct FinalsTally {
    /// A `failed.json` that could not be written.
    io_failure: Option<std::io::Error>,
    /// A run the machine stopped (redone on resume).
    lost: Option<String>,
}

/// How a final run ended.
enum FinalEnd {
    /// Finished: its run.json.
    Done(Box<RunRecord>),
    /// Failed, with the reason.
    Failed(String),
    /// Stopped by the cancellation flag between epochs; redone on resume.
    Cancelled,
    /// Stopped by an I/O error (its files, not its training): no `failed.json`, redone on
    /// resume.
    Lost(String),
}

impl Runner<'_> {
    /// The hyperparameters a final run of `f` uses, or how it ends without running: failed
    /// (its tune failed) or lost (its tune's files could not be read: redone on resume).
    fn final_hyperparams(&self, f: &FinalUnit) -> Result<Hyperparams, FinalEnd> {
        let Runner { plan, out, .. } = *self;
        let method = &plan.methods[f.method];
        if method.tune.is_none() {
            return Ok(Hyperparams::new());
        }
        // The tune_on task's tune, or the task's own (tuned on each task, or separately).
        let task = plan.manifest.tune_task(f.method, f.task).ok_or_else(|| {
            FinalEnd::Failed("the manifest names no task its tune ran on".to_string())
        })?;
        let dir = plan.manifest.unit_dir(out, TuneOf::Method(f.method), task);
        let lost = |e: std::io::Error| FinalEnd::Lost(e.to_string());
        if let Some(failure) =
            read_json::<UnitFailure>(&dir.join(UnitFailure::FILE)).map_err(lost)?
        {
            return Err(FinalEnd::Failed(format!(
                "its tune failed: {}",
                failure.reason
            )));
        }
        match read_json::<Chosen>(&dir.join(Chosen::FILE)).map_err(lost)? {
            Some(chosen) => Ok(chosen.hyperparams),
            // The tune unit ran before the final runs: its choice missing is its files' fault.
            None => Err(FinalEnd::Lost(format!(
                "{} holds no chosen hyperparameters",
                dir.display()
            ))),
        }
    }

    /// One final run into its directory.
    fn final_run(&self, f: &FinalUnit, hp: &Hyperparams) -> FinalEnd {
        match self.try_final_run(f, hp) {
            Ok(record) => FinalEnd::Done(Box::new(record)),
            Err(RunError::Train(TrainError::Cancelled)) => FinalEnd::Cancelled,
            Err(e @ RunError::Io { .. }) => FinalEnd::Lost(e.to_string()),
            // The machine's failure (the backend, I/O inside training) is no result of these
            // hyperparameters: no failed.json, and a resume runs it again.
            Err(RunError::Train(e)) if e.cause() == FailureCause::Machine => {
                FinalEnd::Lost(format!("training failed on this machine: {e}"))
            }
            Err(e) => FinalEnd::Failed(e.to_string()),
        }
    }

    fn try_final_run(&self, f: &FinalUnit, hp: &Hyperparams) -> Result<RunRecord, RunError> {
        let Runner {
            plan,
            out,
            observer,
            cancel,
            ..
        } = *self;
        let setup = RunError::Setup;
        let method = &plan.methods[f.method];
        let task = &plan.tasks[f.task];
        let dir = plan.manifest.final_path(out, f);
        std::fs::create_dir_all(&dir).map_err(|source| RunError::Io {
            context: format!("creating {}", dir.display()),
            source,
        })?;
        let lock = DirLock::acquire(&dir).map_err(|source| RunError::Io {
            context: format!("locking {}", dir.display()),
            source,
        })?;
        // A run a kill cut short starts again: train_run truncates its progress.csv.
        let env =
            task_with(task.env.as_ref(), &method.task_set).map_err(|e| setup(e.to_string()))?;
        let agent = hp
            .apply(&method.agents[f.task])
            .map_err(|e| setup(format!("the chosen hyperparameters: {e}")))?;
        let max = plan.manifest.final_max_epochs(f.method, f.task);
        let trainer = Trainer::new(TrainerConfig {
            stop: task.stop,
            max_epochs: max,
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
        let (record, _) = train_run(&dir, &lock, &spec, &mut |r| {
            observer.on_status(&format!(
                "{label}: epoch {}/{max}, success {:.2}",
                r.epoch, r.test_success_rate
            ));
        })?;
        Ok(record)
    }

    /// Every final run not yet finished, in parallel; a failed one gets `failed.json`.
    pub(super) fn run_finals(&self) -> Result<StudyOutcome, StudyError> {
        let Runner {
            plan, out, cancel, ..
        } = *self;
        let pending: Vec<FinalUnit> = plan
            .finals
            .iter()
            .copied()
            .filter(|f| !final_finished(&plan.manifest.final_path(out, f)))
            .collect();
        let mut tally = FinalsTally::default();
        self.executor().run(
            &pending,
            |f| {
                if cancel.is_cancelled() {
                    return None;
                }
                Some(match self.final_hyperparams(f) {
                    Ok(hp) => self.final_run(f, &hp),
                    Err(end) => end,
                })
            },
            |k, result| self.final_ended(&pending[k], result, &mut tally),
        );
        if let Some(e) = tally.io_failure {
            return Err(io_err("writing failed.json")(e));
        }
        if cancel.is_cancelled() {
            return Err(StudyError::Cancelled);
        }
        if let Some(reason) = tally.lost {
            return Err(StudyError::Unfinished(reason));
        }
        Ok(self.finals_outcome())
    }

    /// Reports how final run `f` ended (`result`: `None` if it never started, `Err` if it
    /// panicked), writing `failed.json` for a failed one; what stops the study goes to `tally`.
    fn final_ended(
        &self,
        f: &FinalUnit,
        result: Result<Option<FinalEnd>, String>,
        tally: &mut FinalsTally,
    ) {
        let Runner { plan, observer, .. } = *self;
        let label = format!(
            "{} on {} seed {}",
            plan.methods[f.method].name, plan.tasks[f.task].name, f.seed
        );
        let line = match result {
            Ok(None) | Ok(Some(FinalEnd::Cancelled)) => return,
            Ok(Some(FinalEnd::Lost(reason))) | Err(reason) => {
                let line = format!("{label}: not finished ({reason}); resume to run it");
                tally.lost.get_or_insert(format!("{label}: {reason}"));
                observer.on_status(&line);
                return;
            }
            Ok(Some(FinalEnd::Done(run))) => match run.outcome.epochs_to_target {
                Some(e) => format!("{label}: target at epoch {e}"),
                None => format!(
                    "{label}: target not reached in {} epochs",
                    run.outcome.epochs_run
                ),
            },
            Ok(Some(FinalEnd::Failed(reason))) => {
                if let Err(e) = self.write_final_failure(f, &reason) {
                    tally.io_failure.get_or_insert(e);
                }
                format!("{label}: failed ({reason})")
            }
        };
        observer.on_advance(1, Some(&line));
    }

    /// Final run `f`'s `failed.json`, with why it failed.
    fn write_final_failure(&self, f: &FinalUnit, reason: &str) -> std::io::Result<()> {
        let dir = self.plan.manifest.final_path(self.out, f);
        let failure = UnitFailure {
            schema: STUDY_SCHEMA,
            reason: reason.to_string(),
        };
        std::fs::create_dir_all(&dir)
            .and_then(|()| write_json(&dir.join(UnitFailure::FILE), &failure))
    }

    /// The final runs finished and failed, as their directories say.
    fn finals_outcome(&self) -> StudyOutcome {
        let Runner { plan, out, .. } = *self;
        let mut outcome = StudyOutcome::default();
        for f in &plan.finals {
            match final_state(&plan.manifest.final_path(out, f)) {
                UnitState::Done => outcome.finals_ok += 1,
                UnitState::Failed => outcome.finals_failed += 1,
                UnitState::Pending => {}
            }
        }
        outcome
    }
}
