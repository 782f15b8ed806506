//! The workspace's architecture, read off its manifests (`cargo metadata`): which of our
//! crates each may depend on. Core depends on nothing of ours; optimizers, backends and the
//! cluster executor on core (backends also on the shared task specs); algorithms on core and
//! nn, never on each other; the study runner on core and the optimizers' encodings, the report
//! on the study and core — neither on an agent or a backend, and never the study on the report.
//! Dev-dependencies (test-only links) are not counted. MuJoCo's Python bridge is a feature:
//! a native-only build of the backend has no pyo3 in its tree.

use std::collections::{BTreeMap, BTreeSet};
use std::process::Command;

use serde_json::Value;

fn cargo() -> Command {
    let mut c = Command::new(env!("CARGO"));
    c.current_dir(env!("CARGO_MANIFEST_DIR"));
    c
}

fn metadata() -> Value {
    let out = cargo()
        .args([
            "metadata",
            "--format-version",
            "1",
            "--no-deps",
            "--offline",
        ])
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    serde_json::from_slice(&out.stdout).unwrap()
}

/// Each workspace crate's normal (non-dev, non-build) dependencies among our crates.
fn our_edges(meta: &Value) -> BTreeMap<String, BTreeSet<String>> {
    meta["packages"]
        .as_array()
        .unwrap()
        .iter()
        .map(|p| {
            let deps = p["dependencies"]
                .as_array()
                .unwrap()
                .iter()
                .filter(|d| d["kind"].is_null())
                .filter_map(|d| d["name"].as_str())
                .filter(|n| n.starts_with("gadrl"))
                .map(String::from)
                .collect();
            (p["name"].as_str().unwrap().to_string(), deps)
        })
        .collect()
}

#[test]
fn each_crate_depends_only_on_what_its_layer_may() {
    let edges = our_edges(&metadata());
    let allowed: &[(&str, &[&str])] = &[
        ("gadrl-core", &[]),
        ("gadrl-tasks", &["gadrl-core"]),
        ("gadrl-ga", &["gadrl-core"]),
        ("gadrl-nn", &["gadrl-core"]),
        ("gadrl-slurm", &["gadrl-core"]),
        ("gadrl-ddpg-her", &["gadrl-core", "gadrl-nn"]),
        ("gadrl-ppo", &["gadrl-core", "gadrl-nn"]),
        ("gadrl-a2c", &["gadrl-core", "gadrl-nn"]),
        ("gadrl-env-rapier", &["gadrl-core", "gadrl-tasks"]),
        ("gadrl-env-mujoco", &["gadrl-core", "gadrl-tasks"]),
        ("gadrl-study", &["gadrl-core", "gadrl-ga", "gadrl-slurm"]),
        ("gadrl-report", &["gadrl-core", "gadrl-study"]),
        // The live page reads a study as the report does and draws with its charts.
        (
            "gadrl-serve",
            &["gadrl-core", "gadrl-study", "gadrl-report"],
        ),
    ];
    for (krate, may) in allowed {
        let deps = edges
            .get(*krate)
            .unwrap_or_else(|| panic!("{krate} is not in the workspace"));
        let extra: Vec<&String> = deps.iter().filter(|d| !may.contains(&d.as_str())).collect();
        assert!(
            extra.is_empty(),
            "{krate} depends on {extra:?}; it may depend on {may:?} only"
        );
    }
    // Every crate of ours is in the table, or is the facade or the Python package (which
    // wire everything together).
    for krate in edges.keys() {
        assert!(
            allowed.iter().any(|(k, _)| k == krate) || krate == "gadrl" || krate == "gadrl-python",
            "{krate} has no rule here: add one"
        );
    }
    // The report reads the study's files, so it depends on the study, not the reverse.
    assert!(edges["gadrl-report"].contains("gadrl-study"));
}

#[test]
fn the_python_bridge_of_mujoco_is_a_feature() {
    let meta = metadata();
    let mujoco = meta["packages"]
        .as_array()
        .unwrap()
        .iter()
        .find(|p| p["name"] == "gadrl-env-mujoco")
        .unwrap();
    let pyo3: Vec<&Value> = mujoco["dependencies"]
        .as_array()
        .unwrap()
        .iter()
        .filter(|d| d["name"] == "pyo3" && d["kind"].is_null())
        .collect();
    assert!(
        pyo3.iter().all(|d| d["optional"] == true),
        "pyo3 must be optional in gadrl-env-mujoco: {pyo3:?}"
    );
    let features = mujoco["features"].as_object().unwrap();
    for (name, enables) in features {
        let enables: Vec<&str> = enables
            .as_array()
            .unwrap()
            .iter()
            .filter_map(Value::as_str)
            .collect();
        if enables
            .iter()
            .any(|e| e.starts_with("dep:pyo3") || *e == "pyo3")
        {
            assert_eq!(name, "python", "only the `python` feature may enable pyo3");
        }
    }

    // The resolved tree of a native-only build.
    let native = mujoco_tree(&["--no-default-features"]);
    assert!(
        native.iter().any(|l| l.starts_with("gadrl-env-mujoco")),
        "{native:?}"
    );
    assert!(
        !native.iter().any(|l| l.starts_with("pyo3")),
        "a native-only build links pyo3: {native:?}"
    );
    // With the default features it does: the check above can see pyo3 when it is there.
    let default = mujoco_tree(&[]);
    assert!(default.iter().any(|l| l.starts_with("pyo3")), "{default:?}");
}

/// The lines of `cargo tree` for gadrl-env-mujoco's normal dependencies, one crate a line.
fn mujoco_tree(extra: &[&str]) -> Vec<String> {
    let out = cargo()
        .args(["tree", "-p", "gadrl-env-mujoco", "-e", "normal"])
        .args(["--offline", "--locked", "--prefix", "none"])
        .args(extra)
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    String::from_utf8_lossy(&out.stdout)
        .lines()
        .map(String::from)
        .collect()
}
