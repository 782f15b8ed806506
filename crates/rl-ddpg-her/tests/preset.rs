//! The `sb3` preset: the defaults a `preset` key selects, keys beside it, strictness, the
//! exact round trip, key-path setting, and what the `steps` schedule rejects.

use gadrl_core::{AgentConfig, Hyperparams};
use gadrl_ddpg_her::{
    DdpgHerConfig, GradientSteps, HerStrategy, PlainDdpgConfig, Preset, Schedule, TrainFreqUnit,
    UpdateOrder,
};
use gadrl_nn::Init;
use serde::Deserialize;

/// A config file's `[agent]` table, read through the plugin registry as `gadrl` reads it.
#[derive(Deserialize)]
struct File {
    agent: Box<dyn AgentConfig>,
}

fn agent_json(toml_text: &str) -> Result<serde_json::Value, String> {
    let file: File = toml::from_str(toml_text).map_err(|e| e.to_string())?;
    serde_json::to_value(&file.agent).map_err(|e| e.to_string())
}

fn with_type(config: &PlainDdpgConfig) -> serde_json::Value {
    let mut v = serde_json::to_value(config).expect("serialises");
    if let serde_json::Value::Object(map) = &mut v {
        map.insert("type".into(), "ddpg".into());
    }
    v
}

