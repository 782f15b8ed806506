//! The JSON Schema of the experiment file and the tune file, derived from their types and
//! doc comments (`schemars`): editors that read JSON Schema (Taplo, Even Better TOML) check
//! and complete the files with it, and `gadrl list` prints the tables' fields from it.
//!
//! A plugin field (`agent`, `env`, `optimizer`, …) is a table with a `type` key whose other
//! keys depend on the type: its schema here is marked with [`PLUGIN_KEYWORD`] and the kind,
//! for the program that knows the registered plugins (the `gadrl` crate) to fill in.

use schemars::{JsonSchema, Schema, SchemaGenerator};

use crate::config::ExperimentFile;
use crate::tune_file::TuneFile;

/// The keyword that marks a plugin field's schema; its value is the plugin kind's name
/// (`task`, `agent`, `optimizer`, `fitness`, `objective`, `executor`).
pub const PLUGIN_KEYWORD: &str = "x-gadrl-plugin";

fn plugin(kind: &str, description: &str) -> Schema {
    schemars::json_schema!({
        "type": "object",
        "description": description,
        "required": ["type"],
        "properties": { "type": { "type": "string" } },
        PLUGIN_KEYWORD: kind,
    })
}

pub(crate) fn task(_: &mut SchemaGenerator) -> Schema {
    plugin(
        "task",
        "A [task] plugin: `{ type = \"rapier.fetch_push\", ... }`.",
    )
}

pub(crate) fn agent(_: &mut SchemaGenerator) -> Schema {
    plugin(
        "agent",
        "An [agent] plugin: `{ type = \"ddpg_her\", ... }`.",
    )
}

pub(crate) fn optimizer(_: &mut SchemaGenerator) -> Schema {
    plugin(
        "optimizer",
        "An [optimizer] plugin: `{ type = \"ga\", ... }`.",
    )
}

pub(crate) fn fitness(_: &mut SchemaGenerator) -> Schema {
    plugin(
        "fitness",
        "A [fitness] plugin: `{ type = \"inverse_epochs\" }`.",
    )
}

pub(crate) fn objective(_: &mut SchemaGenerator) -> Schema {
    plugin(
        "objective",
        "An [objective] plugin: `{ type = \"train\", ... }`.",
    )
}

pub(crate) fn executor(_: &mut SchemaGenerator) -> Schema {
    plugin(
        "executor",
        "An [executor] plugin: `{ type = \"slurm\", ... }`.",
    )
}

/// The schema of `T` as its files are read (defaults shown, draft-07 for the editors).
fn root_schema<T: JsonSchema>() -> Schema {
    schemars::generate::SchemaSettings::draft07()
        .for_deserialize()
        .into_generator()
        .into_root_schema_for::<T>()
}

/// The experiment file's (`gadrl run FILE`) schema, plugin fields marked.
pub fn experiment_file() -> Schema {
    root_schema::<ExperimentFile>()
}

/// The tune file's (`gadrl tune FILE`) schema, plugin fields marked.
pub fn tune_file() -> Schema {
    root_schema::<TuneFile>()
}
