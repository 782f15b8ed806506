//! The shared Fetch spec (gadrl-tasks) against what real MuJoCo recorded (the committed
//! golden files of the MuJoCo backend): every recorded reset's goal and object lie where the
//! task's sampler can put them, and every recorded observation has the layout the builder
//! writes. Reads JSON only; no Python needed.

use gadrl::tasks::FetchKind;
use serde_json::Value;

fn fixture(task: &str) -> Value {
    let path = format!(
        "{}/crates/env-mujoco/tests/fixtures/gadrl/mujoco.{task}.expert.json",
        env!("CARGO_MANIFEST_DIR")
    );
    serde_json::from_str(&std::fs::read_to_string(path).unwrap()).unwrap()
}

fn floats(v: &Value) -> Vec<f32> {
    v.as_array()
        .unwrap()
        .iter()
        .map(|x| x.as_f64().unwrap() as f32)
        .collect()
}

#[test]
fn recorded_resets_and_observations_fit_the_shared_fetch_spec() {
    for kind in FetchKind::ALL {
        let l = kind.layout();
        let file = fixture(kind.name());
        let runs = file["runs"].as_array().unwrap();
        assert!(!runs.is_empty());
        for run in runs {
            let reset = &run["reset"];
            let (o, g, a) = (
                floats(&reset["observation"]),
                floats(&reset["desired_goal"]),
                floats(&reset["achieved_goal"]),
            );
            assert_eq!(o.len(), kind.obs_dim(), "{kind:?}");
            for i in 0..2 {
                let d = g[i] - l.initial_grip[i] - l.target_offset[i];
                assert!(d.abs() <= l.target_range + 1e-4, "{kind:?} goal {g:?}");
            }
            match l.object_height {
                None => {
                    assert!((g[2] - l.initial_grip[2]).abs() <= l.target_range + 1e-4);
                    assert_eq!(&a[..], &o[0..3], "Reach achieves the grip");
                }
                Some(h) => {
                    assert!(
                        g[2] >= h - 1e-4 && g[2] <= h + 0.45 + 1e-4,
                        "{kind:?} {g:?}"
                    );
                    // Object at rest at its height, in range and away from the gripper.
                    let obj = &o[3..6];
                    assert_eq!(&a[..], obj, "the object is the achieved goal");
                    assert!((obj[2] - h).abs() < 1e-3, "{kind:?} rest height {}", obj[2]);
                    let (dx, dy) = (obj[0] - l.initial_grip[0], obj[1] - l.initial_grip[1]);
                    assert!(dx.abs() <= l.obj_range + 1e-4 && dy.abs() <= l.obj_range + 1e-4);
                    assert!(dx.hypot(dy) >= 0.1 - 1e-4, "{kind:?} object {obj:?}");
                    // The builder's layout: object − grip in 6..9.
                    for i in 0..3 {
                        assert!((o[6 + i] - (o[3 + i] - o[i])).abs() < 1e-5, "{kind:?}");
                    }
                }
            }
        }
    }
}
