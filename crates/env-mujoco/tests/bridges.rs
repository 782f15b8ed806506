//! Every MuJoCo task on both bridges — MuJoCo's C library from Rust, and the embedded Python —
//! gives the same episodes from the same seed and actions: observations to 1e-6, rewards and
//! successes equal.

use gadrl_core::{Env, EnvConfig};
use rand::{Rng, SeedableRng};

fn build(task: &str, bridge: &str) -> Box<dyn Env> {
    let config: Box<dyn EnvConfig> =
        serde_json::from_value(serde_json::json!({ "type": task, "bridge": bridge })).unwrap();
    config.build(0).unwrap()
}

/// Two episodes from seed 7 (the second continuing the task's stream), seeded random actions.
fn episodes(env: &mut dyn Env) -> Vec<(Vec<f32>, f32, bool)> {
    let dim = env.spec().action_dim;
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(1);
    let mut rows = Vec::new();
    for e in 0..2 {
        let obs = env.reset(if e == 0 { Some(7) } else { None }).unwrap();
        rows.push((obs.observation, 0.0, false));
        loop {
            let action: Vec<f32> = (0..dim).map(|_| rng.gen_range(-1.0..1.0)).collect();
            let step = env.step(&action).unwrap();
            let mut row = step.obs.observation.clone();
            row.extend(&step.obs.desired_goal);
            rows.push((row, step.reward, step.is_success));
            if step.truncated || step.terminated {
                break;
            }
        }
    }
    rows
}

#[test]
fn every_task_gives_the_same_episodes_on_both_bridges() {
    for task in gadrl_env_mujoco::plugin_names() {
        let native = episodes(build(task, "native").as_mut());
        let python = episodes(build(task, "python").as_mut());
        assert_eq!(native.len(), python.len(), "{task}");
        let mut worst = 0.0f32;
        for (t, ((a, ra, sa), (b, rb, sb))) in native.iter().zip(&python).enumerate() {
            assert_eq!((ra, sa), (rb, sb), "{task} step {t}: reward and success");
            for (x, y) in a.iter().zip(b) {
                worst = worst.max((x - y).abs());
            }
        }
        eprintln!("{task}: largest observation difference {worst:e}");
        assert!(worst <= 1e-6, "{task}: {worst:e}");
    }
}
