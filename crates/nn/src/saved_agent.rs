//! The file around every saved agent of gadrl's (PPO's and A2C's [`crate::OnPolicyAgent`],
//! DDPG's): one JSON object, written atomically, that opens with its `format` and
//! `agent_type` and is loaded only by an agent of that format and type. Each agent's own
//! struct says what else it holds (its config, its task's spec, its networks); how it is
//! written, read and told apart from another agent's file is here, once, so every agent
//! reports a file that does not fit in the same words.

use std::path::Path;

use gadrl_core::{write_atomic_with, AgentError};
use serde::de::DeserializeOwned;
use serde::Serialize;

/// A saved agent's struct: what it holds, and its `format` and `agent_type` fields.
pub trait SavedAgentFile: Serialize + DeserializeOwned {
    /// The file's `format` field (e.g. `gadrl-ppo/1`).
    fn format(&self) -> &str;
    /// The file's `agent_type` field (the registered agent type, e.g. `ppo`).
    fn agent_type(&self) -> &str;
}

/// Writes `saved` to `path` as JSON, atomically (never half a file); the error says where.
pub fn write_saved_agent<S: SavedAgentFile>(path: &Path, saved: &S) -> Result<(), AgentError> {
    let io = |e: std::io::Error| AgentError::Io {
        context: format!("saving the agent to {}", path.display()),
        source: e,
    };
    write_atomic_with(path, |w| {
        serde_json::to_writer(w, saved).map_err(std::io::Error::other)
    })
    .map_err(io)
}

/// Reads the saved agent at `path`, which must be of `format` and of type `agent_type`:
/// an unreadable file is an I/O error; one that does not parse, or is another format or
/// type, is [`AgentError::SavedAgent`] (what else must fit, the caller checks).
pub fn read_saved_agent<S: SavedAgentFile>(
    path: &Path,
    format: &str,
    agent_type: &str,
) -> Result<S, AgentError> {
    let bytes = std::fs::read(path).map_err(|e| AgentError::Io {
        context: format!("loading the agent from {}", path.display()),
        source: e,
    })?;
    let unfit = |reason: String| AgentError::SavedAgent {
        path: path.to_path_buf(),
        reason,
    };
    let saved: S = serde_json::from_slice(&bytes)
        .map_err(|e| unfit(format!("not a saved {agent_type} agent: {e}")))?;
    if saved.format() != format || saved.agent_type() != agent_type {
        return Err(unfit(format!(
            "format {} of type {}, expected {format} of type {agent_type}",
            saved.format(),
            saved.agent_type(),
        )));
    }
    Ok(saved)
}
