//! The one plugin registry: every typetag plugin of every crate, with its defaults.
//!
//! typetag registrations live in the crate that defines each type; listing them here also
//! makes the binary reference every plugin crate, so the linker keeps their registrations.

use gadrl_core::{
    AgentConfig, EnvConfig, ExecutorConfig, Fitness, ObjectiveConfig, OptimizerConfig,
};
use serde::Serialize;
use serde_json::Value;

/// The trait a plugin implements.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum PluginKind {
    /// A task ([`EnvConfig`]): `task = { type = ... }`.
    Task,
    /// An agent ([`AgentConfig`]): `agent = { type = ... }`.
    Agent,
    /// An optimizer ([`OptimizerConfig`]): `optimizer = { type = ... }`.
    Optimizer,
    /// A fitness ([`Fitness`]): `fitness = { type = ... }`.
    Fitness,
    /// An objective ([`ObjectiveConfig`]): `[objective] type = ...`.
    Objective,
    /// An executor ([`ExecutorConfig`]): `executor = { type = ... }`.
    Executor,
}

impl PluginKind {
    /// All kinds, in listing order.
    pub const ALL: [PluginKind; 6] = [
        PluginKind::Task,
        PluginKind::Agent,
        PluginKind::Optimizer,
        PluginKind::Fitness,
        PluginKind::Objective,
        PluginKind::Executor,
    ];

    /// The kind's name as printed.
    pub fn name(self) -> &'static str {
        match self {
            PluginKind::Task => "task",
            PluginKind::Agent => "agent",
            PluginKind::Optimizer => "optimizer",
            PluginKind::Fitness => "fitness",
            PluginKind::Objective => "objective",
            PluginKind::Executor => "executor",
        }
    }
}

/// One registered plugin.
#[derive(Debug, Clone, Serialize)]
pub struct PluginInfo {
    /// Which trait.
    pub kind: PluginKind,
    /// Its `type = "..."` name.
    pub name: String,
    /// One line on what it is.
    pub summary: &'static str,
    /// Its fields with their default values.
    pub defaults: serde_json::Map<String, Value>,
    /// Fields a config must give (shown as required, not with the example value).
    pub required: Vec<&'static str>,
}

fn info<T: Serialize + ?Sized>(kind: PluginKind, summary: &'static str, plugin: &T) -> PluginInfo {
    let mut defaults = match serde_json::to_value(plugin) {
        Ok(Value::Object(map)) => map,
        _ => serde_json::Map::new(),
    };
    let name = match defaults.shift_remove("type") {
        Some(Value::String(s)) => s,
        _ => "?".to_string(),
    };
    PluginInfo {
        kind,
        name,
        summary,
        defaults,
        required: Vec::new(),
    }
}

fn task(summary: &'static str, c: Box<dyn EnvConfig>) -> PluginInfo {
    info(PluginKind::Task, summary, &c)
}
fn agent(summary: &'static str, c: Box<dyn AgentConfig>) -> PluginInfo {
    info(PluginKind::Agent, summary, &c)
}
fn optimizer(summary: &'static str, c: Box<dyn OptimizerConfig>) -> PluginInfo {
    info(PluginKind::Optimizer, summary, &c)
}
fn fitness(summary: &'static str, c: Box<dyn Fitness>) -> PluginInfo {
    info(PluginKind::Fitness, summary, &c)
}
fn objective(summary: &'static str, c: Box<dyn ObjectiveConfig>) -> PluginInfo {
    info(PluginKind::Objective, summary, &c)
}
fn executor(summary: &'static str, c: Box<dyn ExecutorConfig>) -> PluginInfo {
    info(PluginKind::Executor, summary, &c)
}

