//! The `gadrl run FILE` config: `[experiment]`, `[[task]]`, `[[method]]` and `[[sweep]]`
//! (`gadrl list` shows the plugins; `configs/paper.toml` is the paper's study).

use std::collections::BTreeMap;

use gadrl_core::{
    AgentConfig, EnvConfig, ExecutorConfig, Fitness, Hyperparams, OptimizerConfig, StopRule,
};
use gadrl_ga::{Decoding, SpaceSpec};
use schemars::JsonSchema;
use serde::{Deserialize, Serialize};

/// A whole experiment file.
#[derive(Debug, Serialize, Deserialize, JsonSchema)]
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
    gadrl_core::DEFAULT_TEST_EPISODES
}

/// `[experiment]`.
#[derive(Debug, Serialize, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct ExperimentSection {
    /// Names the results directory (`results/<name>` by default).
    pub name: String,
    /// Final runs per (method, task), on seeds 0, 1, …, disjoint from every tuning seed.
    #[serde(default = "default_seeds")]
    pub seeds: usize,
    /// Epoch cap of the final runs; they run to it (full curves) unless `stop_at_target`.
    #[serde(default = "default_max_epochs")]
    pub max_epochs: u32,
    /// When a run reached the target (a task may override it).
    #[serde(default)]
    pub stop: StopRule,
    /// Final runs stop at the epoch that first meets `stop` instead of training on to
    /// `max_epochs` (default false: full curves). Epochs, episodes, env steps and time to the
    /// target are the same either way; the curve after the target is not recorded, so the
    /// report's learning curves end where a method's first run stopped and a run that stopped
    /// before meeting a baseline's training-success signal has no value in the paper's units.
    /// For costly runs (FetchPush with 4 workers); `--estimate` still prices runs to the cap.
    #[serde(default, skip_serializing_if = "std::ops::Not::not")]
    pub stop_at_target: bool,
    /// Greedy test episodes per worker after each epoch (default 20: OpenAI baselines' HER,
    /// `n_test_rollouts = 10` × `rollout_batch_size = 2`).
    #[serde(default = "default_test_episodes")]
    pub n_test_episodes: usize,
    /// Drives every tune (optimizer and evaluation seeds); tunes of one task share their
    /// evaluation seeds, so a GA and a random search see the same seeds.
    #[serde(default)]
    pub tune_seed: u64,
    /// Where the tunes' evaluations run (`{ type = "slurm", ... }` for a cluster; default: in
    /// this process). Final runs and re-evaluations run in this process.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    #[schemars(schema_with = "crate::schema::executor")]
    pub executor: Option<Box<dyn ExecutorConfig>>,
}

/// `[[task]]`.
#[derive(Debug, Serialize, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct TaskSection {
    /// The task plugin (`env = { type = "rapier.fetch_push" }`).
    #[schemars(schema_with = "crate::schema::task")]
    pub env: Box<dyn EnvConfig>,
    /// Its directory and table name (default: the task type).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub name: Option<String>,
    /// Overrides the experiment's stop rule on this task.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub stop: Option<StopRule>,
}

