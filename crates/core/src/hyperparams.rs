//! Hyperparameters as dotted key paths into a config (`gamma`, `polyak`, `her.k`).

use std::fmt;

use serde::de::{DeserializeOwned, MapAccess, Visitor};
use serde::ser::SerializeMap;
use serde::{Deserialize, Deserializer, Serialize, Serializer};
use serde_json::Value;

/// Why hyperparameters could not be applied.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum HyperparamError {
    /// The key path names no field of the config.
    #[error("unknown key `{key}` (known here: {known})")]
    UnknownKey {
        /// The full dotted path.
        key: String,
        /// The fields that exist at the level where the path broke off.
        known: String,
    },
    /// The value does not fit the field.
    #[error("`{key}`: {message}")]
    Invalid {
        /// The full dotted path.
        key: String,
        /// What went wrong.
        message: String,
    },
}

/// An ordered list of (dotted key path, value). Order is kept: it is the search space's order.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Hyperparams(Vec<(String, Value)>);

impl<K: Into<String>, V: Into<Value>> FromIterator<(K, V)> for Hyperparams {
    /// Inserts each pair in order (a repeated key keeps its first place, last value).
    fn from_iter<I: IntoIterator<Item = (K, V)>>(pairs: I) -> Self {
        let mut hp = Hyperparams::new();
        for (k, v) in pairs {
            hp.insert(k, v);
        }
        hp
    }
}

impl Hyperparams {
    /// An empty set.
    pub fn new() -> Self {
        Self(Vec::new())
    }

    /// Sets `key` to `value`, replacing an earlier value of the same key in place.
    pub fn insert(&mut self, key: impl Into<String>, value: impl Into<Value>) {
        let key = key.into();
        let value = value.into();
        match self.0.iter_mut().find(|(k, _)| *k == key) {
            Some(slot) => slot.1 = value,
            None => self.0.push((key, value)),
        }
    }

    /// The value of `key`.
    pub fn get(&self, key: &str) -> Option<&Value> {
        self.0.iter().find(|(k, _)| k == key).map(|(_, v)| v)
    }

    /// The value of `key` as a number.
    pub fn get_f64(&self, key: &str) -> Option<f64> {
        self.get(key).and_then(Value::as_f64)
    }

    /// The entries in order.
    pub fn iter(&self) -> impl Iterator<Item = (&str, &Value)> {
        self.0.iter().map(|(k, v)| (k.as_str(), v))
    }

    /// Number of entries.
    pub fn len(&self) -> usize {
        self.0.len()
    }

    /// True when there are no entries.
    pub fn is_empty(&self) -> bool {
        self.0.is_empty()
    }

    /// Adds every entry of `other` (its values win).
    pub fn extend(&mut self, other: &Hyperparams) {
        for (k, v) in &other.0 {
            self.insert(k.clone(), v.clone());
        }
    }

    /// Parses `key=value` (as on the command line). The value is read as JSON when it parses
    /// (numbers, `true`, `"text"`), else taken as a plain string.
    pub fn parse_assignment(text: &str) -> Result<(String, Value), HyperparamError> {
        let Some((key, value)) = text.split_once('=') else {
            return Err(HyperparamError::Invalid {
                key: text.to_string(),
                message: "expected key=value".into(),
            });
        };
        let key = key.trim();
        if key.is_empty() {
            return Err(HyperparamError::Invalid {
                key: text.to_string(),
                message: "empty key".into(),
            });
        }
        let value = value.trim();
        let parsed = serde_json::from_str(value).unwrap_or_else(|_| Value::String(value.into()));
        Ok((key.to_string(), parsed))
    }

    /// Sets each key path inside a serialised config. Every path must name an existing field
    /// (the `type` tag of a plugin is not a hyperparameter); an integral number may set an
    /// integer field.
    pub fn apply_to_value(&self, target: &mut Value) -> Result<(), HyperparamError> {
        for (key, value) in &self.0 {
            // A preset picks the defaults of a config as it is read; set on a config already
            // read it would change the name and none of the values.
            if key == "preset" || key.ends_with(".preset") {
                return Err(HyperparamError::Invalid {
                    key: key.clone(),
                    message: "a preset is chosen where the config is written \
                              (`agent = { type = \"ddpg\", preset = \"sb3\" }`, or \
                              `gadrl train --set preset=sb3`), not by key path"
                        .into(),
                });
            }
            let slot = lookup_mut(target, key)?;
            *slot = coerce(key, slot, value)?;
        }
        Ok(())
    }

