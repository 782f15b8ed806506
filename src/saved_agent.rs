//! Loading an agent saved by `gadrl train` (`agent.json`) without knowing its type: the file
//! names its agent type and config, which build the agent for a task's spec before its
//! weights are read.

use std::path::Path;

use gadrl_core::{Agent, AgentConfig, EnvSpec};
use serde_json::Value;

/// The saved agent at `path`, built for `spec` and loaded. The error says what is wrong
/// with the file or why it does not fit the task.
pub fn load(path: &Path, spec: &EnvSpec) -> Result<Box<dyn Agent>, String> {
    let text = std::fs::read_to_string(path).map_err(|e| e.to_string())?;
    let saved: Value = serde_json::from_str(&text).map_err(|e| e.to_string())?;
    let kind = saved
        .get("agent_type")
        .and_then(Value::as_str)
        .ok_or("not a saved agent (no `agent_type`)")?;
    let mut config = saved.get("config").cloned().unwrap_or(Value::Null);
    let Value::Object(map) = &mut config else {
        return Err("not a saved agent (no `config` table)".into());
    };
    map.insert("type".into(), Value::String(kind.into()));
    let config: Box<dyn AgentConfig> = serde_json::from_value(config)
        .map_err(|e| format!("its config is not that of a `{kind}` agent, as it says: {e}"))?;
    let mut agent = config
        .build(spec, 0)
        .map_err(|e| format!("does not fit {}: {e}", spec.name))?;
    agent
        .load(path)
        .map_err(|e| format!("does not fit {}: {e}", spec.name))?;
    Ok(agent)
}
