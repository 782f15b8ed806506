//! gadrl-core: the traits and framework-free pieces every other gadrl crate builds on.
//!
//! The concepts:
//! - [`Env`] / [`EnvSpec`] / [`Obs`] / [`Step`]: goal-conditioned episodic environments, built
//!   from an [`EnvConfig`] plugin; [`VecEnv`] steps several together and a [`Rollout`]
//!   steps them into packed, reused buffers (the acting loop every agent shares).
//! - [`Agent`] / [`AgentConfig`] / [`EpochPlan`]: learners that run one epoch of their own kind
//!   of learning at a time.
//! - [`Hyperparams`]: dotted key paths with values, applied to any serialisable config.
//! - [`Trainer`]: the one train → test loop for every agent, with [`StopRule`]s and an epoch
//!   bound (pruning), returning a [`TrainOutcome`].
//! - [`SearchSpace`], [`Genome`], [`Encoding`], [`Optimizer`]: what is searched and how.
//! - [`Objective`], [`Fitness`], [`Evaluation`]: what a candidate is worth.
//! - [`Executor`], [`TuneRecorder`], [`Tuner`]: running, recording and resuming a tune.
#![warn(missing_docs)]

mod advantage;
mod agent;
mod config_error;
mod encoding;
mod env;
mod env_clock;
mod evaluation;
mod executor;
mod fitness;
mod genome;
pub mod golden;
mod hyperparams;
mod objective;
mod optimizer;
mod recorder;
pub mod rollout;
mod scene;
mod search_space;
pub mod seeds;
mod stop;
mod train_objective;
mod trainer;
mod tune;
mod vec_env;

pub use advantage::{gae, GaeStep};
pub use agent::{ActMode, Agent, AgentConfig, AgentError, EpochPlan, EpochStats};
pub use config_error::ConfigError;
pub use encoding::{Encoding, EncodingError};
pub use env::{check_action, Env, EnvConfig, EnvError, EnvSpec, Obs, RewardKind, Step};
pub use env_clock::EnvClock;
pub use evaluation::{fitness_serde, EvalStatus, Evaluation, SeedRun, EVALUATION_SCHEMA};
pub use executor::Executor;
pub use fitness::{Fitness, InverseEpochs, MeanSuccess};
pub use genome::{Genome, GenomeParseError};
pub use hyperparams::{HyperparamError, Hyperparams};
pub use objective::{Objective, ObjectiveConfig, ObjectiveContext, ObjectiveError, Outcome};
pub use optimizer::{
    Candidate, Optimizer, OptimizerConfig, OptimizerContext, OptimizerError, Scored,
};
pub use recorder::{write_atomic, write_atomic_with, DirLock, TuneRecorder};
pub use rollout::{ObsBatch, Reset, Rollout, StepBatch};
pub use scene::{Role, Scene, SceneBody};
pub use search_space::{ParamSpec, Scale, SearchSpace};
pub use stop::{run_epochs, EpochLimits, EpochRecord, StopRule, TrainOutcome};
pub use train_objective::TrainObjectiveConfig;
pub use trainer::{check_agent_for_task, TrainError, Trainer, TrainerConfig};
pub use tune::{
    first_difference, BestRecord, CostCounters, TuneError, TuneObserver, TuneSettings, TuneState,
    TuneSummary, Tuner, STATE_SCHEMA,
};
pub use vec_env::VecEnv;

/// The version of gadrl-core, recorded in every result file.
pub const VERSION: &str = env!("CARGO_PKG_VERSION");