#[test]
fn preset_sb3_gives_the_stable_baselines3_defaults() {
    let c: PlainDdpgConfig = toml::from_str(r#"preset = "sb3""#).expect("parses");
    assert_eq!(c.preset, Preset::Sb3);
    assert_eq!(c.hidden, vec![400, 300]);
    assert_eq!(c.activation, gadrl_nn::Activation::Relu);
    assert_eq!((c.actor_lr, c.critic_lr), (1e-3, 1e-3));
    assert_eq!((c.gamma, c.polyak), (0.99, 0.995));
    assert_eq!((c.batch_size, c.buffer_size), (256, 1_000_000));
    assert_eq!(c.schedule, Schedule::Steps);
    assert_eq!(
        (c.learning_starts, c.train_freq, c.gradient_steps),
        (100, 1, GradientSteps::Fixed(1))
    );
    assert_eq!(c.train_freq_unit, TrainFreqUnit::Step);
    assert_eq!(c.update_order, UpdateOrder::CriticFirst);
    assert_eq!((c.noise_eps, c.random_eps, c.action_l2), (0.1, 0.0, 0.0));
    assert!(!c.normalize && !c.clip_target);
    assert_eq!(c.init, Init::Torch {});
    assert_eq!(c.her.strategy, HerStrategy::None);
    assert_eq!(c, PlainDdpgConfig::sb3());
    c.validate().expect("the sb3 preset of ddpg is valid");
    assert_eq!(AgentConfig::n_envs(&c), 1);

    // No preset: baselines, today's defaults.
    let b: PlainDdpgConfig = toml::from_str("").expect("parses");
    assert_eq!(b, PlainDdpgConfig::default());
    assert_eq!(b.preset, Preset::Baselines);
    assert_eq!(b.schedule, Schedule::Cycles);
    assert!(b.normalize && b.clip_target);
    assert_eq!(b.init, Init::Xavier {});
    let named: PlainDdpgConfig = toml::from_str(r#"preset = "baselines""#).expect("parses");
    assert_eq!(named, b);
}

#[test]
fn keys_beside_the_preset_override_it_through_the_registry() {
    let got = agent_json(
        r#"
        [agent]
        type = "ddpg"
        preset = "sb3"
        batch_size = 128
        "#,
    )
    .expect("parses");
    let want = PlainDdpgConfig {
        batch_size: 128,
        ..PlainDdpgConfig::sb3()
    };
    assert_eq!(got, with_type(&want));

    // The same key beside the baselines preset overrides baselines' values.
    let got = agent_json("[agent]\ntype = \"ddpg\"\nbatch_size = 128\n").expect("parses");
    let want = PlainDdpgConfig {
        batch_size: 128,
        ..PlainDdpgConfig::default()
    };
    assert_eq!(got, with_type(&want));
}

#[test]
fn unknown_keys_wrong_types_and_unknown_presets_are_errors_naming_the_key() {
    let err = agent_json("[agent]\ntype = \"ddpg\"\npreset = \"sb3\"\nbatch_sise = 128\n")
        .expect_err("unknown key");
    assert!(err.contains("batch_sise"), "{err}");
    let err = toml::from_str::<PlainDdpgConfig>("preset = \"sb3\"\nlearning_starts = \"x\"")
        .expect_err("wrong type")
        .to_string();
    assert!(err.contains("`learning_starts`"), "{err}");
    let err = toml::from_str::<PlainDdpgConfig>("preset = \"sb3\"\nher = { k = 2.0 }")
        .expect_err("incomplete table")
        .to_string();
    assert!(err.contains("`her`") && err.contains("strategy"), "{err}");
    let err = toml::from_str::<PlainDdpgConfig>("preset = \"tf2\"")
        .expect_err("unknown preset")
        .to_string();
    assert!(err.contains("`preset`") && err.contains("tf2"), "{err}");
}

#[test]
fn serialising_then_deserialising_gives_the_same_config() {
    let changed = PlainDdpgConfig {
        batch_size: 64,
        learning_starts: 7,
        train_freq: 3,
        gradient_steps: GradientSteps::Fixed(2),
        normalize: true,
        init: Init::Orthogonal {
            hidden_gain: 1.5,
            output_gain: 0.25,
        },
        max_u: Some(0.5),
        ..PlainDdpgConfig::sb3()
    };
    let her_steps = DdpgHerConfig {
        schedule: Schedule::Steps,
        clip_target: false,
        ..DdpgHerConfig::default()
    };
    for json in [
        serde_json::to_string(&changed).expect("serialises"),
        serde_json::to_string(&PlainDdpgConfig::sb3()).expect("serialises"),
        serde_json::to_string(&PlainDdpgConfig::default()).expect("serialises"),
    ] {
        let back: PlainDdpgConfig = serde_json::from_str(&json).expect("deserialises");
        assert_eq!(serde_json::to_string(&back).expect("serialises"), json);
    }
    let back: PlainDdpgConfig =
        serde_json::from_value(serde_json::to_value(&changed).expect("json")).expect("back");
    assert_eq!(back, changed);
    let back: DdpgHerConfig =
        serde_json::from_value(serde_json::to_value(&her_steps).expect("json")).expect("back");
    assert_eq!(back, her_steps);
    let json = serde_json::to_value(&changed).expect("json");
    assert_eq!(json["preset"], "sb3");
    assert_eq!(json["schedule"], "steps");
}

#[test]
fn every_new_field_is_settable_by_key_path() {
    let hp: Hyperparams = [
        ("learning_starts", serde_json::json!(5)),
        ("train_freq", serde_json::json!(2)),
        ("gradient_steps", serde_json::json!(3)),
        ("normalize", serde_json::json!(true)),
        ("clip_target", serde_json::json!(true)),
        ("schedule", serde_json::json!("cycles")),
        ("init.kind", serde_json::json!("xavier")),
    ]
    .into_iter()
    .collect();
    let set = hp.apply(&PlainDdpgConfig::sb3()).expect("applies");
    let want = PlainDdpgConfig {
        learning_starts: 5,
        train_freq: 2,
        gradient_steps: GradientSteps::Fixed(3),
        normalize: true,
        clip_target: true,
        schedule: Schedule::Cycles,
        init: Init::Xavier {},
        ..PlainDdpgConfig::sb3()
    };
    assert_eq!(set, want);
    // Applying nothing changes nothing (the preset does not reset set fields).
    let tuned = PlainDdpgConfig {
        gamma: 0.9,
        ..PlainDdpgConfig::sb3()
    };
    assert_eq!(Hyperparams::new().apply(&tuned).expect("applies"), tuned);
}

#[test]
fn ddpg_her_with_the_sb3_preset_is_a_config_error_at_preset() {
    let c: DdpgHerConfig = toml::from_str(r#"preset = "sb3""#).expect("parses");
    assert_eq!(c.her.strategy, HerStrategy::Future);
    let err = c.validate().expect_err("sb3 has no HER");
    assert_eq!(err.path, "preset");
    assert!(err.message.contains("type = \"ddpg\""), "{}", err.message);
    assert_eq!(
        DdpgHerConfig::sb3().validate().map_err(|e| e.path),
        Err("preset".into())
    );

    // Without relabelling it is plain DDPG, and valid.
    let c: DdpgHerConfig =
        toml::from_str("preset = \"sb3\"\nher = { strategy = \"none\", k = 4.0 }").expect("parses");
    c.validate().expect("no HER, valid");

    // The steps schedule chosen beside baselines' HER: the error is at `schedule`.
    let c: DdpgHerConfig = toml::from_str(r#"schedule = "steps""#).expect("parses");
    assert_eq!(c.validate().map_err(|e| e.path), Err("schedule".into()));
}

#[test]
fn the_steps_schedule_checks_its_counts_and_workers() {
    for (key, c) in [
        (
            "train_freq",
            PlainDdpgConfig {
                train_freq: 0,
                ..PlainDdpgConfig::sb3()
            },
        ),
        (
            "gradient_steps",
            PlainDdpgConfig {
                gradient_steps: GradientSteps::Fixed(0),
                ..PlainDdpgConfig::sb3()
            },
        ),
        (
            "workers",
            PlainDdpgConfig {
                workers: 2,
                ..PlainDdpgConfig::sb3()
            },
        ),
    ] {
        assert_eq!(c.validate().map_err(|e| e.path), Err(key.to_string()));
    }
    // learning_starts 0 is SB3's "learn from the first step".
    PlainDdpgConfig {
        learning_starts: 0,
        ..PlainDdpgConfig::sb3()
    }
    .validate()
    .expect("valid");
}
