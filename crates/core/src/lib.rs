//! gadrl-core: the traits and framework-free pieces every other gadrl crate builds on.
//!
//! The concepts:
//! - [`Env`] / [`EnvSpec`] / [`Obs`] / [`Step`]: goal-conditioned episodic environments, built
//!   from an [`EnvConfig`] plugin; [`VecEnv`] steps several together and a [`Rollout`]
//!   steps them into packed, reused buffers (the acting loop every agent shares); an
//!   [`EpisodeLog`] notes the training episodes' ends for the trailing success rate
//!   ([`TrailingSuccess`], Stable-Baselines3's `rollout/success_rate`).
//! - [`Agent`] / [`AgentConfig`] / [`EpochPlan`]: learners that run one epoch of their own kind
//!   of learning at a time.
//! - [`Hyperparams`]: dotted key paths with values, applied to any serialisable config.
//! - [`Trainer`]: the one train → test loop for every agent, with [`StopRule`]s and an epoch
//!   bound (pruning), returning a [`TrainOutcome`].
//! - [`SearchSpace`], [`Genome`], [`Encoding`], [`Optimizer`]: what is searched and how.
//! - [`Objective`], [`Fitness`], [`Evaluation`]: what a candidate is worth.
//! - [`Executor`] ([`LocalExecutor`] in this process, [`SimulatedExecutor`] on a simulated
//!   clock; a cluster's in `gadrl-slurm`), [`Recorder`] ([`TuneRecorder`] in files),
//!   [`Tuner`], [`CancelFlag`]: running, recording, cancelling and resuming a tune.
//! - [`LocalPool`]: runs a batch of jobs on rayon's pool (a study's final runs).
//! - [`RunRecord`], [`ProgressCsv`]: a training run's `run.json` and `progress.csv`.
#![deny(missing_docs)]

mod advantage;
mod agent;
mod cancel;
mod config_diff;
mod config_error;
mod dir_lock;
mod encoding;
mod env;
mod env_clock;
mod episode_log;
mod evaluation;
mod evaluator;
mod executor;
mod fitness;
mod genome;
pub mod golden;
mod hyperparams;
mod job_files;
mod local_executor;
mod local_pool;
mod objective;
mod optimizer;
mod plugin;
mod progress_csv;
mod recorder;
pub mod rollout;
mod run_record;
mod scene;
mod search_space;
pub mod seeds;
mod simulated_executor;
mod stop;
mod train_objective;
mod trainer;
mod tune;
mod tune_async;
mod tune_records;
mod vec_env;

pub use advantage::{gae, GaeStep};
pub use agent::{ActMode, Agent, AgentConfig, AgentError, EpochPlan, EpochStats};
pub use cancel::CancelFlag;
pub use config_diff::first_difference;
pub use config_error::ConfigError;
pub use dir_lock::DirLock;
pub use encoding::{Encoding, EncodingError};
pub use env::{check_action, Env, EnvConfig, EnvError, EnvSpec, Obs, RewardKind, Step};
pub use env_clock::EnvClock;
pub use episode_log::{EpisodeEnd, EpisodeLog, TrailingSuccess};
pub use evaluation::{
    fitness_serde, optional_fitness_serde, EvalStatus, Evaluation, SeedRun, EVALUATION_SCHEMA,
};
pub use evaluator::{EvaluationLost, Evaluator};
pub use executor::{
    Executor, ExecutorConfig, ExecutorContext, ExecutorError, Finished, Job, JobHandle, JobResult,
    LocalExecutorConfig,
};
pub use fitness::{Fitness, GradedEpochs, InverseEpochs, MeanSuccess};
pub use genome::{Genome, GenomeParseError};
pub use hyperparams::{HyperparamError, Hyperparams};
pub use job_files::{tune_identity, JobFiles};
pub use local_executor::LocalExecutor;
pub use local_pool::LocalPool;
pub use objective::{
    FailureCause, Objective, ObjectiveConfig, ObjectiveContext, ObjectiveError, Outcome, Training,
};
pub use optimizer::{
    AsyncOptimizer, Candidate, Optimizer, OptimizerConfig, OptimizerContext, OptimizerError, Scored,
};
pub use plugin::{plugins, PluginDescription, PluginExample, PluginKind};
pub use progress_csv::{
    read_progress, ProgressCsv, ProgressRow, LEGACY_PROGRESS_COLUMNS, PROGRESS_COLUMNS,
};
pub use recorder::{
    append_jsonl, open_jsonl_append, read_jsonl, write_atomic, write_atomic_with, MemoryRecorder,
    Recorder, TuneRecorder,
};
pub use rollout::{ObsBatch, Reset, Rollout, StepBatch};
pub use run_record::{Host, RunConfig, RunOutcome, RunRecord, TrainerRecord, RUN_SCHEMA};
pub use scene::{Role, Scene, SceneBody};
pub use search_space::{ParamSpec, Scale, SearchSpace};
pub use simulated_executor::{DurationFn, SimulatedExecutor, SimulatedRun, Timeline};
pub use stop::{run_epochs, EpochLimits, EpochRecord, StopRule, TrainOutcome};
pub use train_objective::TrainObjectiveConfig;
pub use trainer::{
    check_agent_for_task, TrainError, Trainer, TrainerConfig, DEFAULT_TEST_EPISODES,
    MAX_TEST_EPISODES,
};
pub use tune::{answers_bar, cache_key, Resumed, TuneError, TuneObserver, Tuner};
pub use tune_records::{
    BestRecord, CostCounters, TuneSettings, TuneState, TuneSummary, STATE_SCHEMA,
};
pub use vec_env::VecEnv;

/// The version of gadrl-core, recorded in every result file.
pub const VERSION: &str = env!("CARGO_PKG_VERSION");