/// `[[method]]`.
#[derive(Debug, Serialize, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct MethodSection {
    /// Its name in tables, also its directory (`GA+DDPG+HER`).
    pub name: String,
    /// The agent with its fixed settings (`agent = { type = "ddpg_her", workers = 4 }`).
    #[schemars(schema_with = "crate::schema::agent")]
    pub agent: Box<dyn AgentConfig>,
    /// The task's reward for this method (`"sparse"` or `"dense"`), as the paper ran its
    /// baselines on dense rewards; shorthand for `task_set = { reward = ... }`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub reward: Option<String>,
    /// Other task fields this method changes, by key path.
    #[serde(default, skip_serializing_if = "Hyperparams::is_empty")]
    pub task_set: Hyperparams,
    /// The agent's settings on single tasks (by task name), by key path, as the paper's own
    /// hyperparameters differ on the AuboReach tasks: `{ "aubo_reach" = { gamma = 0.949 } }`.
    /// They change this method's agent on that task only: its final runs and, if the method
    /// is tuned, the base agent of its tune on that task (the tuned keys still override).
    /// `workers` is the method's on every task and cannot be set here.
    #[serde(default, skip_serializing_if = "BTreeMap::is_empty")]
    pub agent_on: BTreeMap<String, Hyperparams>,
    /// The tasks (their names) this method runs on, tunes and final runs alike; default:
    /// every task. The paper's τ,γ-only GA ran on Push and Slide only:
    /// `tasks = ["rapier.fetch_push", "rapier.fetch_slide"]`. The report shows its other cells
    /// as not run.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub tasks: Vec<String>,
    /// Tune the agent before its final runs.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub tune: Option<MethodTune>,
    /// Train the final runs to this many env steps instead of the experiment's `max_epochs`,
    /// as the paper ran its baselines: `ceil(max_env_steps / steps per epoch)` epochs on each
    /// task, an epoch being the task's epoch episodes × its episode length × the agent's
    /// workers in env steps. On a tuned method it caps the final runs only; the tune's
    /// evaluations keep `tune.max_epochs`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub max_env_steps: Option<u64>,
    /// Budgets on single tasks (by task name) that replace `max_env_steps` there, e.g.
    /// `{ "rapier.fetch_reach" = 300_000 }`; a task listed here has a budget even when
    /// `max_env_steps` is unset.
    #[serde(default, skip_serializing_if = "BTreeMap::is_empty")]
    pub max_env_steps_per_task: BTreeMap<String, u64>,
    /// The row of the paper's Tables 5–8 (`DDPG+HER`, `GA+DDPG+HER`, `PPO`, `A2C`, `DDPG`)
    /// the report's "Against the paper" sets this method beside; default: the row named as
    /// the method is, if any (`paper_row = "GA+DDPG+HER"` for a method that trains the
    /// paper's own hyperparameters).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub paper_row: Option<String>,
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
#[derive(Debug, Serialize, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct MethodTune {
    /// The optimizer plugin (`{ type = "ga" }`, `{ type = "random_search", evaluations = 330 }`).
    #[schemars(schema_with = "crate::schema::optimizer")]
    pub optimizer: Box<dyn OptimizerConfig>,
    /// The search space: a preset name or a list of parameters.
    #[serde(default)]
    pub space: SpaceSpec,
    /// How a genome decodes: `binary` (the default) or `paper` (the original code's reading,
    /// opt-in for reproducing it).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub encoding: Option<Decoding>,
    /// The fitness plugin (default `graded_epochs`: 1 / epochs to the target, and below every
    /// reaching candidate, by how close it came, one that never reaches it; the paper's is
    /// `inverse_epochs`, which `configs/paper.toml` sets).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    #[schemars(schema_with = "crate::schema::fitness")]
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
    /// With `tune_on`: tasks (by name) tuned on themselves instead, each with a tune of its
    /// own (same optimizer, space, budget and seeds) whose choice its final runs use, as the
    /// paper tuned the AuboReach tasks apart from its FetchPush set:
    /// `tune_separately = ["aubo_reach", "aubo_reach_random"]`.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub tune_separately: Vec<String>,
    /// Re-run the tune's k best candidates on fresh seeds and choose among them by that
    /// (0: take the tune's best as it is).
    #[serde(default)]
    pub reevaluate_top: usize,
    /// Fresh seeds per re-evaluated candidate.
    #[serde(default = "default_reevaluate_seeds")]
    pub reevaluate_seeds: usize,
    /// Start the search from the agent's own values of the searched keys (default true):
    /// that set is its first candidate, evaluated like any other and counted in the budget,
    /// so a tune never chooses worse than not tuning. The same for every optimizer, so an
    /// equal-budget comparison stays equal; `false` for the paper's protocol (random
    /// initial population only).
    #[serde(default = "yes")]
    pub start_from_defaults: bool,
    /// Sets to start from after the defaults (the paper's Table 4 sets, say): each a table
    /// of the searched keys, put on the space's grid (clamped to each range, rounded to its
    /// nearest value), evaluated first and counted in the budget.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub start_from: Vec<Hyperparams>,
}

fn yes() -> bool {
    true
}

fn default_points() -> usize {
    11
}

/// `[[sweep]]`: one parameter over a grid, every value trained to the cap on one seed.
#[derive(Debug, Serialize, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct SweepSection {
    /// Its name (directory `sweeps/<name>`).
    pub name: String,
    /// The task it runs on (a task name of the experiment).
    pub task: String,
    /// The agent swept.
    #[schemars(schema_with = "crate::schema::agent")]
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
