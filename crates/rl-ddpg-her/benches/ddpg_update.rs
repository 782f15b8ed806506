//! One DDPG(+HER) update (critic + actor + both Adam steps, batch 256, 3×256 ReLU, obs 25 +
//! goal 3, action 4 — the Fetch shapes): as a lone run calls it (the global pool's threads
//! may take the two gradients side by side; `RAYON_NUM_THREADS=1` for one thread), and from
//! inside a 2-thread pool whose other thread is busy, as in a tune with parallel
//! evaluations. One HER batch sample of 256, one normaliser update.

use criterion::{criterion_group, criterion_main, Criterion};
use gadrl_core::{Env, EnvError, EnvSpec, Obs, Step};
use gadrl_ddpg_her::update::{Networks, Scratch, UpdateSettings};
use gadrl_ddpg_her::UpdateOrder;
use gadrl_ddpg_her::{Episode, EpisodeReplay, EpisodeShape, HerConfig, HerStrategy};
use gadrl_nn::{Activation, Device, Mlp, Normalizer};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

const OBS: usize = 25;
const GOAL: usize = 3;
const ACT: usize = 4;
const BATCH: usize = 256;
const T: usize = 50;

fn networks(rng: &mut ChaCha8Rng) -> Networks {
    let dev = Device::default();
    let actor = Mlp::new(
        &dev,
        &[OBS + GOAL, 256, 256, 256, ACT],
        Activation::Relu,
        rng,
    );
    let critic = Mlp::new(
        &dev,
        &[ACT + OBS + GOAL, 256, 256, 256, 1],
        Activation::Relu,
        rng,
    );
    Networks::new(
        actor,
        critic,
        (1e-3, 1e-3),
        Normalizer::new(OBS, 0.01, 200.0, 5.0),
        Normalizer::new(GOAL, 0.01, 200.0, 5.0),
    )
}

/// A goal env that only computes rewards (what HER sampling calls).
struct RewardOnly(EnvSpec);

impl Env for RewardOnly {
    fn spec(&self) -> &EnvSpec {
        &self.0
    }
    fn reset(&mut self, _: Option<u64>) -> Result<Obs, EnvError> {
        Err(EnvError::Backend("reward-only".into()))
    }
    fn step(&mut self, _: &[f32]) -> Result<Step, EnvError> {
        Err(EnvError::Backend("reward-only".into()))
    }
    fn compute_reward(&self, a: &[f32], d: &[f32]) -> f32 {
        let d2: f32 = a.iter().zip(d).map(|(x, y)| (x - y) * (x - y)).sum();
        -f32::from(u8::from(d2.sqrt() >= 0.05))
    }
}

fn random(rng: &mut ChaCha8Rng, n: usize) -> Vec<f32> {
    (0..n).map(|_| rng.gen_range(-1.0..1.0)).collect()
}

/// All of the file's benchmarks, from one seeded stream: each part draws its data from
/// `rng` after the one before it, so every run benchmarks the same numbers.
fn bench(c: &mut Criterion) {
    let mut rng = ChaCha8Rng::seed_from_u64(0);
    bench_update(c, &mut rng);
    bench_her_sample(c, &mut rng);
    bench_normalizer(c, &mut rng);
}

/// The update itself: as a lone run calls it, then from inside a 2-thread pool whose other
/// thread is busy (as in a tune with parallel evaluations).
fn bench_update(c: &mut Criterion, rng: &mut ChaCha8Rng) {
    let mut nets = networks(rng);
    let s = UpdateSettings {
        gamma: 0.98,
        clip_target: true,
        clip_return: 50.0,
        max_u: 1.0,
        action_l2: 1.0,
        order: UpdateOrder::Simultaneous,
    };
    let (o, o2, g, u) = (
        random(rng, BATCH * OBS),
        random(rng, BATCH * OBS),
        random(rng, BATCH * GOAL),
        random(rng, BATCH * ACT),
    );
    let r: Vec<f32> = (0..BATCH).map(|i| -((i % 2) as f32)).collect();
    let mut scratch = Scratch::default();
    c.bench_function("ddpg_update_batch256_3x256", |b| {
        b.iter(|| {
            nets.update(&s, &o, &o2, &g, &u, &r, &mut scratch)
                .expect("finite")
        })
    });

    // The other worker spins on a task of its own, so the update's join is never stolen.
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(2)
        .build()
        .expect("pool");
    let stop = std::sync::atomic::AtomicBool::new(false);
    let (started_tx, started_rx) = std::sync::mpsc::channel();
    pool.in_place_scope(|scope| {
        scope.spawn(|_| {
            started_tx.send(()).expect("signal");
            while !stop.load(std::sync::atomic::Ordering::Relaxed) {
                std::hint::spin_loop();
            }
        });
        started_rx.recv().expect("busy worker");
        // Each iteration hands the update to the free worker (a few µs of the ~9 ms).
        c.bench_function("ddpg_update_batch256_3x256_busy_pool", |b| {
            b.iter(|| {
                pool.install(|| {
                    nets.update(&s, &o, &o2, &g, &u, &r, &mut scratch)
                        .expect("finite")
                })
            })
        });
        stop.store(true, std::sync::atomic::Ordering::Relaxed);
    });
}

/// One HER `future` sample of a batch from a replay of 1000 random episodes.
fn bench_her_sample(c: &mut Criterion, rng: &mut ChaCha8Rng) {
    let shape = EpisodeShape {
        steps: T,
        obs: OBS,
        goal: GOAL,
        action: ACT,
    };
    let mut replay = EpisodeReplay::new(shape, 1000);
    for _ in 0..1000 {
        let ep = Episode {
            obs: random(rng, (T + 1) * OBS),
            achieved: random(rng, (T + 1) * GOAL),
            goals: random(rng, T * GOAL),
            actions: random(rng, T * ACT),
        };
        replay.store(&ep, rng);
    }
    let env = RewardOnly(EnvSpec {
        name: "reward_only".into(),
        obs_dim: OBS,
        goal_dim: GOAL,
        action_dim: ACT,
        action_low: vec![-1.0; ACT],
        action_high: vec![1.0; ACT],
        max_episode_steps: T,
        dt: 0.04,
        epoch_episodes: 10,
    });
    let her = HerConfig {
        strategy: HerStrategy::Future,
        k: 4.0,
    };
    let mut out = gadrl_ddpg_her::Transitions::default();
    c.bench_function("her_sample_future_256", |b| {
        b.iter(|| replay.sample(BATCH, &her, &env, rng, &mut out))
    });
}

/// One normaliser update with two episodes' observations.
fn bench_normalizer(c: &mut Criterion, rng: &mut ChaCha8Rng) {
    let mut norm = Normalizer::new(OBS, 0.01, 200.0, 5.0);
    let data = random(rng, T * 2 * OBS);
    c.bench_function("normalizer_update_100x25", |b| {
        b.iter(|| norm.update(&data))
    });
}

criterion_group!(benches, bench);
criterion_main!(benches);
