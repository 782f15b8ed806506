//! The one plugin registry: every typetag plugin of every crate, with its defaults.
//!
//! Each crate registers its types with typetag and describes them next to them in its own
//! `plugins()` (a summary and the default config); this registry only gathers those lists.
//! Gathering them also makes the binary reference every plugin crate, so the linker keeps
//! their typetag registrations.

use gadrl_core::PluginDescription;
use serde::Serialize;
use serde_json::Value;

pub use gadrl_core::PluginKind;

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

/// The listing of one description: its type name taken from its example's `type`.
fn info(d: PluginDescription) -> PluginInfo {
    let mut defaults = match d.example.to_json() {
        Ok(Value::Object(map)) => map,
        _ => serde_json::Map::new(),
    };
    let name = match defaults.shift_remove("type") {
        Some(Value::String(s)) => s,
        _ => "?".to_string(),
    };
    PluginInfo {
        kind: d.example.kind(),
        name,
        summary: d.summary,
        defaults,
        required: d.required,
    }
}

/// The MuJoCo backend's plugins, when the build has the `mujoco` feature.
#[cfg(feature = "mujoco")]
fn mujoco_plugins() -> Vec<PluginDescription> {
    gadrl_env_mujoco::plugins()
}

#[cfg(not(feature = "mujoco"))]
fn mujoco_plugins() -> Vec<PluginDescription> {
    Vec::new()
}

/// The `train` objective: described here, where a task and an agent exist for its example.
fn train_objective() -> PluginDescription {
    PluginDescription::objective(
        "train an agent on a task with the candidate's hyperparameters (the paper's GA)",
        gadrl_core::TrainObjectiveConfig {
            task: Box::new(gadrl_tasks::PointReachConfig::default()),
            agent: Box::new(gadrl_ddpg_her::DdpgHerConfig::default()),
            n_test_episodes: gadrl_core::DEFAULT_TEST_EPISODES,
        },
    )
    .requiring(&["task", "agent"])
}

/// Every plugin this build registers, grouped by kind.
pub fn plugins() -> Vec<PluginInfo> {
    let lists = [
        gadrl_tasks::plugins(),
        gadrl_env_rapier::plugins(),
        mujoco_plugins(),
        gadrl_ddpg_her::plugins(),
        gadrl_ppo::plugins(),
        gadrl_a2c::plugins(),
        vec![train_objective()],
        gadrl_ga::plugins(),
        gadrl_core::plugins(),
        gadrl_slurm::plugins(),
    ];
    let mut all: Vec<PluginInfo> = lists.into_iter().flatten().map(info).collect();
    // Grouped by kind, each crate's order kept within a kind.
    all.sort_by_key(|p| p.kind);
    all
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
        "population" => "4 + ⌊3 ln d⌋ for d parameters",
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

#[cfg(test)]
mod tests {
    use super::*;
    use gadrl_core::{
        AgentConfig, EnvConfig, ExecutorConfig, Fitness, ObjectiveConfig, OptimizerConfig,
    };

    /// Parses a listed plugin's defaults back as its kind's config and writes it again.
    fn round_trip(p: &PluginInfo) -> Result<Value, serde_json::Error> {
        let mut object = p.defaults.clone();
        object.insert("type".into(), Value::String(p.name.clone()));
        let v = Value::Object(object);
        match p.kind {
            PluginKind::Task => {
                serde_json::to_value(serde_json::from_value::<Box<dyn EnvConfig>>(v)?)
            }
            PluginKind::Agent => {
                serde_json::to_value(serde_json::from_value::<Box<dyn AgentConfig>>(v)?)
            }
            PluginKind::Optimizer => {
                serde_json::to_value(serde_json::from_value::<Box<dyn OptimizerConfig>>(v)?)
            }
            PluginKind::Fitness => {
                serde_json::to_value(serde_json::from_value::<Box<dyn Fitness>>(v)?)
            }
            PluginKind::Objective => {
                serde_json::to_value(serde_json::from_value::<Box<dyn ObjectiveConfig>>(v)?)
            }
            PluginKind::Executor => {
                serde_json::to_value(serde_json::from_value::<Box<dyn ExecutorConfig>>(v)?)
            }
        }
    }

    #[test]
    fn every_described_plugin_is_registered_under_its_name_and_kind_once() {
        let all = plugins();
        let mut names: Vec<(PluginKind, &str)> =
            all.iter().map(|p| (p.kind, p.name.as_str())).collect();
        names.sort();
        let before = names.len();
        names.dedup();
        assert_eq!(names.len(), before, "a plugin is described twice");
        for p in &all {
            let again =
                round_trip(p).unwrap_or_else(|e| panic!("{} {}: {e}", p.kind.name(), p.name));
            assert_eq!(again["type"], Value::String(p.name.clone()), "{}", p.name);
        }
        for kind in PluginKind::ALL {
            assert!(
                all.iter().any(|p| p.kind == kind),
                "no {} is described",
                kind.name()
            );
        }
        // The list is grouped by kind, in the kinds' order.
        assert!(all.windows(2).all(|w| w[0].kind <= w[1].kind));
    }
}
