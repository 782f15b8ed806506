//! Env steps per second, single thread, of every physics task on rapier and — built with
//! `--features mujoco` — the same task in MuJoCo in the same run (the Fetch tasks on both
//! bridges: `mujoco.X` native, `mujoco.X@python` through the embedded Python):
//! `cargo bench --features mujoco --bench env_steps`. Random actions; the reset at each
//! episode's end is part of the cost, as in training.

use criterion::{criterion_group, criterion_main, Criterion, Throughput};
use gadrl::core::{Env, EnvConfig, Step};
use rand::{Rng, SeedableRng};
use serde_json::json;

const TASKS: [&str; 6] = [
    "fetch_reach",
    "fetch_push",
    "fetch_slide",
    "fetch_pick_and_place",
    "door_reach",
    "aubo_reach_dynamic",
];

fn backends() -> Vec<&'static str> {
    let mut b = vec!["rapier"];
    if cfg!(feature = "mujoco") {
        b.push("mujoco");
        b.push("mujoco@python");
    }
    b
}

fn env_steps(c: &mut Criterion) {
    let mut group = c.benchmark_group("env_step");
    group.throughput(Throughput::Elements(1));
    for task in TASKS {
        for backend in backends() {
            let name = format!("{backend}.{task}");
            let json = match backend.split_once('@') {
                // Only the Fetch tasks have two bridges.
                Some(_) if !task.starts_with("fetch") => continue,
                Some((b, bridge)) => json!({ "type": format!("{b}.{task}"), "bridge": bridge }),
                None => json!({ "type": name }),
            };
            let config: Box<dyn EnvConfig> =
                serde_json::from_value(json).expect("a registered task");
            let mut env: Box<dyn Env> = config.build(0).expect("the task builds");
            let dim = env.spec().action_dim;
            let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(0);
            let actions: Vec<f32> = (0..dim * 1000).map(|_| rng.gen_range(-1.0..1.0)).collect();
            let mut out = Step::default();
            let mut i = 0;
            group.bench_function(name.as_str(), |b| {
                b.iter(|| {
                    let a = &actions[(i % 1000) * dim..(i % 1000 + 1) * dim];
                    i += 1;
                    env.step_into(a, &mut out).expect("step");
                    if out.truncated || out.terminated {
                        env.reset(None).expect("reset");
                    }
                })
            });
        }
    }
    group.finish();
}

criterion_group! {
    name = benches;
    config = Criterion::default().sample_size(20).measurement_time(std::time::Duration::from_secs(3));
    targets = env_steps
}
criterion_main!(benches);
