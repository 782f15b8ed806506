//! The deserialisation that starts from a preset ([`Preset`]: which library's DDPG a
//! config's defaults reproduce).
//!
//! A table `{ preset = "sb3", batch_size = 128 }` is read in three steps: the `preset` key
//! (default `baselines`) picks [`DdpgConfig::for_preset`]; its serialised fields are
//! overlaid by the table's keys (whole values: a table such as `her` replaces the preset's
//! `her`); the merged table is deserialised strictly, so an unknown key is an error, and an
//! error names the field it is about.

use std::marker::PhantomData;

use serde::de::Error as _;
use serde::{Deserialize, Deserializer};
use serde_json::{Map, Value};

use crate::config::{
    DdpgConfig, GradientSteps, HerConfig, Preset, Schedule, TrainFreqUnit, UpdateOrder, Variant,
};

impl<'de, V: Variant> Deserialize<'de> for DdpgConfig<V> {
    fn deserialize<D: Deserializer<'de>>(deserializer: D) -> Result<Self, D::Error> {
        let given = Map::<String, Value>::deserialize(deserializer)?;
        resolve(given).map_err(D::Error::custom)
    }
}

/// The config a table of given keys means: the preset's defaults, overlaid by the keys.
fn resolve<V: Variant>(given: Map<String, Value>) -> Result<DdpgConfig<V>, String> {
    let preset = match given.get("preset") {
        None => Preset::default(),
        Some(v) => Preset::deserialize(v).map_err(|e| format!("`preset`: {e}"))?,
    };
    let defaults = serde_json::to_value(DdpgConfig::<V>::for_preset(preset))
        .map_err(|e| format!("the {preset:?} defaults cannot be serialised: {e}"))?;
    let Value::Object(mut merged) = defaults else {
        return Err(format!("the {preset:?} defaults are not a table"));
    };
    for (key, value) in given {
        merged.insert(key, value);
    }
    let mut track = serde_path_to_error::Track::new();
    let tracked = serde_path_to_error::Deserializer::new(Value::Object(merged), &mut track);
    Strict::<V>::deserialize(tracked).map_err(|e| {
        let path = track.path().to_string();
        if path.is_empty() || path == "." {
            e.to_string()
        } else {
            format!("`{path}`: {e}")
        }
    })
}

/// The strict shape of a [`DdpgConfig`]: every field required, unknown keys rejected. A serde
/// "remote" mirror, so the derive builds a `DdpgConfig` field by field — a field added there
/// and not here does not compile.
#[derive(Deserialize)]
#[serde(remote = "DdpgConfig", deny_unknown_fields, bound = "")]
#[allow(dead_code)] // Only the derive reads it.
struct Strict<V: Variant> {
    preset: Preset,
    hidden: Vec<usize>,
    activation: gadrl_nn::Activation,
    actor_lr: f64,
    critic_lr: f64,
    polyak: f64,
    gamma: f64,
    batch_size: usize,
    n_batches: usize,
    rollout_batch_size: usize,
    n_cycles: Option<usize>,
    buffer_size: usize,
    action_l2: f64,
    max_u: Option<f64>,
    random_eps: f64,
    noise_eps: f64,
    her: HerConfig,
    workers: usize,
    clip_obs: f64,
    norm_eps: f64,
    norm_clip: f64,
    clip_return: Option<f64>,
    schedule: Schedule,
    learning_starts: usize,
    train_freq: usize,
    train_freq_unit: TrainFreqUnit,
    gradient_steps: GradientSteps,
    update_order: UpdateOrder,
    normalize: bool,
    clip_target: bool,
    init: gadrl_nn::Init,
    #[serde(skip)]
    variant: PhantomData<V>,
}
