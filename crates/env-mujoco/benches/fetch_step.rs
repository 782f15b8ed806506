//! One env step of each Fetch task through gadrl (pyo3 bridge). Compare with the same loop
//! in pure Python: `python3 benches/reference/fetch_steps.py`.

use criterion::{criterion_group, criterion_main, Criterion};
use gadrl_core::{Env, RewardKind};
use gadrl_env_mujoco::python::interpreter;
use gadrl_env_mujoco::FetchEnv;
use gadrl_tasks::FetchKind;

fn bench(c: &mut Criterion) {
    for kind in FetchKind::ALL {
        let mut env = FetchEnv::new(kind, RewardKind::Sparse, &interpreter(None), kind.name())
            .expect("the pinned packages are installed");
        env.reset(Some(0)).expect("reset");
        let mut t = 0usize;
        c.bench_function(&format!("{}_step", kind.name()), |b| {
            b.iter(|| {
                let x = (t as f32 * 0.37).sin();
                let s = env.step(&[x, -x, 0.5 * x, 0.0]).expect("step");
                t += 1;
                if s.truncated {
                    env.reset(None).expect("reset");
                }
            })
        });
    }
}

criterion_group!(benches, bench);
criterion_main!(benches);