/// The MuJoCo backend's tasks, when the build has the `mujoco` feature.
#[cfg(feature = "mujoco")]
fn mujoco_tasks() -> Vec<PluginInfo> {
    use gadrl_env_mujoco as mj;
    vec![
        task(
            "FetchReach-v4 in MuJoCo (Python bridge)",
            Box::new(mj::MujocoFetchReachConfig::default()),
        ),
        task(
            "FetchPush-v4 in MuJoCo (Python bridge)",
            Box::new(mj::MujocoFetchPushConfig::default()),
        ),
        task(
            "FetchSlide-v4 in MuJoCo (Python bridge)",
            Box::new(mj::MujocoFetchSlideConfig::default()),
        ),
        task(
            "FetchPickAndPlace-v4 in MuJoCo (Python bridge)",
            Box::new(mj::MujocoFetchPickAndPlaceConfig::default()),
        ),
        task(
            "the paper's DoorOpening: reach the point by the handle (MJCF model, mujoco package)",
            Box::new(mj::MujocoDoorReachConfig::default()),
        ),
        task(
            "push the door open to at least 0.35 rad (MJCF model, mujoco package)",
            Box::new(mj::MujocoDoorOpenConfig::default()),
        ),
        task(
            "AuboReach on a servo-driven Aubo i5 arm: motion takes time (MJCF model, mujoco package)",
            Box::new(mj::MujocoAuboReachDynamicConfig::default()),
        ),
    ]
}

#[cfg(not(feature = "mujoco"))]
fn mujoco_tasks() -> Vec<PluginInfo> {
    Vec::new()
}

/// The rapier backend's tasks (the default backend, always built).
fn rapier_tasks() -> Vec<PluginInfo> {
    use gadrl_env_rapier as rp;
    vec![
        task(
            "FetchReach-v4 on rapier (pure Rust)",
            Box::new(rp::RapierFetchReachConfig::default()),
        ),
        task(
            "FetchPush-v4 on rapier (pure Rust)",
            Box::new(rp::RapierFetchPushConfig::default()),
        ),
        task(
            "FetchSlide-v4 on rapier (pure Rust)",
            Box::new(rp::RapierFetchSlideConfig::default()),
        ),
        task(
            "FetchPickAndPlace-v4 on rapier (pure Rust)",
            Box::new(rp::RapierFetchPickAndPlaceConfig::default()),
        ),
        task(
            "the paper's DoorOpening: reach the point by the handle (rapier, pure Rust)",
            Box::new(rp::RapierDoorReachConfig::default()),
        ),
        task(
            "push the door open to at least 0.35 rad (rapier, pure Rust)",
            Box::new(rp::RapierDoorOpenConfig::default()),
        ),
        task(
            "AuboReach on a servo-driven Aubo i5 arm: motion takes time (rapier, pure Rust)",
            Box::new(rp::RapierAuboReachDynamicConfig::default()),
        ),
    ]
}

/// Every plugin this build registers, grouped by kind.
pub fn plugins() -> Vec<PluginInfo> {
    let mut all = builtin_plugins();
    all.extend(rapier_tasks());
    all.extend(mujoco_tasks());
    all
}

fn builtin_plugins() -> Vec<PluginInfo> {
    use gadrl_tasks as tasks;
    vec![
        task(
            "a point in 3-D moved by 0.05·action toward a goal (physics-free; tests, examples)",
            Box::new(tasks::PointReachConfig::default()),
        ),
        task(
            "the paper's fixed AuboReach: 4 joints, the action is the new joint state",
            Box::new(tasks::AuboReachConfig::default()),
        ),
        task(
            "AuboReach with random start and goal, q += 0.05·a, T 200, dense (physics-free)",
            Box::new(tasks::AuboReachRandomConfig::default()),
        ),
        agent(
            "DDPG + HER (future, k 4), the baselines preset the paper tuned",
            Box::new(gadrl_ddpg_her::DdpgHerConfig::default()),
        ),
        agent(
            "DDPG without HER (her.strategy none); preset = \"sb3\" gives Stable-Baselines3's DDPG",
            Box::new(gadrl_ddpg_her::PlainDdpgConfig::default()),
        ),
        agent(
            "PPO with Stable-Baselines3's defaults (Gaussian policy, GAE, clipped surrogate)",
            Box::new(gadrl_ppo::PpoConfig::default()),
        ),
        agent(
            "A2C with Stable-Baselines3's defaults (5-step rollouts, RMSprop)",
            Box::new(gadrl_a2c::A2cConfig::default()),
        ),
        optimizer(
            "the paper's GA: rank selection, uniform crossover, flip mutation, exact pruning",
            Box::new(gadrl_ga::GaConfig::default()),
        ),
        optimizer(
            "uniformly random genomes under the tune's encoding",
            Box::new(gadrl_ga::RandomSearchConfig::default()),
        ),
        optimizer(
            "a sweep over one or two parameters",
            Box::new(gadrl_ga::GridConfig::default()),
        ),
        fitness(
            "1 / epochs to the target; never reached = 1 / (max_epochs + 1)",
            Box::new(gadrl_core::InverseEpochs {}),
        ),
        fitness(
            "mean test success over all epochs (area under the curve)",
            Box::new(gadrl_core::MeanSuccess {}),
        ),
        PluginInfo {
            required: vec!["task", "agent"],
            ..objective(
                "train an agent on a task with the candidate's hyperparameters (the paper's GA)",
                Box::new(gadrl_core::TrainObjectiveConfig {
                    task: Box::new(gadrl_tasks::PointReachConfig::default()),
                    agent: Box::new(gadrl_ddpg_her::DdpgHerConfig::default()),
                    n_test_episodes: 20,
                }),
            )
        },
        objective(
            "minus the distance of the decoded point to a target (optimizer tests)",
            Box::new(gadrl_ga::SphereConfig::default()),
        ),
        objective(
            "a deterministic model of epochs-to-target as a function of the hyperparameters",
            Box::new(gadrl_ga::SyntheticEpochsConfig::default()),
        ),
        executor(
            "evaluations in this process, on a thread per core (the default)",
            Box::new(gadrl_core::LocalExecutorConfig {}),
        ),
        executor(
            "each batch a Slurm job array of `gadrl evaluate` tasks (the tune directory on a shared filesystem)",
            Box::new(gadrl_slurm::SlurmConfig::default()),
        ),
    ]
}

