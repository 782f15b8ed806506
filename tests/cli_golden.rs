//! `gadrl golden compare`: a task replayed against a golden file — equal, different (exit 1,
//! naming the first step beyond the tolerance) or not comparable (exit 2).

use std::path::Path;
use std::process::{Command, Output};

fn gadrl(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_gadrl"))
        .args(args)
        .output()
        .unwrap()
}

/// Records point_reach seeds 1, 2 (12 steps) into `dir` and returns the file.
fn record(dir: &Path) -> std::path::PathBuf {
    let out = dir.to_str().unwrap();
    let o = gadrl(&[
        "golden",
        "record",
        "--task",
        "point_reach",
        "--seeds",
        "1,2",
        "--steps",
        "12",
        "--out",
        out,
    ]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    dir.join("point_reach.json")
}

fn compare(task: &str, fixture: &Path) -> Output {
    gadrl(&[
        "golden",
        "compare",
        "--task",
        task,
        "--fixture",
        fixture.to_str().unwrap(),
    ])
}

#[test]
fn a_task_equals_its_own_recording() {
    let dir = tempfile::tempdir().unwrap();
    let o = compare("point_reach", &record(dir.path()));
    let stdout = String::from_utf8_lossy(&o.stdout);
    assert!(o.status.success(), "{stdout}");
    assert!(stdout.contains("seed 2: reset Δ "), "{stdout}");
    assert!(!stdout.contains("first beyond tolerance: step"), "{stdout}");
    assert!(
        stdout.contains("rewards equal 12/12, successes 12/12"),
        "{stdout}"
    );
    assert!(stdout.contains("equal within 1e-6"), "{stdout}");
}

#[test]
fn a_changed_step_is_found_and_exits_1() {
    let dir = tempfile::tempdir().unwrap();
    let path = record(dir.path());
    let mut doc: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&path).unwrap()).unwrap();
    let x = doc["runs"][1]["steps"][5]["observation"][0]
        .as_f64()
        .unwrap();
    doc["runs"][1]["steps"][5]["observation"][0] = serde_json::json!(x + 0.01);
    std::fs::write(&path, serde_json::to_vec(&doc).unwrap()).unwrap();
    let o = compare("point_reach", &path);
    let stdout = String::from_utf8_lossy(&o.stdout);
    assert_eq!(o.status.code(), Some(1), "{stdout}");
    // Run 1 is seed 2; seed 1 is untouched.
    let line = |seed: &str| {
        stdout
            .lines()
            .find(|l| l.contains(seed))
            .unwrap()
            .to_string()
    };
    assert!(
        line("seed 1:").contains("first beyond tolerance: none"),
        "{stdout}"
    );
    let changed = line("seed 2:");
    assert!(
        changed.contains("max Δ observation 1.0e-2")
            && changed.contains("first beyond tolerance: step 5"),
        "{stdout}"
    );
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(
        err.contains("differs from the fixture beyond 1e-6"),
        "{err}"
    );
}

#[test]
fn an_incomparable_task_or_file_exits_2() {
    let dir = tempfile::tempdir().unwrap();
    let path = record(dir.path());
    let o = compare("aubo_reach", &path);
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(2), "{err}");
    assert!(
        err.contains("the task gives 8 values, the fixture 3"),
        "{err}"
    );
    std::fs::write(dir.path().join("bad.json"), b"{\"schema\": 1}").unwrap();
    let o = compare("point_reach", &dir.path().join("bad.json"));
    assert_eq!(o.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&o.stderr).contains("not a golden file"));
}

#[test]
fn rapier_replays_mujocos_reach_from_its_recorded_starts_within_a_centimetre() {
    let fixture = concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/crates/env-mujoco/tests/fixtures/fetch_reach.json"
    );
    let o = gadrl(&[
        "golden",
        "compare",
        "--task",
        "rapier.fetch_reach",
        "--fixture",
        fixture,
        "--tolerance",
        "0.01",
    ]);
    let out = String::from_utf8_lossy(&o.stdout);
    assert!(
        o.status.success(),
        "{out}{}",
        String::from_utf8_lossy(&o.stderr)
    );
    assert!(out.contains("from the recorded state"), "{out}");
    assert!(out.contains("successes 50/50"), "{out}");
}

/// A fixture with nothing to compare is refused, not reported equal: no runs, or fewer
/// recorded steps than actions (exit 2).
#[test]
fn a_fixture_with_nothing_to_compare_exits_2() {
    let dir = tempfile::tempdir().unwrap();
    let file = record(dir.path());
    let mut doc: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&file).unwrap()).unwrap();
    let mut short = doc.clone();
    short["runs"][0]["steps"]
        .as_array_mut()
        .unwrap()
        .truncate(3);
    doc["runs"] = serde_json::json!([]);
    for (name, value, needle) in [
        ("empty.json", doc, "no runs"),
        ("short.json", short, "records 3 steps for"),
    ] {
        let path = dir.path().join(name);
        std::fs::write(&path, value.to_string()).unwrap();
        let o = compare("point_reach", &path);
        let err = String::from_utf8_lossy(&o.stderr);
        assert_eq!(o.status.code(), Some(2), "{name}: {err}");
        assert!(err.contains(needle), "{name}: {err}");
    }
    // `golden record --steps` beyond a fixture's size is refused before anything runs.
    let o = gadrl(&[
        "golden",
        "record",
        "--task",
        "point_reach",
        "--steps",
        "100000000",
        "--out",
        dir.path().to_str().unwrap(),
    ]);
    assert_eq!(o.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&o.stderr).contains("--steps"));
}