    /// Returns `config` with these hyperparameters applied, through its serialised form, so
    /// it works for any serde config, plugin trait objects included.
    pub fn apply<T: Serialize + DeserializeOwned>(&self, config: &T) -> Result<T, HyperparamError> {
        let mut value = serde_json::to_value(config).map_err(|e| HyperparamError::Invalid {
            key: String::new(),
            message: format!("config cannot be serialised: {e}"),
        })?;
        self.apply_to_value(&mut value)?;
        serde_json::from_value(value).map_err(|e| HyperparamError::Invalid {
            key: self.keys(),
            message: e.to_string(),
        })
    }

    fn keys(&self) -> String {
        self.0
            .iter()
            .map(|(k, _)| k.as_str())
            .collect::<Vec<_>>()
            .join(", ")
    }
}

fn lookup_mut<'a>(target: &'a mut Value, key: &str) -> Result<&'a mut Value, HyperparamError> {
    let mut node = target;
    for part in key.split('.') {
        let Value::Object(map) = node else {
            return Err(HyperparamError::UnknownKey {
                key: key.to_string(),
                known: "(not a table)".into(),
            });
        };
        if part == "type" || !map.contains_key(part) {
            let known = map
                .keys()
                .filter(|k| *k != "type")
                .map(String::as_str)
                .collect::<Vec<_>>()
                .join(", ");
            return Err(HyperparamError::UnknownKey {
                key: key.to_string(),
                known,
            });
        }
        node = map.get_mut(part).expect("checked above");
    }
    Ok(node)
}

fn coerce(key: &str, old: &Value, new: &Value) -> Result<Value, HyperparamError> {
    let invalid = |message: String| HyperparamError::Invalid {
        key: key.to_string(),
        message,
    };
    match (old, new) {
        (Value::Number(o), Value::Number(n)) if o.is_u64() || o.is_i64() => {
            if n.is_u64() || n.is_i64() {
                return Ok(new.clone());
            }
            let f = n.as_f64().unwrap_or(f64::NAN);
            if f.fract() != 0.0 || !f.is_finite() {
                return Err(invalid(format!("expects an integer, got {f}")));
            }
            if o.is_u64() && f >= 0.0 {
                Ok(Value::from(f as u64))
            } else {
                Ok(Value::from(f as i64))
            }
        }
        (Value::Number(_), Value::Number(_)) => Ok(new.clone()),
        (Value::Number(_), _) => Err(invalid(format!("expects a number, got {new}"))),
        (Value::Bool(_), Value::Bool(_)) => Ok(new.clone()),
        (Value::Bool(_), _) => Err(invalid(format!("expects true or false, got {new}"))),
        (Value::Object(_), v) if !v.is_object() => {
            Err(invalid("names a table; set one of its fields".into()))
        }
        _ => Ok(new.clone()),
    }
}

impl Serialize for Hyperparams {
    fn serialize<S: Serializer>(&self, serializer: S) -> Result<S::Ok, S::Error> {
        let mut map = serializer.serialize_map(Some(self.0.len()))?;
        for (k, v) in &self.0 {
            map.serialize_entry(k, v)?;
        }
        map.end()
    }
}

/// A table of values by dotted key path (`{ gamma = 0.98, "her.k" = 4 }`); which keys a
/// config takes is the config's to say.
impl schemars::JsonSchema for Hyperparams {
    fn schema_name() -> std::borrow::Cow<'static, str> {
        "Hyperparams".into()
    }

    fn json_schema(_: &mut schemars::SchemaGenerator) -> schemars::Schema {
        schemars::json_schema!({
            "type": "object",
            "description": "Values by dotted key path, e.g. `{ gamma = 0.98 }`."
        })
    }
}

