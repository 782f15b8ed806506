//! One training run into its directory: `progress.csv` line by line, then the agent (if
//! asked) and `run.json` last — what `gadrl train` and every final run of `gadrl run` write.

use std::io;
use std::path::Path;
use std::time::Instant;

use gadrl_core::{
    AgentConfig, CancelFlag, DirLock, EnvConfig, EpochRecord, Host, Hyperparams, ProgressCsv,
    RunConfig, RunOutcome, RunRecord, TrainError, Trainer, TrainerRecord, RUN_SCHEMA,
};

/// What one run trains.
pub struct RunSpec<'a> {
    /// The task.
    pub task: &'a dyn EnvConfig,
    /// The agent, hyperparameters applied.
    pub agent: &'a dyn AgentConfig,
    /// The train → test loop's settings.
    pub trainer: &'a Trainer,
    /// The run's seed.
    pub seed: u64,
    /// Agent fields set on top of the agent type's defaults (recorded).
    pub hyperparams: &'a Hyperparams,
    /// Task fields set on top of the task type's defaults (recorded).
    pub task_set: &'a Hyperparams,
    /// Save the trained agent as `agent.json`.
    pub save_agent: bool,
}

/// Why a run produced no `run.json`.
#[derive(Debug, thiserror::Error)]
pub enum RunError {
    /// Writing a result file failed.
    #[error("{context}: {source}")]
    Io {
        /// What was being written.
        context: String,
        /// The I/O error.
        source: io::Error,
    },
    /// Training failed (divergence, an env error).
    #[error("training failed: {0}")]
    Train(#[from] TrainError),
    /// A config could not be recorded.
    #[error("recording the config: {0}")]
    Record(#[from] serde_json::Error),
    /// The run could not be set up (its directory, its configs).
    #[error("{0}")]
    Setup(String),
}

/// The saved agent's file name.
pub const AGENT_FILE: &str = "agent.json";

/// Trains `spec` into `dir` (which must exist and be locked by the caller with `lock`: a
/// lost lock stops the writes, and the run ends with its error). `on_epoch` sees each record
/// after its line is written. A failure to save the agent is reported in the
/// second value, not as an error: the run's results stand.
pub fn train_run(
    dir: &Path,
    lock: &DirLock,
    spec: &RunSpec,
    on_epoch: &mut dyn FnMut(&EpochRecord),
) -> Result<(RunRecord, Option<String>), RunError> {
    let start = Instant::now();
    let names = spec
        .agent
        .diagnostic_names()
        .into_iter()
        .map(String::from)
        .collect();
    let io = |context: &str| {
        let context = context.to_string();
        move |source| RunError::Io { context, source }
    };
    let mut csv = ProgressCsv::create(&dir.join(ProgressCsv::FILE), names)
        .map_err(io("creating progress.csv"))?;
    let mut csv_error = None;
    // A failed write (a lost lock among them) stops this run before its next epoch (and
    // nothing more is written); the caller's own cancellation still stops it too.
    let stop = spec
        .trainer
        .cancel
        .as_ref()
        .map_or_else(CancelFlag::new, CancelFlag::child);
    let trainer = spec.trainer.clone().cancelled_by(stop.clone());
    let mut each_epoch = |r: &EpochRecord| {
        if csv_error.is_none() {
            if let Err(e) = lock.check_held().and_then(|()| csv.append(r)) {
                csv_error = Some(e);
                stop.cancel();
            }
        }
        on_epoch(r);
    };
    let result = trainer.run_keeping_agent(spec.task, spec.agent, spec.seed, None, &mut each_epoch);
    if let Some(e) = csv_error {
        return Err(io("writing progress.csv")(e));
    }
    let (outcome, learner) = result?;
    let saved = spec.save_agent.then(|| {
        lock.check_held().map_err(|e| e.to_string()).and_then(|()| {
            learner
                .save(&dir.join(AGENT_FILE))
                .map_err(|e| e.to_string())
        })
    });
    let config = &spec.trainer.config;
    let record = RunRecord {
        schema: RUN_SCHEMA,
        gadrl_version: gadrl_core::VERSION.into(),
        git_revision: option_env!("GADRL_GIT_REVISION").map(String::from),
        seed: spec.seed,
        config: RunConfig {
            task: serde_json::to_value(spec.task)?,
            agent: serde_json::to_value(spec.agent)?,
            trainer: TrainerRecord {
                max_epochs: config.max_epochs,
                stop: config.stop,
                run_to_cap: config.run_to_cap,
                n_test_episodes: config.n_test_episodes,
                workers: spec.agent.workers(),
            },
        },
        hyperparams: spec.hyperparams.clone(),
        task_set: spec.task_set.clone(),
        host: Host::current(),
        outcome: RunOutcome::of(&outcome, start.elapsed().as_secs_f64()),
        agent_file: matches!(saved, Some(Ok(()))).then(|| AGENT_FILE.into()),
    };
    lock.check_held()
        .and_then(|()| record.write(dir))
        .map_err(io("writing run.json"))?;
    Ok((record, saved.and_then(Result::err)))
}
