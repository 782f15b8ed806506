//! Tasks by name: the registry's tasks this package offers, their configs built from keyword
//! fields with errors naming the field, and their scripted experts.

use gadrl::registry::{plugins, PluginKind};
use gadrl_core::{EnvConfig, Obs};
use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;
use serde_json::{json, Map, Value};

use crate::bytes::f32s;
use crate::errors::{config_error, from_config, from_env};

/// The tasks offered to Python: every registered task but the MuJoCo backend's (which needs
/// an interpreter of its own), as `(name, summary, fields with defaults)`.
fn offered() -> Vec<(String, &'static str, Map<String, Value>)> {
    plugins()
        .into_iter()
        .filter(|p| p.kind == PluginKind::Task && !p.name.starts_with("mujoco."))
        .map(|p| (p.name, p.summary, p.defaults))
        .collect()
}

/// The offered tasks as JSON: `[{"name", "summary", "fields", "obs_dim", "goal_dim",
/// "action_dim", "max_episode_steps", "renders"}]`, each task built once with its defaults
/// to read its spec.
#[pyfunction]
pub(crate) fn tasks(py: Python<'_>) -> PyResult<String> {
    let mut list = Vec::new();
    for (name, summary, fields) in offered() {
        let config = task_config(py, &name, "{}")?;
        let env = config.build(0).map_err(|e| from_env(py, e))?;
        let spec = env.spec();
        list.push(json!({
            "name": name,
            "summary": summary,
            "fields": fields,
            "obs_dim": spec.obs_dim,
            "goal_dim": spec.goal_dim,
            "action_dim": spec.action_dim,
            "max_episode_steps": spec.max_episode_steps,
            "renders": env.scene().is_some(),
        }));
    }
    Ok(Value::Array(list).to_string())
}

/// The config of task `task` with the fields of `fields_json` (a JSON object), checked: an
/// unknown task, an unknown field, a value of the wrong type and a value out of range are
/// each a `ConfigError` naming the key.
pub(crate) fn task_config(
    py: Python<'_>,
    task: &str,
    fields_json: &str,
) -> PyResult<Box<dyn EnvConfig>> {
    let all = offered();
    let Some((_, _, defaults)) = all.iter().find(|(name, _, _)| name == task) else {
        let names: Vec<&str> = all.iter().map(|(n, _, _)| n.as_str()).collect();
        let hint = if task.starts_with("mujoco.") {
            " (the MuJoCo backend's tasks are the CLI's, built with --features mujoco)"
        } else {
            ""
        };
        return Err(config_error(
            py,
            "task",
            format!(
                "unknown task `{task}`{hint}; expected one of {}",
                names.join(", ")
            ),
        ));
    };
    let fields: Map<String, Value> = match serde_json::from_str(fields_json) {
        Ok(Value::Object(map)) => map,
        Ok(_) => {
            return Err(PyValueError::new_err(
                "task fields must be keyword arguments",
            ))
        }
        Err(e) => {
            return Err(config_error(
                py,
                "",
                format!("task fields are not plain numbers, strings, booleans and lists: {e}"),
            ))
        }
    };
    for key in fields.keys() {
        if !defaults.contains_key(key) {
            let known: Vec<&str> = defaults.keys().map(String::as_str).collect();
            return Err(config_error(
                py,
                key,
                format!(
                    "`{task}` has no field `{key}`; its fields are {}",
                    if known.is_empty() {
                        "none".to_string()
                    } else {
                        known.join(", ")
                    }
                ),
            ));
        }
    }
    let parse = |fields: &Map<String, Value>| {
        let mut object = fields.clone();
        object.insert("type".into(), Value::String(task.into()));
        serde_json::from_value::<Box<dyn EnvConfig>>(Value::Object(object))
    };
    let config = match parse(&fields) {
        Ok(config) => config,
        Err(e) => {
            // The tagged plugin hides the path: find the field at fault one at a time.
            for (key, value) in &fields {
                let one = Map::from_iter([(key.clone(), value.clone())]);
                if let Err(e) = parse(&one) {
                    return Err(config_error(py, key, e));
                }
            }
            return Err(config_error(py, "", e));
        }
    };
    config.validate().map_err(|e| from_config(py, &e))?;
    Ok(config)
}

/// The action the scripted expert of `task` takes for an observation given as float32 bytes.
#[pyfunction]
pub(crate) fn expert_action(
    task: &str,
    observation: &[u8],
    achieved_goal: &[u8],
    desired_goal: &[u8],
) -> PyResult<Vec<f32>> {
    let Some(expert) = gadrl_tasks::expert::for_task(task) else {
        return Err(PyValueError::new_err(format!(
            "task `{task}` has no scripted expert"
        )));
    };
    let obs = Obs {
        observation: f32s(observation, "observation")?,
        achieved_goal: f32s(achieved_goal, "achieved_goal")?,
        desired_goal: f32s(desired_goal, "desired_goal")?,
    };
    Ok(expert(&obs))
}
