//! Search-space presets and the `space = ...` config value.

use std::fmt;

use gadrl_core::{ConfigError, Hyperparams, ParamSpec, SearchSpace};
use serde::de::{self, SeqAccess, Visitor};
use serde::{Deserialize, Deserializer, Serialize, Serializer};

use crate::Decoding;

/// Names of the built-in spaces.
pub const PRESETS: [&str; 4] = ["paper6", "paper4", "paper2", "recommended"];

fn paper_param(key: &str) -> ParamSpec {
    ParamSpec::linear(key, 0.0, 0.999, 11, Some(0.001))
}

/// The paper's six hyperparameters in its order (polyak, gamma, critic_lr, actor_lr,
/// random_eps, noise_eps), each [0, 0.999] at 0.001, 11 bits: 66 bits.
pub fn paper6() -> SearchSpace {
    SearchSpace::new(
        [
            "polyak",
            "gamma",
            "critic_lr",
            "actor_lr",
            "random_eps",
            "noise_eps",
        ]
        .map(paper_param)
        .to_vec(),
    )
}

/// The original code's last variant: learning rates fixed at 0.001, the other four searched.
pub fn paper4() -> SearchSpace {
    let mut fixed = Hyperparams::new();
    fixed.insert("critic_lr", 0.001);
    fixed.insert("actor_lr", 0.001);
    SearchSpace {
        params: ["polyak", "gamma", "random_eps", "noise_eps"]
            .map(paper_param)
            .to_vec(),
        fixed,
    }
}

/// The paper's first experiment (its Figs. 3 and 4, FetchPush and FetchSlide): only τ and γ
/// (`polyak`, `gamma`) searched, as `paper4` decodes them; the learning rates fixed at 0.001
/// and the exploration rates left at the agent's own values ("the hyperparameters' original
/// values" the paper compares against).
pub fn paper2() -> SearchSpace {
    let mut fixed = Hyperparams::new();
    fixed.insert("critic_lr", 0.001);
    fixed.insert("actor_lr", 0.001);
    SearchSpace {
        params: ["polyak", "gamma"].map(paper_param).to_vec(),
        fixed,
    }
}

/// gadrl's default for new work: the six with ranges that all train, learning rates in log.
pub fn recommended() -> SearchSpace {
    SearchSpace::new(vec![
        ParamSpec::linear("polyak", 0.5, 0.999, 11, Some(0.001)),
        ParamSpec::linear("gamma", 0.9, 0.999, 11, Some(0.001)),
        ParamSpec::log("critic_lr", 1e-4, 1e-2, 11),
        ParamSpec::log("actor_lr", 1e-4, 1e-2, 11),
        ParamSpec::linear("random_eps", 0.0, 1.0, 11, Some(0.001)),
        ParamSpec::linear("noise_eps", 0.0, 1.0, 11, Some(0.001)),
    ])
}

/// `space = "paper6"` (a preset name) or `space = [{ key = "gamma", low = 0.9, high = 0.999 }]`.
#[derive(Debug, Clone, PartialEq)]
pub enum SpaceSpec {
    /// A preset by name.
    Named(String),
    /// An explicit list, in chromosome order.
    Params(Vec<ParamSpec>),
}

impl Default for SpaceSpec {
    fn default() -> Self {
        SpaceSpec::Named("paper6".into())
    }
}

impl SpaceSpec {
    /// The space and its default decoding (`binary` for every preset and list; the original
    /// code's `paper` decoding is opt-in with `encoding = "paper"`), checked.
    pub fn resolve(&self) -> Result<(SearchSpace, Decoding), ConfigError> {
        let (space, decoding) = match self {
            SpaceSpec::Named(name) => match name.as_str() {
                "paper6" => (paper6(), Decoding::Binary),
                "paper4" => (paper4(), Decoding::Binary),
                "paper2" => (paper2(), Decoding::Binary),
                "recommended" => (recommended(), Decoding::Binary),
                other => {
                    return Err(ConfigError::new(
                        "",
                        format!(
                            "unknown space `{other}`; expected one of {} or a list of parameters",
                            PRESETS.join(", ")
                        ),
                    ))
                }
            },
            SpaceSpec::Params(params) => (SearchSpace::new(params.clone()), Decoding::Binary),
        };
        space.validate()?;
        Ok((space, decoding))
    }
}