/// What a `null` default means, by field name.
fn null_meaning(field: &str) -> Option<&'static str> {
    Some(match field {
        "max_u" => "the task's action bound",
        "partition" => "the cluster's default partition",
        "time" => "the partition's time limit",
        "n_cycles" => "epoch episodes / (workers × rollout_batch_size)",
        "clip_return" => "1 / (1 − gamma)",
        "python" => "$GADRL_PYTHON, else python3",
        _ => return None,
    })
}

fn render_field(out: &mut String, key: &str, value: &Value, required: bool) {
    let shown = if required {
        "(required)".to_string()
    } else {
        match (value, null_meaning(key)) {
            (Value::Null, Some(meaning)) => format!("null ({meaning})"),
            _ => render_value(value),
        }
    };
    out.push_str(&format!("      {key} = {shown}\n"));
}

/// What each field of the `[tune]` table is, in the table's order.
const TUNE_FIELDS: [(&str, &str); 12] = [
    (
        "name",
        "results go to results/<name>/tune/ (one plain directory name)",
    ),
    ("seed", "drives the optimizer and the evaluation seeds"),
    ("optimizer", "an [optimizer] plugin"),
    ("fitness", "a [fitness] plugin"),
    ("stop", "a [stop] rule"),
    ("max_epochs", "epoch cap per evaluation"),
    ("space", "a [space] preset or a list of parameters"),
    ("encoding", "an [encoding]; default binary"),
    ("seeds_per_evaluation", "seeds averaged per evaluation"),
    (
        "keep_top",
        "the k best found exactly: pruning stops only candidates that cannot enter them (a study: its reevaluate_top)",
    ),
    ("threads", "evaluations run at once; default one per core"),
    (
        "executor",
        "an [executor] plugin; default local (not part of the tune's identity: resume may change it)",
    ),
];

/// The `[tune]` table's fields with their defaults, read from the table itself.
pub fn tune_defaults() -> serde_json::Map<String, Value> {
    let section: Result<crate::tune_file::TuneSection, _> =
        serde_json::from_value(Value::Object(serde_json::Map::new()));
    match section.map(serde_json::to_value) {
        Ok(Ok(Value::Object(map))) => map,
        _ => serde_json::Map::new(),
    }
}

/// What a field left out of a table means, for fields without a written default.
fn absent_default(key: &str) -> String {
    match key {
        "executor" => "{ type = \"local\" }".into(),
        "keep_top" => "1".into(),
        _ => "(derived)".into(),
    }
}

