//! The MuJoCo backend end to end (feature `mujoco`): DDPG+HER learns the real FetchReach (on
//! the native library, the default bridge),
//! and a Python without the packages gives the clear error.
#![cfg(feature = "mujoco")]

use std::process::Command;

use gadrl::core::{StopRule, Trainer, TrainerConfig};
use gadrl::ddpg_her::DdpgHerConfig;
use gadrl::env_mujoco::MujocoFetchReachConfig;

#[test]
fn ddpg_her_defaults_reach_085_on_mujoco_fetch_reach_within_10_epochs() {
    let trainer = Trainer::new(TrainerConfig {
        max_epochs: 10,
        stop: StopRule::FirstReach { threshold: 0.85 },
        ..TrainerConfig::default()
    });
    let outcome = trainer
        .run(
            &MujocoFetchReachConfig::default(),
            &DdpgHerConfig::default(),
            0,
            None,
            &mut |r| {
                eprintln!(
                    "epoch {} success {:.2} ({:.1} s)",
                    r.epoch, r.test_success_rate, r.wall_s
                )
            },
        )
        .expect("trains");
    let reached = outcome
        .epochs_to_target
        .expect("reaches 0.85 within 10 epochs");
    assert!(reached <= 10);
}

#[test]
fn a_python_without_the_packages_exits_2_with_the_install_line() {
    let dir = tempfile::tempdir().unwrap();
    let venv = dir.path().join("bare");
    let made = Command::new("python3")
        .args(["-m", "venv", "--without-pip"])
        .arg(&venv)
        .status()
        .unwrap();
    assert!(made.success());
    let out = dir.path().join("results");
    let o = Command::new(env!("CARGO_BIN_EXE_gadrl"))
        .args([
            "train",
            "--task",
            "mujoco.fetch_reach",
            "--agent",
            "ddpg_her",
            "--out",
        ])
        .arg(&out)
        .env("GADRL_PYTHON", venv.join("bin/python"))
        .output()
        .unwrap();
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(2), "{err}");
    assert!(
        err.contains("pip install") && err.contains("mujoco==3.11.0"),
        "{err}"
    );
    assert!(!out.exists());
}

#[test]
fn golden_record_starts_where_the_python_fixture_does() {
    let dir = tempfile::tempdir().unwrap();
    let o = Command::new(env!("CARGO_BIN_EXE_gadrl"))
        .args([
            "golden",
            "record",
            "--task",
            "mujoco.fetch_reach",
            "--seeds",
            "0,1",
            "--out",
        ])
        .arg(dir.path())
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let read = |p: std::path::PathBuf| -> serde_json::Value {
        serde_json::from_str(&std::fs::read_to_string(p).unwrap()).unwrap()
    };
    let ours = read(dir.path().join("mujoco.fetch_reach.json"));
    let python = read(
        std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
            .join("crates/env-mujoco/tests/fixtures/fetch_reach.json"),
    );
    assert_eq!(ours["recorded_by"], "gadrl");
    for run in 0..2 {
        assert_eq!(ours["runs"][run]["steps"].as_array().unwrap().len(), 50);
        for key in ["observation", "desired_goal"] {
            let a = ours["runs"][run]["reset"][key].as_array().unwrap();
            let b = python["runs"][run]["reset"][key].as_array().unwrap();
            for (x, y) in a.iter().zip(b) {
                assert!(
                    (x.as_f64().unwrap() - y.as_f64().unwrap()).abs() < 1e-6,
                    "seed {run} {key}"
                );
            }
        }
    }
}

#[test]
fn golden_compare_finds_the_bridge_equal_to_the_python_fixture() {
    let fixture = std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("crates/env-mujoco/tests/fixtures/fetch_slide.json");
    let o = Command::new(env!("CARGO_BIN_EXE_gadrl"))
        .args([
            "golden",
            "compare",
            "--task",
            "mujoco.fetch_slide",
            "--fixture",
        ])
        .arg(&fixture)
        .output()
        .unwrap();
    let stdout = String::from_utf8_lossy(&o.stdout);
    assert!(
        o.status.success(),
        "{stdout}{}",
        String::from_utf8_lossy(&o.stderr)
    );
    assert!(
        stdout.contains("rewards equal 50/50, successes 50/50"),
        "{stdout}"
    );
    assert!(stdout.contains("equal within 1e-6"), "{stdout}");
    // The Python packages' import-time notice about tasks gadrl does not use is dropped.
    let stderr = String::from_utf8_lossy(&o.stderr);
    assert!(!stderr.contains("AdroitHand"), "{stderr}");
}