impl<'de> Deserialize<'de> for Hyperparams {
    fn deserialize<D: Deserializer<'de>>(deserializer: D) -> Result<Self, D::Error> {
        struct OrderedMap;
        impl<'de> Visitor<'de> for OrderedMap {
            type Value = Hyperparams;
            fn expecting(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
                f.write_str("a table of key paths to values")
            }
            fn visit_map<A: MapAccess<'de>>(self, mut access: A) -> Result<Hyperparams, A::Error> {
                let mut hp = Hyperparams::new();
                while let Some((k, v)) = access.next_entry::<String, Value>()? {
                    hp.insert(k, v);
                }
                Ok(hp)
            }
        }
        deserializer.deserialize_map(OrderedMap)
    }
}

impl fmt::Display for Hyperparams {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        for (i, (k, v)) in self.0.iter().enumerate() {
            if i > 0 {
                f.write_str(", ")?;
            }
            write!(f, "{k}={v}")?;
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn collecting_pairs_keeps_their_order_and_a_repeated_key_its_place() {
        let hp: Hyperparams = [("gamma", 0.9), ("polyak", 0.5), ("gamma", 0.99)]
            .into_iter()
            .collect();
        let keys: Vec<&str> = hp.iter().map(|(k, _)| k).collect();
        assert_eq!(keys, ["gamma", "polyak"]);
        assert_eq!(hp.get_f64("gamma"), Some(0.99));
    }

    #[derive(Debug, Serialize, Deserialize, PartialEq)]
    #[serde(deny_unknown_fields)]
    struct Her {
        k: u32,
        strategy: String,
    }
    #[derive(Debug, Serialize, Deserialize, PartialEq)]
    #[serde(deny_unknown_fields)]
    struct Cfg {
        gamma: f64,
        batch_size: usize,
        her: Her,
    }

    fn cfg() -> Cfg {
        Cfg {
            gamma: 0.98,
            batch_size: 256,
            her: Her {
                k: 4,
                strategy: "future".into(),
            },
        }
    }

    #[test]
    fn dotted_paths_set_nested_fields_and_integers() {
        let mut hp = Hyperparams::new();
        hp.insert("gamma", 0.9);
        hp.insert("her.k", 8.0);
        hp.insert("her.strategy", "final");
        let out = hp.apply(&cfg()).unwrap();
        assert_eq!(out.gamma, 0.9);
        assert_eq!(out.her.k, 8);
        assert_eq!(out.her.strategy, "final");
        assert_eq!(out.batch_size, 256);
    }

    #[test]
    fn unknown_path_is_an_error_naming_it() {
        let mut hp = Hyperparams::new();
        hp.insert("her.kk", 1);
        let err = hp.apply(&cfg()).unwrap_err();
        assert!(matches!(&err, HyperparamError::UnknownKey { key, .. } if key == "her.kk"));
        assert!(err.to_string().contains("k, strategy"), "{err}");
    }

    #[test]
    fn non_integral_value_for_integer_field_is_rejected() {
        let mut hp = Hyperparams::new();
        hp.insert("batch_size", 10.5);
        assert!(hp.apply(&cfg()).is_err());
    }

    #[test]
    fn order_survives_serialisation() {
        let mut hp = Hyperparams::new();
        hp.insert("z", 1);
        hp.insert("a", 2);
        let text = serde_json::to_string(&hp).unwrap();
        assert_eq!(text, r#"{"z":1,"a":2}"#);
        let back: Hyperparams = serde_json::from_str(&text).unwrap();
        assert_eq!(back, hp);
    }

    #[test]
    fn assignments_parse_numbers_and_strings() {
        assert_eq!(
            Hyperparams::parse_assignment("gamma=0.5").unwrap(),
            ("gamma".into(), Value::from(0.5))
        );
        assert_eq!(
            Hyperparams::parse_assignment("her.strategy=final").unwrap(),
            ("her.strategy".into(), Value::from("final"))
        );
        assert!(Hyperparams::parse_assignment("novalue").is_err());
    }
}
