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

use crate::schema::SchemaFile;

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
    /// What a field's `null` default means, by field.
    pub nulls: Vec<(&'static str, &'static str)>,
}

impl PluginInfo {
    /// What `field`'s `null` default means, if its plugin says.
    pub fn null_meaning(&self, field: &str) -> Option<&'static str> {
        self.nulls
            .iter()
            .find(|(f, _)| *f == field)
            .map(|(_, m)| *m)
    }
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
        nulls: d.nulls,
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

fn render_field(out: &mut String, plugin: &PluginInfo, key: &str, value: &Value) {
    let shown = if plugin.required.contains(&key) {
        "(required)".to_string()
    } else {
        match (value, plugin.null_meaning(key)) {
            (Value::Null, Some(meaning)) => format!("null ({meaning})"),
            _ => render_value(value),
        }
    };
    out.push_str(&format!("      {key} = {shown}\n"));
}

/// The `[tune]` table's fields with their defaults, read from the table itself.
pub fn tune_defaults() -> serde_json::Map<String, Value> {
    let section: Result<crate::tune_file::TuneSection, _> =
        serde_json::from_value(Value::Object(serde_json::Map::new()));
    match section.map(serde_json::to_value) {
        Ok(Ok(Value::Object(map))) => map,
        _ => serde_json::Map::new(),
    }
}

/// The fields of one table of a file's schema, as `gadrl list` prints them: each with its
/// default (`(required)`; `(derived)` where leaving it out lets the program choose, as its
/// description says) and the first sentence of its doc comment.
/// `defaults` are the table's fields as a table without them serialises (for the plugin
/// fields, whose schemas carry no default).
fn render_table(
    out: &mut String,
    schema: &Value,
    definition: &str,
    defaults: &serde_json::Map<String, Value>,
) {
    let table = &schema["definitions"][definition];
    let required: Vec<&str> = table["required"]
        .as_array()
        .map(|r| r.iter().filter_map(Value::as_str).collect())
        .unwrap_or_default();
    let Some(properties) = table["properties"].as_object() else {
        return;
    };
    for (key, field) in properties {
        let value = if required.contains(&key.as_str()) {
            "(required)".to_string()
        } else {
            match field.get("default").or_else(|| defaults.get(key)) {
                None | Some(Value::Null) => "(derived)".to_string(),
                Some(default) => render_value(default),
            }
        };
        let what = field["description"]
            .as_str()
            .map_or_else(String::new, first_sentence);
        out.push_str(&format!("      {key} = {value}    # {what}\n"));
    }
}

/// A doc comment's first sentence, on one line: up to the first `. ` outside brackets and
/// code spans.
fn first_sentence(doc: &str) -> String {
    let text = doc.split_whitespace().collect::<Vec<_>>().join(" ");
    let (mut depth, mut code) = (0i32, false);
    for (i, c) in text.char_indices() {
        match c {
            '`' => code = !code,
            '(' | '[' | '{' if !code => depth += 1,
            ')' | ']' | '}' if !code => depth -= 1,
            '.' if !code
                && depth == 0
                && text[i + 1..].starts_with(' ')
                && !text[..i].ends_with("e.g")
                && !text[..i].ends_with("i.e") =>
            {
                return text[..=i].to_string();
            }
            _ => {}
        }
    }
    text
}

fn render_tune_file(out: &mut String) {
    out.push_str("[tune]  the table of a `gadrl tune FILE`; [objective] (an objective plugin) is required beside it\n");
    render_table(
        out,
        &crate::schema::schema(SchemaFile::Tune),
        "TuneSection",
        &tune_defaults(),
    );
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
            "paper2",
            "the paper's Figs. 3-4: only polyak (tau) and gamma, learning rates fixed",
            gadrl_ga::paper2(),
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
                render_field(&mut out, p, k, v);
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

/// A table's fields with their defaults: `required` (the fields it cannot go without)
/// completed by the table's own defaults and serialised.
fn defaults_of<T: serde::de::DeserializeOwned + Serialize>(
    required: Value,
) -> serde_json::Map<String, Value> {
    match serde_json::from_value::<T>(required).map(|t| serde_json::to_value(t)) {
        Ok(Ok(Value::Object(map))) => map,
        _ => serde_json::Map::new(),
    }
}

fn render_experiment_file(out: &mut String) {
    use gadrl_study::config::{ExperimentSection, MethodTune};
    let schema = crate::schema::schema(SchemaFile::Experiment);
    out.push_str("[experiment]  the study of a `gadrl run FILE`, with [[task]]s, [[method]]s and optional [[sweep]]s\n");
    render_table(
        out,
        &schema,
        "ExperimentSection",
        &defaults_of::<ExperimentSection>(serde_json::json!({ "name": "" })),
    );
    out.push_str("[[task]]\n");
    render_table(out, &schema, "TaskSection", &serde_json::Map::new());
    out.push_str("[[method]]\n");
    render_table(out, &schema, "MethodSection", &serde_json::Map::new());
    out.push_str("  tune = { ... }\n");
    render_table(
        out,
        &schema,
        "MethodTune",
        &defaults_of::<MethodTune>(serde_json::json!({ "optimizer": { "type": "ga" } })),
    );
    out.push_str("[[sweep]]\n");
    render_table(out, &schema, "SweepSection", &serde_json::Map::new());
    out.push('\n');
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