fn render_tune_file(out: &mut String) {
    out.push_str("[tune]  the table of a `gadrl tune FILE`; [objective] (an objective plugin) is required beside it\n");
    let defaults = tune_defaults();
    for (key, what) in TUNE_FIELDS {
        let value = defaults
            .get(key)
            .map_or_else(|| absent_default(key), render_value);
        out.push_str(&format!("      {key} = {value}    # {what}\n"));
    }
    out.push('\n');
    out.push_str("[stop]  `stop = { rule = ... }` in [tune]; `gadrl train --stop RULE`\n");
    out.push_str("  first_reach        the first epoch with test success ≥ threshold (the paper: 0.85); --stop first_reach:0.85\n");
    out.push_str("      threshold = (required)\n");
    out.push_str("  consecutive        n epochs in a row with success ≥ threshold (the paper's AuboReach: 10 × 1.0); --stop consecutive:10:1.0\n");
    out.push_str("      n = (required)\n      threshold = (required)\n\n");
}

fn render_spaces(out: &mut String) {
    out.push_str("[space]  `space = \"NAME\"` in [tune], or a list of { key, low, high, bits = 11, resolution, scale = \"linear\" | \"log\" } in chromosome order\n");
    let presets = [
        (
            "paper6",
            "the paper's six hyperparameters in its order",
            gadrl_ga::paper6(),
        ),
        (
            "paper4",
            "the original code's last variant: learning rates fixed",
            gadrl_ga::paper4(),
        ),
        (
            "recommended",
            "ranges that all train, learning rates in log (for new work)",
            gadrl_ga::recommended(),
        ),
    ];
    for (name, summary, space) in presets {
        out.push_str(&format!(
            "  {name:<18} {summary}; {} bits, decoding binary\n",
            space.total_bits()
        ));
        for p in &space.params {
            let scale = match p.scale {
                gadrl_core::Scale::Linear => "linear",
                gadrl_core::Scale::Log => "log",
            };
            let resolution = p
                .resolution
                .map_or(String::new(), |r| format!(", resolution {r}"));
            out.push_str(&format!(
                "      {} in [{}, {}], {scale}, {} bits{resolution}\n",
                p.key, p.low, p.high, p.bits
            ));
        }
        for (k, v) in space.fixed.iter() {
            out.push_str(&format!("      {k} = {v} (fixed)\n"));
        }
    }
    out.push('\n');
    out.push_str("[encoding]  `encoding = \"...\"` in [tune]\n");
    out.push_str("  binary             (default) each field's unsigned integer maps linearly onto [low, high] (log space for log parameters), rounded to the resolution\n");
    out.push_str("  paper              the original code's reading, for reproducing it: six 11-bit fields read at bits [0:10] [11:21] [22:33] [34:44] [45:55] [56:66], value k / 1000, ≥ 1 → 0.999\n\n");
}

/// Prints the registry as `gadrl list` shows it: every plugin with its fields and defaults
/// (required fields marked), then the tune file's own fields, the stop rules, the space
/// presets and the encodings.
pub fn render() -> String {
    let mut out = String::new();
    for kind in PluginKind::ALL {
        out.push_str(&format!("[{}]\n", kind.name()));
        for p in plugins().iter().filter(|p| p.kind == kind) {
            out.push_str(&format!("  {:<18} {}\n", p.name, p.summary));
            for (k, v) in &p.defaults {
                render_field(&mut out, k, v, p.required.contains(&k.as_str()));
            }
        }
        if kind == PluginKind::Task && cfg!(not(feature = "mujoco")) {
            out.push_str("  (mujoco.* tasks: build with `--features mujoco`; they need python/requirements-mujoco.txt)\n");
        }
        out.push('\n');
    }
    render_tune_file(&mut out);
    render_experiment_file(&mut out);
    render_spaces(&mut out);
    out
}

/// The fields of a `gadrl run FILE` experiment, in each table's order: `(key, what)`; the
/// defaults are read from the tables themselves.
const EXPERIMENT_FIELDS: [(&str, &str); 7] = [
    (
        "name",
        "results go to results/<name>/ (one plain directory name)",
    ),
    (
        "seeds",
        "final runs per (method, task), on seeds 0..seeds, disjoint from every tuning seed",
    ),
    (
        "max_epochs",
        "epoch cap of the final runs; they always run to it",
    ),
    ("stop", "a [stop] rule; a [[task]] may override it"),
    (
        "n_test_episodes",
        "greedy test episodes per worker after each epoch (OpenAI baselines: 10 rollouts × 2)",
    ),
    (
        "tune_seed",
        "drives every tune; a task's tunes share their evaluation seeds",
    ),
    (
        "executor",
        "an [executor] plugin for the tunes' evaluations; default local (final runs are local)",
    ),
];

