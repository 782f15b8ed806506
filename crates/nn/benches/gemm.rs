//! Every matrix product of a DDPG(+HER) update on Fetch (batch 256, 3×256; inputs 28 and 32,
//! outputs 4 and 1), of acting on one row, and the small ones of PPO (minibatch 64, 2×64,
//! FetchReach input 13) and A2C (a 5-step rollout), on each kernel of `gadrl_nn::gemm`, single
//! thread: the measurements behind `gemm::matmul`'s choice of faer.

use criterion::{criterion_group, criterion_main, BenchmarkId, Criterion};
use gadrl_nn::gemm::{matmul_with, Kernel, Operand};

/// (name, m, k, n, a transposed, b transposed) as used.
const SHAPES: [(&str, usize, usize, usize, bool, bool); 21] = [
    ("fwd_256x28_28x256", 256, 28, 256, false, false),
    ("fwd_256x32_32x256", 256, 32, 256, false, false),
    ("fwd_256x256_256x256", 256, 256, 256, false, false),
    ("fwd_256x256_256x4", 256, 256, 4, false, false),
    ("fwd_256x256_256x1", 256, 256, 1, false, false),
    ("act_1x28_28x256", 1, 28, 256, false, false),
    ("act_1x256_256x256", 1, 256, 256, false, false),
    ("wgrad_28x256_256x256", 28, 256, 256, true, false),
    ("wgrad_256x256_256x256", 256, 256, 256, true, false),
    ("wgrad_256x256_256x4", 256, 256, 4, true, false),
    ("wgrad_256x256_256x1", 256, 256, 1, true, false),
    ("igrad_256x256_256x256", 256, 256, 256, false, true),
    ("igrad_256x4_4x256", 256, 4, 256, false, true),
    ("igrad_256x256_256x32", 256, 256, 32, false, true),
    ("ppo_fwd_64x13_13x64", 64, 13, 64, false, false),
    ("ppo_fwd_64x64_64x64", 64, 64, 64, false, false),
    ("ppo_fwd_64x64_64x4", 64, 64, 4, false, false),
    ("ppo_wgrad_64x64_64x64", 64, 64, 64, true, false),
    ("ppo_igrad_64x64_64x64", 64, 64, 64, false, true),
    ("a2c_fwd_5x13_13x64", 5, 13, 64, false, false),
    ("a2c_fwd_5x64_64x64", 5, 64, 64, false, false),
];

fn values(n: usize) -> Vec<f32> {
    (0..n)
        .map(|i| ((i * 7919) % 1009) as f32 / 1009.0 - 0.5)
        .collect()
}

fn bench(c: &mut Criterion) {
    for (name, m, k, n, ta, tb) in SHAPES {
        let (a_data, b_data) = (values(m * k), values(k * n));
        let a = Operand::new(&a_data, if ta { k } else { m }, if ta { m } else { k }, ta);
        let b = Operand::new(&b_data, if tb { n } else { k }, if tb { k } else { n }, tb);
        let mut out = vec![0.0f32; m * n];
        let mut group = c.benchmark_group(name);
        for kernel in [Kernel::Faer, Kernel::MatrixMultiply] {
            let id = BenchmarkId::from_parameter(format!("{kernel:?}"));
            group.bench_function(id, |bench| {
                bench.iter(|| matmul_with(kernel, a, b, &mut out, false))
            });
        }
        group.finish();
    }
}

criterion_group!(benches, bench);
criterion_main!(benches);
