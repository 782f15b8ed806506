//! `gadrl schema`'s JSON Schema accepts every config the repository ships and rejects a typo
//! in a key or a plugin type: checked by a small validator of the keywords the schema uses
//! (`$ref`, `allOf`, `anyOf`, `oneOf`, `type`, `properties`, `required`,
//! `additionalProperties: false`, `items`, `enum`, `const`).

use std::path::Path;

use gadrl::schema::{schema, SchemaFile};
use serde_json::Value;

/// Why `value` does not match `schema` (at `path`), or `None`.
fn violation(root: &Value, schema: &Value, value: &Value, path: &str) -> Option<String> {
    if let Some(reference) = schema.get("$ref").and_then(Value::as_str) {
        let name = reference.trim_start_matches("#/definitions/");
        return violation(root, &root["definitions"][name], value, path);
    }
    for s in schema
        .get("allOf")
        .and_then(Value::as_array)
        .into_iter()
        .flatten()
    {
        if let Some(v) = violation(root, s, value, path) {
            return Some(v);
        }
    }
    for keyword in ["anyOf", "oneOf"] {
        if let Some(options) = schema.get(keyword).and_then(Value::as_array) {
            let failures: Vec<String> = options
                .iter()
                .filter_map(|s| violation(root, s, value, path))
                .collect();
            if failures.len() == options.len() {
                return Some(format!("{path}: matches no {keyword} option: {failures:?}"));
            }
        }
    }
    if let Some(ty) = schema.get("type").and_then(Value::as_str) {
        let ok = match ty {
            "object" => value.is_object(),
            "array" => value.is_array(),
            "string" => value.is_string(),
            "boolean" => value.is_boolean(),
            "integer" => value.is_i64() || value.is_u64(),
            "number" => value.is_number(),
            _ => true,
        };
        if !ok {
            return Some(format!("{path}: not {ty}: {value}"));
        }
    }
    if let Some(allowed) = schema.get("enum").and_then(Value::as_array) {
        if !allowed.contains(value) {
            return Some(format!("{path}: {value} is not one of {allowed:?}"));
        }
    }
    if let Some(c) = schema.get("const") {
        if c != value {
            return Some(format!("{path}: {value} is not {c}"));
        }
    }
    if let (Some(items), Some(values)) = (schema.get("items"), value.as_array()) {
        for (i, v) in values.iter().enumerate() {
            if let Some(e) = violation(root, items, v, &format!("{path}[{i}]")) {
                return Some(e);
            }
        }
    }
    if let Some(object) = value.as_object() {
        let properties = schema.get("properties").and_then(Value::as_object);
        for key in schema
            .get("required")
            .and_then(Value::as_array)
            .into_iter()
            .flatten()
        {
            if !object.contains_key(key.as_str().unwrap_or("")) {
                return Some(format!("{path}: lacks {key}"));
            }
        }
        for (key, v) in object {
            match properties.and_then(|p| p.get(key)) {
                Some(s) => {
                    if let Some(e) = violation(root, s, v, &format!("{path}.{key}")) {
                        return Some(e);
                    }
                }
                None if schema.get("additionalProperties") == Some(&Value::Bool(false)) => {
                    return Some(format!("{path}: unknown key `{key}`"));
                }
                None => {}
            }
        }
    }
    None
}

fn toml_as_json(path: &Path) -> Value {
    let text = std::fs::read_to_string(path).unwrap();
    let value: toml::Value = toml::from_str(&text).unwrap();
    serde_json::to_value(value).unwrap()
}

fn check(file: SchemaFile, value: &Value) -> Option<String> {
    let schema = schema(file);
    violation(&schema, &schema, value, "")
}

fn shipped_configs() -> Vec<std::path::PathBuf> {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let mut files = Vec::new();
    for dir in ["configs", "tests/fixtures"] {
        for entry in std::fs::read_dir(root.join(dir)).unwrap() {
            let path = entry.unwrap().path();
            if path.extension().is_some_and(|e| e == "toml") {
                files.push(path);
            }
        }
    }
    files.sort();
    files
}

#[test]
fn every_shipped_config_matches_its_schema() {
    let mut checked = 0;
    for path in shipped_configs() {
        let value = toml_as_json(&path);
        let file = if value.get("experiment").is_some() {
            SchemaFile::Experiment
        } else {
            SchemaFile::Tune
        };
        // A config of the MuJoCo backend names types this build may lack.
        if !cfg!(feature = "mujoco") && value.to_string().contains("\"mujoco.") {
            continue;
        }
        if let Some(e) = check(file, &value) {
            panic!("{}: {e}", path.display());
        }
        checked += 1;
    }
    assert!(checked >= 10, "only {checked} configs checked");
}

#[test]
fn a_typo_in_a_key_or_a_plugin_type_is_caught() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let study = toml_as_json(&root.join("tests/fixtures/tiny-study.toml"));
    assert_eq!(check(SchemaFile::Experiment, &study), None);

    let mut typo = study.clone();
    typo["experiment"]["seed"] = Value::from(3);
    let e = check(SchemaFile::Experiment, &typo).unwrap();
    assert!(e.contains("unknown key `seed`"), "{e}");

    let mut agent = study.clone();
    agent["method"][0]["agent"]["type"] = Value::from("ddpg_hr");
    assert!(check(SchemaFile::Experiment, &agent).is_some());

    let mut field = study.clone();
    field["method"][0]["agent"]["polyakk"] = Value::from(0.9);
    assert!(check(SchemaFile::Experiment, &field).is_some());

    let tune = toml_as_json(&root.join("configs/synthetic-ga.toml"));
    assert_eq!(check(SchemaFile::Tune, &tune), None);
    let mut bad = tune.clone();
    bad["tune"]["max_epochs"] = Value::from("fifty");
    let e = check(SchemaFile::Tune, &bad).unwrap();
    assert!(e.contains(".tune.max_epochs"), "{e}");
}
