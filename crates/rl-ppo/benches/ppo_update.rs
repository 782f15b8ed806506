//! One PPO update with Stable-Baselines3's defaults (a 2048-step rollout, 10 epochs × 32
//! minibatches of 64, 2×64 tanh policy and value networks, Adam): FetchReach's shapes,
//! input 13 (observation 10 + goal 3), action 4. The same update in PyTorch:
//! `benches/reference/ppo_update_torch.py`.

use criterion::{criterion_group, criterion_main, Criterion};
use gadrl_nn::{Activation, ActorCritic, ActorCriticShape, OnPolicyBuffer, OnPolicyUpdate};
use gadrl_ppo::{Ppo, PpoConfig};
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;

fn bench(c: &mut Criterion) {
    let mut rng = ChaCha8Rng::seed_from_u64(0);
    let shape = ActorCriticShape {
        input: 13,
        action: 4,
        hidden: vec![64, 64],
        activation: Activation::Tanh,
    };
    let mut ac = ActorCritic::new(&shape, 0.0, &mut rng);
    let config = PpoConfig::default();
    let buffer = OnPolicyBuffer::synthetic(&ac, config.n_steps, config.n_envs, &mut rng);
    let mut ppo = Ppo::new(config.check().expect("defaults are valid"));
    c.bench_function("ppo_update_2048x10_epochs_batch64", |b| {
        b.iter(|| ppo.update(&mut ac, &buffer, &mut rng).expect("update"))
    });
}

criterion_group! {
    name = benches;
    config = Criterion::default().sample_size(10);
    targets = bench
}
criterion_main!(benches);
