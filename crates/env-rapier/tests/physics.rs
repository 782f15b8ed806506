//! The physics a Fetch task needs, on rapier: objects rest, the gripper never sinks into the
//! table, the block moves only when touched, a grasped block lifts and drops, and the same
//! seed and actions give bit-identical observations on one thread or two.

use gadrl_core::{Env, Obs, RewardKind};
use gadrl_env_rapier::{FetchStart, RapierFetchEnv, FINGER_HALF, FINGER_RAISE, TABLE_TOP};
use gadrl_tasks::FetchKind;
use rand::{Rng, SeedableRng};

fn env(kind: FetchKind) -> RapierFetchEnv {
    RapierFetchEnv::new(kind, RewardKind::Sparse, 0)
}

fn object(o: &Obs) -> [f32; 3] {
    [o.observation[3], o.observation[4], o.observation[5]]
}

fn dist(a: [f32; 3], b: [f32; 3]) -> f32 {
    (0..3).map(|k| (a[k] - b[k]).powi(2)).sum::<f32>().sqrt()
}

fn random_actions(seed: u64, n: usize) -> Vec<[f32; 4]> {
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(seed);
    (0..n)
        .map(|_| std::array::from_fn(|_| rng.gen_range(-1.0f32..1.0)))
        .collect()
}

#[test]
fn an_untouched_object_drifts_less_than_a_millimetre_in_50_steps() {
    for kind in [FetchKind::Push, FetchKind::Slide, FetchKind::PickAndPlace] {
        let mut env = env(kind);
        for seed in 0..5 {
            let start = object(&env.reset(Some(seed)).unwrap());
            let mut last = start;
            for _ in 0..50 {
                // Hold still: the gripper stays ≥ 0.1 m away.
                last = object(&env.step(&[0.0; 4]).unwrap().obs);
            }
            assert!(
                dist(start, last) < 1e-3,
                "{kind:?} seed {seed}: {}",
                dist(start, last)
            );
        }
    }
}

#[test]
fn the_gripper_never_goes_below_the_table_top() {
    // Random actions push down half of the time; the finger tips must stay on the top
    // (within rapier's allowed penetration).
    for kind in FetchKind::ALL {
        let mut env = env(kind);
        let mut lowest = f32::INFINITY;
        for seed in 0..10 {
            env.reset(Some(seed)).unwrap();
            for a in random_actions(seed, 50) {
                let grip_z = env.step(&[a[0], a[1], -1.0, a[3]]).unwrap().obs.observation[2];
                lowest = lowest.min(grip_z + FINGER_RAISE - FINGER_HALF[2]);
            }
        }
        assert!(
            lowest > TABLE_TOP - 1e-3,
            "{kind:?}: finger tips at {lowest}"
        );
    }
}

#[test]
fn the_block_moves_only_in_contact() {
    let mut env = env(FetchKind::Push);
    let mut touched_steps = 0;
    for seed in 0..20 {
        let mut before = object(&env.reset(Some(seed)).unwrap());
        for a in random_actions(100 + seed, 50) {
            let after = object(&env.step(&a).unwrap().obs);
            let touched = env.scene().touched();
            touched_steps += usize::from(touched);
            // A block only moves while the gripper touches it, or right after (still
            // sliding or settling from a push).
            if !touched && !env.scene().object_moving() {
                assert!(dist(before, after) < 1e-4, "seed {seed}: moved untouched");
            }
            before = after;
        }
    }
    assert!(
        touched_steps > 10,
        "random actions touched the block on {touched_steps} steps"
    );
}