const METHOD_TUNE_FIELDS: [(&str, &str); 10] = [
    ("optimizer", "an [optimizer] plugin"),
    ("space", "a [space] preset or a list of parameters"),
    ("encoding", "an [encoding]; default binary"),
    ("fitness", "a [fitness] plugin; default inverse_epochs"),
    ("max_epochs", "epoch cap per evaluation"),
    ("seeds_per_evaluation", "seeds averaged per evaluation"),
    (
        "tune_on",
        "a task name: tune once there, use the result on every task; default each task",
    ),
    (
        "tune_separately",
        "with tune_on: [\"<task>\", ...] each tuned on itself for its final runs; default none",
    ),
    (
        "reevaluate_top",
        "re-run the k best on fresh seeds before choosing (0: the tune's best)",
    ),
    ("reevaluate_seeds", "fresh seeds per re-evaluated candidate"),
];

fn defaults_of<T: serde::de::DeserializeOwned + Serialize>(
    required: Value,
) -> serde_json::Map<String, Value> {
    match serde_json::from_value::<T>(required).map(|t| serde_json::to_value(t)) {
        Ok(Ok(Value::Object(map))) => map,
        _ => serde_json::Map::new(),
    }
}

fn render_experiment_file(out: &mut String) {
    use crate::study::config::{ExperimentSection, MethodTune};
    out.push_str("[experiment]  the study of a `gadrl run FILE`, with [[task]]s, [[method]]s and optional [[sweep]]s
");
    let defaults = defaults_of::<ExperimentSection>(serde_json::json!({ "name": "" }));
    for (key, what) in EXPERIMENT_FIELDS {
        let value = match key {
            "name" => "(required)".to_string(),
            _ => defaults
                .get(key)
                .map_or_else(|| absent_default(key), render_value),
        };
        out.push_str(&format!("      {key} = {value}    # {what}\n"));
    }
    out.push_str("[[task]]\n      env = (required)    # a [task] plugin\n      name = null (the task type)    # its directory and table name\n      stop = null (the experiment's)    # a [stop] rule for this task\n");
    out.push_str("[[method]]\n      name = (required)    # its table name and directory\n      agent = (required)    # an [agent] plugin with its fixed settings\n      reward = null (the task's)    # \"sparse\" or \"dense\" for this method\n      task_set = {}    # other task fields by key path\n      tune = null (not tuned)    # the table below\n      max_env_steps = null (the experiment's max_epochs)    # final runs train ceil(max_env_steps / steps per epoch) epochs; a tune keeps its max_epochs\n      max_env_steps_per_task = {}    # { \"<task>\" = steps }: the budget on single tasks\n      agent_on = {}    # { \"<task>\" = { key = value, ... } }: agent fields by key path on single tasks (final runs, base of a tune)\n      paper_row = null (the row named as the method, if any)    # the paper's row to set it beside: DDPG+HER, GA+DDPG+HER, PPO, A2C or DDPG\n");
    out.push_str("  tune = { ... }\n");
    let defaults = defaults_of::<MethodTune>(serde_json::json!({ "optimizer": { "type": "ga" } }));
    for (key, what) in METHOD_TUNE_FIELDS {
        let value = match key {
            "optimizer" => "(required)".to_string(),
            _ => defaults.get(key).map_or("null".into(), render_value),
        };
        out.push_str(&format!("      {key} = {value}    # {what}\n"));
    }
    out.push_str("[[sweep]]\n      name = (required)    # directory sweeps/<name>\n      task = (required)    # a task name\n      agent = (required)    # an [agent] plugin\n      space = (required)    # one parameter: [{ key, low, high, ... }]\n      points = 11    # values on the grid, ends included\n      max_epochs = null (the experiment's)    # every value runs to it\n\n");
}

fn render_value(v: &Value) -> String {
    let text = v.to_string();
    if text.chars().count() > 100 {
        format!("{}…", text.chars().take(97).collect::<String>())
    } else {
        text
    }
}