/// A missing MuJoCo library, or one of another version, stops the native bridge before
/// anything is written (exit 2), naming the fix; the Python bridge does not need it.
#[test]
fn a_missing_or_mismatched_mujoco_library_exits_2_naming_the_fix() {
    let dir = tempfile::tempdir().unwrap();
    let c = dir.path().join("fake.c");
    std::fs::write(&c, "int mj_version(void) { return 3012000; }\n").unwrap();
    let fake = dir.path().join("libmujoco.so.3.12.0");
    let built = Command::new("cc")
        .args(["-shared", "-fPIC", "-o"])
        .arg(&fake)
        .arg(&c)
        .status()
        .expect("a C compiler is installed");
    assert!(built.success());
    for (lib, needle) in [
        (dir.path().join("no-such-lib.so"), "cannot load"),
        (fake, "version 3.12.0"),
    ] {
        let out = dir.path().join("results");
        let o = Command::new(env!("CARGO_BIN_EXE_gadrl"))
            .args([
                "train",
                "--task",
                "mujoco.fetch_reach",
                "--agent",
                "ddpg_her",
                "--max-epochs",
                "1",
                "--out",
            ])
            .arg(&out)
            .env("GADRL_MUJOCO_LIB", &lib)
            .output()
            .unwrap();
        let err = String::from_utf8_lossy(&o.stderr);
        assert_eq!(o.status.code(), Some(2), "{err}");
        assert!(err.contains("bridge") && err.contains(needle), "{err}");
        assert!(!out.exists(), "{needle}: results were written");
    }
}

/// An agent trained on one bridge runs on the other: a DDPG+HER agent saved after a native
/// epoch acts greedily through the Python bridge and natively from the same seed, and the two
/// episodes are the same (observations to 1e-6, every success equal).
#[test]
fn a_saved_agent_runs_the_same_on_both_bridges() {
    use gadrl::core::{ActMode, EnvConfig};
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("results");
    let o = Command::new(env!("CARGO_BIN_EXE_gadrl"))
        .args([
            "train",
            "--task",
            "mujoco.fetch_reach",
            "--agent",
            "ddpg_her",
            "--max-epochs",
            "1",
            "--quiet",
            "--out",
        ])
        .arg(&out)
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let saved = out.join("ddpg_her/mujoco.fetch_reach/seed-0/agent.json");
    let episode = |bridge: &str| {
        let config: Box<dyn EnvConfig> = serde_json::from_value(serde_json::json!({
            "type": "mujoco.fetch_reach", "bridge": bridge
        }))
        .unwrap();
        let mut env = config.build(0).unwrap();
        let mut agent = gadrl::saved_agent::load(&saved, env.spec()).unwrap();
        let mut obs = env.reset(Some(5)).unwrap();
        let mut action = vec![0.0f32; env.spec().action_dim];
        let mut rows = Vec::new();
        loop {
            agent.act(&obs, ActMode::Greedy, &mut action).unwrap();
            let step = env.step(&action).unwrap();
            rows.push((step.obs.observation.clone(), step.is_success));
            obs = step.obs;
            if step.truncated || step.terminated {
                return rows;
            }
        }
    };
    let native = episode("native");
    let python = episode("python");
    assert_eq!(native.len(), python.len());
    for (t, ((a, sa), (b, sb))) in native.iter().zip(&python).enumerate() {
        assert_eq!(sa, sb, "success differs at step {t}");
        for (x, y) in a.iter().zip(b) {
            assert!((x - y).abs() <= 1e-6, "step {t}: {x} vs {y}");
        }
    }
}
