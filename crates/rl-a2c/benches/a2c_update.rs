//! One A2C update with Stable-Baselines3's defaults (a 5-step rollout of 1 env, and of 8,
//! 2×64 tanh policy and value networks, RMSprop): FetchReach's shapes, input 13, action 4.
//! The same update in PyTorch: `benches/reference/a2c_update_torch.py`.

use criterion::{criterion_group, criterion_main, BatchSize, Criterion};
use gadrl_a2c::{A2c, A2cConfig};
use gadrl_nn::{Activation, ActorCritic, ActorCriticShape, OnPolicyBuffer, OnPolicyUpdate};
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;

fn bench(c: &mut Criterion) {
    for n_envs in [1, 8] {
        let mut rng = ChaCha8Rng::seed_from_u64(0);
        let shape = ActorCriticShape {
            input: 13,
            action: 4,
            hidden: vec![64, 64],
            activation: Activation::Tanh,
        };
        let ac = ActorCritic::new(&shape, 0.0, &mut rng);
        let config = A2cConfig {
            n_envs,
            ..A2cConfig::default()
        };
        let buffer = OnPolicyBuffer::synthetic(&ac, config.n_steps, n_envs, &mut rng);
        let mut a2c = A2c::new(config.check().expect("valid"));
        // Each update starts from the initial networks: repeated on one tiny rollout, A2C
        // would otherwise fit it until the log-std runs off to −∞.
        c.bench_function(&format!("a2c_update_5x{n_envs}"), |b| {
            b.iter_batched_ref(
                || ac.clone(),
                |ac| a2c.update(ac, &buffer, &mut rng).expect("update"),
                BatchSize::SmallInput,
            )
        });
    }
}

criterion_group!(benches, bench);
criterion_main!(benches);