/// Grasps the block at the grip site's start position: fingers open above it, descend,
/// close, lift; returns the env with the block held and the block's height at rest.
fn grasped() -> (RapierFetchEnv, f32) {
    let mut env = env(FetchKind::PickAndPlace);
    let grip = [1.3, 0.75, 0.5];
    let rest = FetchKind::PickAndPlace.layout().object_height.unwrap();
    env.start(&FetchStart {
        grip,
        grip_vel: [0.0; 3],
        fingers: [0.05, 0.05],
        object: Some(([1.3, 0.75, rest], [0.0; 3])),
        goal: [1.3, 0.75, 0.6],
    });
    let mut obs = env.step(&[0.0, 0.0, 0.0, 1.0]).unwrap().obs;
    for _ in 0..10 {
        let dz = (rest + 0.005 - obs.observation[2]) / 0.05;
        obs = env.step(&[0.0, 0.0, dz.clamp(-1.0, 1.0), 1.0]).unwrap().obs;
    }
    for _ in 0..3 {
        obs = env.step(&[0.0, 0.0, 0.0, -1.0]).unwrap().obs;
    }
    assert!(
        obs.observation[9] < 0.03,
        "fingers did not close on the block: {obs:?}"
    );
    (env, rest)
}

#[test]
fn a_grasped_block_lifts_10_cm_and_falls_when_released() {
    let (mut env, rest) = grasped();
    let mut obs = Obs::default();
    for _ in 0..8 {
        obs = env.step(&[0.0, 0.0, 0.5, -1.0]).unwrap().obs;
    }
    let lifted = object(&obs)[2] - rest;
    assert!(lifted >= 0.1, "lifted {lifted} m");
    // Held: the block stays with the gripper while it waits.
    for _ in 0..5 {
        obs = env.step(&[0.0, 0.0, 0.0, -1.0]).unwrap().obs;
    }
    assert!(
        object(&obs)[2] - rest >= 0.1,
        "slipped to {}",
        object(&obs)[2]
    );
    // Released: it falls back onto the table.
    for _ in 0..15 {
        obs = env.step(&[0.0, 0.0, 0.0, 1.0]).unwrap().obs;
    }
    assert!(
        (object(&obs)[2] - rest).abs() < 0.005,
        "block at {}",
        object(&obs)[2]
    );
}

/// The observations of `episodes` seeded episodes of random actions on `kind`.
fn trajectory(kind: FetchKind, episodes: u64) -> Vec<u32> {
    let mut env = env(kind);
    let mut bits = Vec::new();
    for seed in 0..episodes {
        let obs = env.reset(Some(seed)).unwrap();
        bits.extend(obs.observation.iter().map(|x| x.to_bits()));
        for a in random_actions(seed, 50) {
            let s = env.step(&a).unwrap();
            bits.extend(s.obs.observation.iter().map(|x| x.to_bits()));
        }
    }
    bits
}

#[test]
fn same_seed_and_actions_are_bit_identical_on_one_thread_and_two() {
    for kind in FetchKind::ALL {
        let alone = trajectory(kind, 3);
        let (a, b) = std::thread::scope(|s| {
            let a = s.spawn(|| trajectory(kind, 3));
            let b = s.spawn(|| trajectory(kind, 3));
            (a.join().unwrap(), b.join().unwrap())
        });
        assert!(alone == a && alone == b, "{kind:?} differs between runs");
    }
}

#[test]
fn an_episode_depends_only_on_its_seed_and_actions_not_on_the_episodes_before() {
    // Gymnasium's env checker resets one env with the same seed twice and compares: a world
    // carried over between episodes (contact caches, warm starts) differed by 0.16 mm.
    for kind in [FetchKind::Push, FetchKind::Slide, FetchKind::PickAndPlace] {
        let actions = random_actions(7, 30);
        let run = |env: &mut RapierFetchEnv| -> Vec<Obs> {
            let mut out = vec![env.reset(Some(123)).unwrap()];
            for a in &actions {
                out.push(env.step(a).unwrap().obs);
            }
            out
        };
        let fresh = run(&mut env(kind));
        let mut used = env(kind);
        run(&mut used);
        used.reset(Some(5)).unwrap();
        for a in random_actions(8, 20) {
            used.step(&a).unwrap();
        }
        assert_eq!(run(&mut used), fresh, "{kind:?}");
    }
}
