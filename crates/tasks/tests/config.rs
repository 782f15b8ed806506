use gadrl_core::{EnvConfig, EnvError, RewardKind};
use gadrl_tasks::{plugin_names, AuboReachRandomConfig, PointReachConfig};

fn json(config: &dyn EnvConfig) -> serde_json::Value {
    serde_json::to_value(config).unwrap()
}

#[test]
fn plugin_names_are_the_three_tasks() {
    assert_eq!(
        plugin_names(),
        &["point_reach", "aubo_reach", "aubo_reach_random"]
    );
}

#[test]
fn every_plugin_deserialises_from_its_type_alone() {
    for name in plugin_names() {
        let cfg: Box<dyn EnvConfig> = toml::from_str(&format!("type = \"{name}\"")).unwrap();
        cfg.validate().unwrap();
        assert_eq!(cfg.build(0).unwrap().spec().name, *name);
        let cfg: Box<dyn EnvConfig> =
            serde_json::from_str(&format!("{{\"type\": \"{name}\"}}")).unwrap();
        assert_eq!(cfg.build(0).unwrap().spec().name, *name);
    }
}

#[test]
fn toml_round_trip() {
    let cfg: Box<dyn EnvConfig> =
        toml::from_str("type = \"point_reach\"\nreward = \"dense\"\ndim = 2\n").unwrap();
    assert_eq!(
        json(cfg.as_ref()),
        serde_json::json!({"type": "point_reach", "reward": "dense", "dim": 2})
    );
    let text = toml::to_string(&cfg).unwrap();
    assert!(text.contains("type = \"point_reach\""), "{text}");
    let back: Box<dyn EnvConfig> = toml::from_str(&text).unwrap();
    assert_eq!(json(back.as_ref()), json(cfg.as_ref()));
    assert_eq!(back.build(0).unwrap().spec().obs_dim, 2);
}

#[test]
fn json_round_trip() {
    let cfg: Box<dyn EnvConfig> = Box::new(AuboReachRandomConfig {
        reward: RewardKind::Sparse,
    });
    let text = serde_json::to_string(&cfg).unwrap();
    assert_eq!(text, r#"{"type":"aubo_reach_random","reward":"sparse"}"#);
    let back: Box<dyn EnvConfig> = serde_json::from_str(&text).unwrap();
    assert_eq!(json(back.as_ref()), json(cfg.as_ref()));
    // Defaults fill missing fields.
    let cfg: Box<dyn EnvConfig> = serde_json::from_str(r#"{"type":"point_reach"}"#).unwrap();
    assert_eq!(
        json(cfg.as_ref()),
        serde_json::json!({"type": "point_reach", "reward": "sparse", "dim": 3})
    );
}

#[test]
fn unknown_fields_and_types_are_rejected() {
    let err = toml::from_str::<Box<dyn EnvConfig>>("type = \"point_reach\"\ndims = 2\n")
        .unwrap_err()
        .to_string();
    assert!(err.contains("dims"), "{err}");
    assert!(
        serde_json::from_str::<Box<dyn EnvConfig>>(r#"{"type":"aubo_reach","dim":3}"#).is_err()
    );
    assert!(serde_json::from_str::<Box<dyn EnvConfig>>(r#"{"type":"nope"}"#).is_err());
    assert!(
        serde_json::from_str::<Box<dyn EnvConfig>>(r#"{"type":"point_reach","reward":"x"}"#)
            .is_err()
    );
}

#[test]
fn validate_names_the_field() {
    for dim in [0, 65] {
        let cfg = PointReachConfig {
            dim,
            ..PointReachConfig::default()
        };
        let err = cfg.validate().unwrap_err();
        assert_eq!(err.path, "dim");
        match cfg.build(0).err() {
            Some(EnvError::Config(e)) => assert_eq!(e, err),
            other => panic!("expected a config error, got {other:?}"),
        }
    }
    for dim in [1, 64] {
        let cfg = PointReachConfig {
            dim,
            ..PointReachConfig::default()
        };
        assert!(cfg.validate().is_ok());
    }
}
