//! `gadrl schema`: the JSON Schema of the experiment and tune files with this build's plugins
//! filled in, for editors to check and complete the files (Taplo / Even Better TOML read a
//! `#:schema ./experiment.schema.json` line at the top of a TOML file).
//!
//! The files' own tables come from their types and doc comments ([`gadrl_study::schema`]); a
//! plugin field there is marked with its kind, and is replaced here by a reference to one
//! definition per kind: a table whose `type` is one of the registered plugins, each plugin's
//! fields with its default (and, for a `null` default, what it means). A plugin's fields are
//! described by their defaults only: plugins are open (a crate of yours registers its own), so
//! their field types are read off the defaults.

use gadrl_core::PluginKind;
use gadrl_study::schema::PLUGIN_KEYWORD;
use serde_json::{json, Map, Value};

use crate::registry::{plugins, PluginInfo};

/// Which file a schema describes.
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum SchemaFile {
    /// The experiment file of `gadrl run FILE`.
    Experiment,
    /// The tune file of `gadrl tune FILE`.
    Tune,
}

/// The schema of `file` as JSON, plugin fields resolved against this build's registry.
pub fn schema(file: SchemaFile) -> Value {
    let schema = match file {
        SchemaFile::Experiment => gadrl_study::schema::experiment_file(),
        SchemaFile::Tune => gadrl_study::schema::tune_file(),
    };
    let mut value = schema.to_value();
    let mut kinds = Vec::new();
    resolve_plugins(&mut value, &mut kinds);
    if let Some(root) = value.as_object_mut() {
        let definitions = root
            .entry("definitions")
            .or_insert_with(|| Value::Object(Map::new()));
        if let Some(definitions) = definitions.as_object_mut() {
            let all = plugins();
            for kind in PluginKind::ALL {
                if kinds.contains(&kind) {
                    definitions.insert(definition_name(kind), kind_schema(kind, &all));
                }
            }
        }
    }
    value
}

fn definition_name(kind: PluginKind) -> String {
    format!("{}-plugin", kind.name())
}

/// Replaces every marked plugin field by a reference to its kind's definition (keeping the
/// field's own description), noting the kinds met.
fn resolve_plugins(value: &mut Value, kinds: &mut Vec<PluginKind>) {
    match value {
        Value::Object(map) => {
            let kind = map
                .get(PLUGIN_KEYWORD)
                .and_then(Value::as_str)
                .and_then(|k| PluginKind::ALL.into_iter().find(|kind| kind.name() == k));
            if let Some(kind) = kind {
                if !kinds.contains(&kind) {
                    kinds.push(kind);
                }
                let mut field = Map::new();
                if let Some(description) = map.get("description") {
                    field.insert("description".into(), description.clone());
                }
                field.insert(
                    "allOf".into(),
                    json!([{ "$ref": format!("#/definitions/{}", definition_name(kind)) }]),
                );
                *map = field;
                return;
            }
            for v in map.values_mut() {
                resolve_plugins(v, kinds);
            }
        }
        Value::Array(items) => items.iter_mut().for_each(|v| resolve_plugins(v, kinds)),
        _ => {}
    }
}

/// A plugin table of `kind`: its `type` one of the registered names, and for each type its
/// fields (unknown fields are errors, as the configs read them).
fn kind_schema(kind: PluginKind, all: &[PluginInfo]) -> Value {
    let of_kind: Vec<&PluginInfo> = all.iter().filter(|p| p.kind == kind).collect();
    let names: Vec<&str> = of_kind.iter().map(|p| p.name.as_str()).collect();
    let variants: Vec<Value> = of_kind.iter().map(|p| plugin_schema(p)).collect();
    json!({
        "description": format!("A [{}] plugin: `type` and its fields (`gadrl list`).", kind.name()),
        "type": "object",
        "required": ["type"],
        "properties": { "type": { "type": "string", "enum": names } },
        "oneOf": variants,
    })
}

fn plugin_schema(p: &PluginInfo) -> Value {
    let mut properties = Map::new();
    properties.insert("type".into(), json!({ "const": p.name }));
    for (key, default) in &p.defaults {
        properties.insert(key.clone(), field_schema(default, p.null_meaning(key)));
    }
    let mut required = vec![Value::String("type".into())];
    required.extend(p.required.iter().map(|r| Value::String((*r).into())));
    json!({
        "description": p.summary,
        "properties": properties,
        "required": required,
        "additionalProperties": false,
    })
}

/// A plugin field's schema from its default: the default's JSON type (an integer default
/// takes integers, a fractional one any number), the default itself, and what `null` means.
fn field_schema(default: &Value, null_meaning: Option<&str>) -> Value {
    let mut field = Map::new();
    let ty = match default {
        Value::Bool(_) => Some("boolean"),
        Value::Number(n) if n.is_f64() => Some("number"),
        Value::Number(_) => Some("integer"),
        Value::String(_) => Some("string"),
        Value::Array(_) => Some("array"),
        Value::Object(_) => Some("object"),
        Value::Null => None,
    };
    if let Some(ty) = ty {
        field.insert("type".into(), Value::String(ty.into()));
    }
    field.insert("default".into(), default.clone());
    if let (Value::Null, Some(meaning)) = (default, null_meaning) {
        field.insert(
            "description".into(),
            Value::String(format!("default: {meaning}")),
        );
    }
    Value::Object(field)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Follows a `#/definitions/<name>` reference.
    fn definition<'a>(schema: &'a Value, name: &str) -> &'a Value {
        &schema["definitions"][name]
    }

    #[test]
    fn plugin_fields_refer_to_every_registered_plugin_of_their_kind() {
        let schema = schema(SchemaFile::Experiment);
        let text = schema.to_string();
        assert!(!text.contains(PLUGIN_KEYWORD), "an unresolved plugin field");
        let agent = &definition(&schema, "MethodSection")["properties"]["agent"];
        assert_eq!(
            agent["allOf"][0]["$ref"],
            Value::String("#/definitions/agent-plugin".into())
        );
        let agents = definition(&schema, "agent-plugin");
        let names = agents["properties"]["type"]["enum"].as_array().unwrap();
        for name in ["ddpg_her", "ddpg", "ppo", "a2c"] {
            assert!(names.contains(&Value::String(name.into())), "{name}");
        }
        let ddpg = agents["oneOf"]
            .as_array()
            .unwrap()
            .iter()
            .find(|v| v["properties"]["type"]["const"] == "ddpg_her")
            .unwrap();
        assert_eq!(ddpg["properties"]["polyak"]["type"], "number");
        assert_eq!(ddpg["additionalProperties"], false);
        // A null default says what it means.
        assert!(ddpg["properties"]["clip_return"]["description"]
            .as_str()
            .is_some_and(|d| d.contains("1 / (1 − gamma)")));
    }

    #[test]
    fn the_files_own_fields_carry_their_doc_comments_and_defaults() {
        let schema = schema(SchemaFile::Tune);
        let tune = definition(&schema, "TuneSection");
        assert_eq!(tune["properties"]["max_epochs"]["default"], 50);
        assert!(tune["properties"]["keep_top"]["description"]
            .as_str()
            .is_some_and(|d| d.contains("prun")));
        assert!(schema["definitions"]["objective-plugin"].is_object());
        assert_eq!(schema["required"], json!(["tune", "objective"]));
    }
}
