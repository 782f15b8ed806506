//! One env step of each MuJoCo task through gadrl: the four Fetch tasks natively and through
//! the Python bridge (pyo3; compare with the same loop in pure Python:
//! `python3 benches/reference/fetch_steps.py`), the door and the dynamic Aubo arm on their
//! configs' default bridge (native). Beside them, the physics of one Fetch env step (20
//! `mj_step`s after a mocap move) through the native library. Needs the feature `python`.

use criterion::{criterion_group, criterion_main, Criterion};
use gadrl_core::{Env, EnvConfig, RewardKind};
use gadrl_env_mujoco::native::{fetch_assets, Data, Library, Model, NativeFetchEnv};
use gadrl_env_mujoco::python::{interpreter, PythonFetchEnv};
use gadrl_env_mujoco::{MujocoAuboReachDynamicConfig, MujocoDoorReachConfig};
use gadrl_tasks::FetchKind;

/// Steps `env` with the reference loop's actions (a sine sweep), resetting at truncation.
fn bench_env(c: &mut Criterion, name: &str, mut env: Box<dyn Env>) {
    env.reset(Some(0)).expect("reset");
    let width = env.spec().action_dim;
    let mut t = 0usize;
    let mut action = vec![0.0f32; width];
    c.bench_function(&format!("{name}_step"), |b| {
        b.iter(|| {
            let x = (t as f32 * 0.37).sin();
            let sweep = [x, -x, 0.5 * x, 0.0];
            action.copy_from_slice(&sweep[..width]);
            let s = env.step(&action).expect("step");
            t += 1;
            if s.truncated {
                env.reset(None).expect("reset");
            }
        })
    });
}

/// The physics of one Fetch env step on the native library: a mocap move, 20 `mj_step`s.
fn bench_native(c: &mut Criterion) {
    let python = interpreter(None);
    let library = Library::get(&python).expect("the pinned mujoco wheel is installed");
    let out = std::process::Command::new(&python)
        .args([
            "-c",
            "import gymnasium_robotics, os; print(os.path.join(os.path.dirname(\
             gymnasium_robotics.__file__), 'envs', 'assets', 'fetch'))",
        ])
        .output()
        .expect("python runs");
    let assets = std::path::PathBuf::from(String::from_utf8_lossy(&out.stdout).trim());
    for task in ["reach", "push"] {
        let model = Model::from_xml(library, &assets.join(format!("{task}.xml"))).expect("model");
        let mut data = Data::new(std::sync::Arc::new(model)).expect("data");
        data.forward().expect("forward");
        let mut t = 0usize;
        c.bench_function(&format!("native_fetch_{task}_physics_step"), |b| {
            b.iter(|| {
                let x = (t as f64 * 0.37).sin();
                let pos = data.mocap_pos_mut();
                pos[0] += 0.001 * x;
                pos[1] -= 0.001 * x;
                for _ in 0..20 {
                    data.step().expect("step");
                }
                t += 1;
            })
        });
    }
}

fn bench(c: &mut Criterion) {
    bench_native(c);
    let python = interpreter(None);
    let library = Library::get(&python).expect("the pinned mujoco wheel is installed");
    let assets = fetch_assets(&python).expect("gymnasium_robotics is installed");
    for kind in FetchKind::ALL {
        let env = NativeFetchEnv::new(library, &assets, kind, RewardKind::Sparse, kind.name())
            .expect("native env");
        bench_env(c, &format!("native_{}", kind.name()), Box::new(env));
    }
    for kind in FetchKind::ALL {
        let env = PythonFetchEnv::new(kind, RewardKind::Sparse, &interpreter(None), kind.name())
            .expect("the pinned packages are installed");
        bench_env(c, kind.name(), Box::new(env));
    }
    let door = MujocoDoorReachConfig::default().build(0).expect("door");
    bench_env(c, "door_reach", door);
    let aubo = MujocoAuboReachDynamicConfig::default()
        .build(0)
        .expect("aubo");
    bench_env(c, "aubo_reach_dynamic", aubo);
}

criterion_group!(benches, bench);
criterion_main!(benches);