impl Serialize for SpaceSpec {
    fn serialize<S: Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        match self {
            SpaceSpec::Named(n) => s.serialize_str(n),
            SpaceSpec::Params(p) => p.serialize(s),
        }
    }
}

/// A preset's name or a list of parameters, as it deserialises.
impl schemars::JsonSchema for SpaceSpec {
    fn schema_name() -> std::borrow::Cow<'static, str> {
        "SpaceSpec".into()
    }

    fn json_schema(generator: &mut schemars::SchemaGenerator) -> schemars::Schema {
        let params = generator.subschema_for::<Vec<ParamSpec>>();
        schemars::json_schema!({
            "anyOf": [
                { "type": "string", "enum": PRESETS, "description": "A preset space by name." },
                params,
            ]
        })
    }
}

impl<'de> Deserialize<'de> for SpaceSpec {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        struct SpaceVisitor;
        impl<'de> Visitor<'de> for SpaceVisitor {
            type Value = SpaceSpec;
            fn expecting(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
                write!(
                    f,
                    "a preset name ({}) or a list of {{ key, low, high, bits, resolution, scale }}",
                    PRESETS.join(", ")
                )
            }
            fn visit_str<E: de::Error>(self, v: &str) -> Result<SpaceSpec, E> {
                Ok(SpaceSpec::Named(v.to_string()))
            }
            fn visit_seq<A: SeqAccess<'de>>(self, seq: A) -> Result<SpaceSpec, A::Error> {
                Vec::<ParamSpec>::deserialize(de::value::SeqAccessDeserializer::new(seq))
                    .map(SpaceSpec::Params)
            }
        }
        d.deserialize_any(SpaceVisitor)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn presets_have_the_documented_layouts() {
        assert_eq!(paper6().total_bits(), 66);
        assert_eq!(
            paper6().keys(),
            [
                "polyak",
                "gamma",
                "critic_lr",
                "actor_lr",
                "random_eps",
                "noise_eps"
            ]
        );
        assert_eq!(paper4().total_bits(), 44);
        assert_eq!(paper4().fixed.get_f64("actor_lr"), Some(0.001));
        assert_eq!(paper2().keys(), ["polyak", "gamma"]);
        assert_eq!(paper2().total_bits(), 22);
        assert_eq!(paper2().fixed.get_f64("critic_lr"), Some(0.001));
        assert_eq!(paper2().fixed.get_f64("random_eps"), None);
        assert_eq!(
            SpaceSpec::Named("paper2".into()).resolve().unwrap().0,
            paper2()
        );
        assert!(recommended().validate().is_ok());
        assert!(SpaceSpec::Named("nope".into()).resolve().is_err());
    }

    #[test]
    fn space_parses_from_a_name_or_a_list() {
        #[derive(Deserialize)]
        struct T {
            space: SpaceSpec,
        }
        let t: T = toml::from_str(r#"space = "paper4""#).unwrap();
        assert_eq!(t.space, SpaceSpec::Named("paper4".into()));
        let t: T =
            toml::from_str(r#"space = [{ key = "gamma", low = 0.9, high = 0.999, bits = 8 }]"#)
                .unwrap();
        let (space, decoding) = t.space.resolve().unwrap();
        assert_eq!((space.total_bits(), decoding), (8, Decoding::Binary));
        let bad = toml::from_str::<T>(r#"space = [{ key = "gamma", low = 0.9, hi = 1.0 }]"#);
        assert!(bad.is_err());
    }
}
