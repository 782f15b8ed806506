//! HER sampling: the relabelled fraction, where relabelled goals come from, recomputed
//! rewards, and the other strategies.

use gadrl_core::{Env, EnvConfig};
use gadrl_ddpg_her::{Episode, EpisodeReplay, EpisodeShape, HerConfig, HerStrategy, Transitions};
use gadrl_tasks::PointReachConfig;
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

const T: usize = 50;

/// A replay of `n` random-action point_reach episodes, and the env.
fn filled(n: usize) -> (EpisodeReplay, Box<dyn Env>) {
    let mut env = PointReachConfig::default().build(1).unwrap();
    let shape = EpisodeShape {
        steps: T,
        obs: 3,
        goal: 3,
        action: 3,
    };
    let mut replay = EpisodeReplay::new(shape, n);
    let mut rng = ChaCha8Rng::seed_from_u64(2);
    for _ in 0..n {
        let mut ep = Episode::default();
        let mut obs = env.reset(None).unwrap();
        ep.obs.extend(&obs.observation);
        ep.achieved.extend(&obs.achieved_goal);
        for _ in 0..T {
            let a: Vec<f32> = (0..3).map(|_| rng.gen_range(-1.0..1.0)).collect();
            let step = env.step(&a).unwrap();
            ep.goals.extend(&obs.desired_goal);
            ep.actions.extend(&a);
            ep.obs.extend(&step.obs.observation);
            ep.achieved.extend(&step.obs.achieved_goal);
            obs = step.obs;
        }
        replay.store(&ep, &mut rng);
    }
    (replay, env)
}

fn sample(replay: &EpisodeReplay, env: &dyn Env, her: HerConfig, n: usize) -> Transitions {
    let mut out = Transitions::default();
    replay.sample(n, &her, env, &mut ChaCha8Rng::seed_from_u64(9), &mut out);
    out
}

/// The achieved goals of the episodes `filled` stores (same seeds, same actions).
fn achieved_goals(n: usize) -> Vec<Vec<[f32; 3]>> {
    let mut env = PointReachConfig::default().build(1).unwrap();
    let mut rng = ChaCha8Rng::seed_from_u64(2);
    (0..n)
        .map(|_| {
            let obs = env.reset(None).unwrap();
            let mut ags = vec![[
                obs.achieved_goal[0],
                obs.achieved_goal[1],
                obs.achieved_goal[2],
            ]];
            for _ in 0..T {
                let a: Vec<f32> = (0..3).map(|_| rng.gen_range(-1.0..1.0)).collect();
                let s = env.step(&a).unwrap();
                ags.push([
                    s.obs.achieved_goal[0],
                    s.obs.achieved_goal[1],
                    s.obs.achieved_goal[2],
                ]);
            }
            ags
        })
        .collect()
}

#[test]
fn future_relabels_80_percent_with_later_achieved_goals_and_recomputed_rewards() {
    let (replay, env) = filled(20);
    let ags = achieved_goals(20);
    let her = HerConfig {
        strategy: HerStrategy::Future,
        k: 4.0,
    };
    let n = 100_000;
    let b = sample(&replay, env.as_ref(), her, n);
    assert_eq!(b.len, n);
    let relabelled = b.goal_from.iter().filter(|f| f.is_some()).count() as f64 / n as f64;
    assert!(
        (relabelled - 0.8).abs() < 0.01,
        "relabelled fraction {relabelled}"
    );
    let mut reward_zero = 0;
    for i in 0..n {
        let (e, t) = (b.episode[i], b.t[i]);
        let goal = &b.goals[i * 3..i * 3 + 3];
        if let Some(k) = b.goal_from[i] {
            assert!(k > t && k <= T, "goal index {k} is not after t = {t}");
            assert_eq!(
                goal, &ags[e][k],
                "relabelled goal is not the achieved goal at {k}"
            );
        }
        // The reward is recomputed for the (possibly new) goal from the achieved goal at t+1.
        assert_eq!(b.rewards[i], env.compute_reward(&ags[e][t + 1], goal));
        reward_zero += usize::from(b.rewards[i] == 0.0);
    }
    // Relabelling to the very next achieved goal makes successes that the real goals
    // (reached by random actions essentially never) do not.
    assert!(
        reward_zero > n / 50,
        "only {reward_zero} successful transitions"
    );
}

#[test]
fn final_episode_and_none_strategies() {
    let (replay, env) = filled(5);
    let ags = achieved_goals(5);
    let b = sample(
        &replay,
        env.as_ref(),
        HerConfig {
            strategy: HerStrategy::Final,
            k: 4.0,
        },
        5000,
    );
    for i in 0..b.len {
        if let Some(k) = b.goal_from[i] {
            assert_eq!(k, T);
            assert_eq!(&b.goals[i * 3..i * 3 + 3], &ags[b.episode[i]][T]);
        }
    }
    let b = sample(
        &replay,
        env.as_ref(),
        HerConfig {
            strategy: HerStrategy::Episode,
            k: 1.0,
        },
        20_000,
    );
    let frac = b.goal_from.iter().filter(|f| f.is_some()).count() as f64 / b.len as f64;
    assert!((frac - 0.5).abs() < 0.02, "k = 1 relabels half: {frac}");
    assert!(
        b.goal_from.iter().flatten().any(|&k| k < 10),
        "episode strategy draws early steps too"
    );
    let b = sample(
        &replay,
        env.as_ref(),
        HerConfig {
            strategy: HerStrategy::None,
            k: 4.0,
        },
        5000,
    );
    assert!(b.goal_from.iter().all(Option::is_none));
}

#[test]
fn full_buffer_replaces_random_slots() {
    let (mut replay, _env) = filled(3);
    assert_eq!(replay.len(), 3);
    let ep = Episode {
        obs: vec![7.0; (T + 1) * 3],
        achieved: vec![7.0; (T + 1) * 3],
        goals: vec![7.0; T * 3],
        actions: vec![0.5; T * 3],
    };
    let mut rng = ChaCha8Rng::seed_from_u64(0);
    replay.store(&ep, &mut rng);
    assert_eq!(replay.len(), 3, "capacity holds");
    let env = PointReachConfig::default().build(0).unwrap();
    let b = sample(
        &replay,
        env.as_ref(),
        HerConfig {
            strategy: HerStrategy::None,
            k: 0.0,
        },
        3000,
    );
    let newest: std::collections::BTreeSet<usize> = (0..b.len)
        .filter(|&i| b.obs[i * 3] == 7.0)
        .map(|i| b.episode[i])
        .collect();
    assert_eq!(newest.len(), 1, "the new episode took exactly one slot");
    let old = (0..b.len).filter(|&i| b.obs[i * 3] != 7.0).count();
    assert!(old > 1500, "two old episodes remain");
}
