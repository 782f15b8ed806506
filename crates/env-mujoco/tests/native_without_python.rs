//! The native bridge never starts the embedded interpreter: every task validated, built, reset
//! and stepped natively leaves Python uninitialised (checked in a build with the feature
//! `python`, where pyo3 could start it). In a build without the feature, asking for the
//! Python bridge is a config error that names the feature, from a config and from an env's
//! constructor alike.

use gadrl_core::EnvConfig;

fn config(task: &str, bridge: &str) -> Box<dyn EnvConfig> {
    serde_json::from_value(serde_json::json!({ "type": task, "bridge": bridge })).unwrap()
}

#[test]
fn native_envs_never_start_the_embedded_interpreter() {
    for task in gadrl_env_mujoco::plugin_names() {
        let config = config(task, "native");
        config.validate().unwrap();
        let mut env = config.build(0).unwrap();
        let dim = env.spec().action_dim;
        env.reset(Some(1)).unwrap();
        env.step(&vec![0.1; dim]).unwrap();
    }
    assert!(gadrl_env_mujoco::Bridge::Native.is_available());
    #[cfg(feature = "python")]
    {
        assert!(gadrl_env_mujoco::Bridge::Python.is_available());
        // SAFETY: Py_IsInitialized may be called before the interpreter is initialised.
        let started = unsafe { pyo3::ffi::Py_IsInitialized() };
        assert_eq!(started, 0, "a native env started the embedded interpreter");
    }
}

#[cfg(not(feature = "python"))]
#[test]
fn the_python_bridge_without_the_feature_is_a_config_error_naming_it() {
    use gadrl_core::EnvError;
    use gadrl_env_mujoco::{AuboDynamicEnv, Bridge, DoorEnv, FetchEnv};
    assert!(!Bridge::Python.is_available());
    let named = |e: &gadrl_core::ConfigError| {
        e.path == "bridge" && e.message.contains("cargo feature `python`")
    };
    for task in gadrl_env_mujoco::plugin_names() {
        let config = config(task, "python");
        let err = config
            .validate()
            .expect_err("no Python bridge in this build");
        assert!(named(&err), "{task}: {err}");
        match config.build(0) {
            Err(EnvError::Config(e)) => assert_eq!(e, err, "{task}"),
            Err(other) => panic!("{task}: {other}"),
            Ok(_) => panic!("{task}: built on a bridge this build lacks"),
        }
    }
    let python = gadrl_env_mujoco::python::interpreter(None);
    let reward = gadrl_core::RewardKind::Sparse;
    let kind = gadrl_tasks::FetchKind::Reach;
    let errors = [
        FetchEnv::on(Bridge::Python, kind, reward, &python, kind.name()).err(),
        DoorEnv::on(
            Bridge::Python,
            gadrl_tasks::door::DoorTask::Open,
            reward,
            &python,
            0,
        )
        .err(),
        AuboDynamicEnv::on(Bridge::Python, reward, &python, 0).err(),
    ];
    for err in errors {
        assert!(
            matches!(&err, Some(EnvError::Config(e)) if named(e)),
            "{err:?}"
        );
    }
}
