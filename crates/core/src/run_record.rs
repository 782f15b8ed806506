//! `run.json`: what one training run was and what it reached, written at its end.

use std::io;
use std::path::Path;

use serde::{Deserialize, Serialize};

use crate::{write_atomic, Hyperparams, StopRule, TrainOutcome};

/// Version of the `run.json` layout (documented in `docs/results.md`).
pub const RUN_SCHEMA: u32 = 2;

/// One run's `run.json`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct RunRecord {
    /// Layout version.
    pub schema: u32,
    /// gadrl version that wrote it.
    pub gadrl_version: String,
    /// The git revision of the build, when the build knew it.
    pub git_revision: Option<String>,
    /// The run's seed.
    pub seed: u64,
    /// The resolved configs.
    pub config: RunConfig,
    /// Agent fields set on top of the agent type's defaults, by key path.
    pub hyperparams: Hyperparams,
    /// Task fields set on top of the task type's defaults, by key path.
    pub task_set: Hyperparams,
    /// The machine it ran on.
    pub host: Host,
    /// What the run reached.
    pub outcome: RunOutcome,
    /// The saved agent's file name, if it was saved.
    pub agent_file: Option<String>,
}

/// The resolved configs of a run. Task and agent are kept as JSON so that any build reads
/// any run (a report need not know the plugins that made it).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct RunConfig {
    /// The task, every default filled in.
    pub task: serde_json::Value,
    /// The agent, every default filled in.
    pub agent: serde_json::Value,
    /// The trainer's settings.
    pub trainer: TrainerRecord,
}

/// The trainer settings of a run.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct TrainerRecord {
    /// The epoch cap.
    pub max_epochs: u32,
    /// When the target counts as reached.
    pub stop: StopRule,
    /// Trained to the cap after the target.
    pub run_to_cap: bool,
    /// Greedy test episodes per worker and epoch.
    pub n_test_episodes: usize,
    /// Emulated workers of the agent (an epoch is `workers` × the task's epoch episodes).
    pub workers: usize,
}

/// The machine a run ran on.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Host {
    /// Operating system.
    pub os: String,
    /// CPU architecture.
    pub arch: String,
    /// Logical CPUs available.
    pub cpus: usize,
    /// Threads of rayon's global pool.
    pub rayon_threads: usize,
}

impl Host {
    /// This machine.
    pub fn current() -> Self {
        Self {
            os: std::env::consts::OS.into(),
            arch: std::env::consts::ARCH.into(),
            cpus: std::thread::available_parallelism().map_or(1, |n| n.get()),
            rayon_threads: rayon::current_num_threads(),
        }
    }
}

/// What a run reached: the paper's measures at the target epoch, and the run's times.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct RunOutcome {
    /// The first epoch the stop rule held (null: never).
    pub epochs_to_target: Option<u32>,
    /// Epochs run.
    pub epochs_run: usize,
    /// Test success rate of the last epoch.
    pub final_success_rate: Option<f64>,
    /// Training episodes up to the target epoch.
    pub episodes_to_target: Option<u64>,
    /// Training env steps up to the target epoch.
    pub env_steps_to_target: Option<u64>,
    /// Training and test seconds up to the target epoch (setup excluded).
    pub wall_s_to_target: Option<f64>,
    /// Seconds building the envs and the agent.
    pub setup_s: f64,
    /// Training and test seconds of all epochs.
    pub train_wall_s: f64,
    /// Of `train_wall_s`, seconds inside the envs.
    pub train_env_s: f64,
    /// Seconds of the whole run, setup and writing included.
    pub wall_s: f64,
}

impl RunOutcome {
    /// The outcome of a finished training run that took `wall_s` in all.
    pub fn of(outcome: &TrainOutcome, wall_s: f64) -> Self {
        let at_target = outcome
            .epochs_to_target
            .and_then(|e| outcome.records.get(e as usize - 1));
        let last = outcome.records.last();
        Self {
            epochs_to_target: outcome.epochs_to_target,
            epochs_run: outcome.records.len(),
            final_success_rate: last.map(|r| r.test_success_rate),
            episodes_to_target: at_target.map(|r| r.episodes),
            env_steps_to_target: at_target.map(|r| r.env_steps),
            wall_s_to_target: at_target.map(|r| r.wall_s),
            setup_s: outcome.setup_s,
            train_wall_s: last.map_or(0.0, |r| r.wall_s),
            train_env_s: last.map_or(0.0, |r| r.env_s),
            wall_s,
        }
    }
}

impl RunRecord {
    /// The file name inside a run directory.
    pub const FILE: &'static str = "run.json";

    /// Writes `dir/run.json` atomically.
    pub fn write(&self, dir: &Path) -> io::Result<()> {
        let mut bytes = serde_json::to_vec_pretty(self).map_err(io::Error::other)?;
        bytes.push(b'\n');
        write_atomic(&dir.join(Self::FILE), &bytes)
    }

    /// Reads `dir/run.json`.
    pub fn read(dir: &Path) -> io::Result<Self> {
        let path = dir.join(Self::FILE);
        let bytes = std::fs::read(&path)?;
        serde_json::from_slice(&bytes).map_err(|e| {
            io::Error::new(
                io::ErrorKind::InvalidData,
                format!("{}: {e}", path.display()),
            )
        })
    }
}
