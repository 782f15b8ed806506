//! The `gadrl run FILE` config: `[experiment]`, `[[task]]`, `[[method]]` and `[[sweep]]`
//! (`gadrl list` shows the plugins; `configs/paper.toml` is the paper's study).

use gadrl_core::{
    AgentConfig, EnvConfig, ExecutorConfig, Fitness, Hyperparams, OptimizerConfig, StopRule,
};
use gadrl_ga::{Decoding, SpaceSpec};
use serde::{Deserialize, Serialize};

/// A whole experiment file.
#[derive(Debug, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ExperimentFile {
    /// The study's settings.
    pub experiment: ExperimentSection,
    /// The tasks (at least one).
    #[serde(rename = "task")]
    pub tasks: Vec<TaskSection>,
    /// The methods compared (at least one).
    #[serde(rename = "method")]
    pub methods: Vec<MethodSection>,
    /// One-parameter sweeps (the paper's Fig. 1), optional.
    #[serde(rename = "sweep", default, skip_serializing_if = "Vec::is_empty")]
    pub sweeps: Vec<SweepSection>,
}

fn default_seeds() -> usize {
    10
}
fn default_max_epochs() -> u32 {
    60
}
fn default_test_episodes() -> usize {
    10
}

/// `[experiment]`.
#[derive(Debug, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ExperimentSection {
    /// Names the results directory (`results/<name>` by default).
    pub name: String,
    /// Final runs per (method, task), on seeds 0, 1, …, disjoint from every tuning seed.
    #[serde(default = "default_seeds")]
    pub seeds: usize,
    /// Epoch cap of the final runs; they always run to it (full curves).
    #[serde(default = "default_max_epochs")]
    pub max_epochs: u32,
    /// When a run reached the target (a task may override it).
    #[serde(default)]
    pub stop: StopRule,
    /// Greedy test episodes per worker after each epoch (the paper's baselines: 10).
    #[serde(default = "default_test_episodes")]
    pub n_test_episodes: usize,
    /// Drives every tune (optimizer and evaluation seeds); tunes of one task share their
    /// evaluation seeds, so a GA and a random search see the same seeds.
    #[serde(default)]
    pub tune_seed: u64,
    /// Where the tunes' evaluations run (`{ type = "slurm", ... }` for a cluster; default: in
    /// this process). Final runs and re-evaluations run in this process.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub executor: Option<Box<dyn ExecutorConfig>>,
}

/// `[[task]]`.
#[derive(Debug, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct TaskSection {
    /// The task plugin (`env = { type = "rapier.fetch_push" }`).
    pub env: Box<dyn EnvConfig>,
    /// Its directory and table name (default: the task type).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub name: Option<String>,
    /// Overrides the experiment's stop rule on this task.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub stop: Option<StopRule>,
}

/// `[[method]]`.
#[derive(Debug, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct MethodSection {
    /// Its name in tables, also its directory (`GA+DDPG+HER`).
    pub name: String,
    /// The agent with its fixed settings (`agent = { type = "ddpg_her", workers = 4 }`).
    pub agent: Box<dyn AgentConfig>,
    /// The task's reward for this method (`"sparse"` or `"dense"`), as the paper ran its
    /// baselines on dense rewards; shorthand for `task_set = { reward = ... }`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub reward: Option<String>,
    /// Other task fields this method changes, by key path.
    #[serde(default, skip_serializing_if = "Hyperparams::is_empty")]
    pub task_set: Hyperparams,
    /// Tune the agent before its final runs.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub tune: Option<MethodTune>,
}

fn default_tune_max_epochs() -> u32 {
    50
}
fn default_seeds_per_evaluation() -> usize {
    1
}
fn default_reevaluate_seeds() -> usize {
    3
}

/// A method's `tune = { ... }`.
#[derive(Debug, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct MethodTune {
    /// The optimizer plugin (`{ type = "ga" }`, `{ type = "random_search", evaluations = 330 }`).
    pub optimizer: Box<dyn OptimizerConfig>,
    /// The search space: a preset name or a list of parameters.
    #[serde(default)]
    pub space: SpaceSpec,
    /// `binary` or `paper`; default: `paper` for the paper's presets, `binary` otherwise.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub encoding: Option<Decoding>,
    /// The fitness plugin (default `inverse_epochs`).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub fitness: Option<Box<dyn Fitness>>,
    /// Epoch cap of each evaluation.
    #[serde(default = "default_tune_max_epochs")]
    pub max_epochs: u32,
    /// Seeds averaged per evaluation.
    #[serde(default = "default_seeds_per_evaluation")]
    pub seeds_per_evaluation: usize,
    /// Tune once on this task (a task name) and use the result on every task, as the paper
    /// applied one GA result to all its simulated tasks; default: tune on each task.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub tune_on: Option<String>,
    /// Re-run the tune's k best candidates on fresh seeds and choose among them by that
    /// (0: take the tune's best as it is).
    #[serde(default)]
    pub reevaluate_top: usize,
    /// Fresh seeds per re-evaluated candidate.
    #[serde(default = "default_reevaluate_seeds")]
    pub reevaluate_seeds: usize,
}

fn default_points() -> usize {
    11
}

/// `[[sweep]]`: one parameter over a grid, every value trained to the cap on one seed.
#[derive(Debug, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SweepSection {
    /// Its name (directory `sweeps/<name>`).
    pub name: String,
    /// The task it runs on (a task name of the experiment).
    pub task: String,
    /// The agent swept.
    pub agent: Box<dyn AgentConfig>,
    /// The swept parameter (`space = [{ key = "polyak", low = 0.0, high = 1.0 }]`).
    pub space: SpaceSpec,
    /// Values on the grid, ends included.
    #[serde(default = "default_points")]
    pub points: usize,
    /// Epoch cap (default: the experiment's).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub max_epochs: Option<u32>,
}
