//! Helpers shared by the task tests.
#![allow(dead_code)]

use gadrl_core::{Env, EnvError, Obs, Step};

/// Runs one episode from `reset(Some(seed))` with `policy`; returns every step.
pub fn rollout(env: &mut dyn Env, seed: u64, policy: impl Fn(&Obs) -> Vec<f32>) -> Vec<Step> {
    let mut obs = env.reset(Some(seed)).unwrap();
    let mut steps = Vec::new();
    loop {
        let step = env.step(&policy(&obs)).unwrap();
        obs = step.obs.clone();
        let done = step.truncated || step.terminated;
        steps.push(step);
        if done {
            return steps;
        }
    }
}

/// Fraction of `episodes` seeded episodes whose last step is a success.
pub fn success_rate(
    env: &mut dyn Env,
    episodes: u64,
    policy: impl Fn(&Obs) -> Vec<f32> + Copy,
) -> f64 {
    let wins = (0..episodes)
        .filter(|&s| rollout(env, 1000 + s, policy).last().unwrap().is_success)
        .count();
    wins as f64 / episodes as f64
}

/// Checks truncation at T, `NotRunning` afterwards and the action errors.
pub fn check_episode_limits(env: &mut dyn Env) {
    let spec = env.spec().clone();
    let zero = vec![0.0; spec.action_dim];
    assert!(matches!(env.step(&zero), Err(EnvError::NotRunning)));
    env.reset(Some(1)).unwrap();
    assert!(matches!(
        env.step(&vec![0.0; spec.action_dim + 1]),
        Err(EnvError::ActionDim { .. })
    ));
    let mut nan = zero.clone();
    nan[0] = f32::NAN;
    assert!(matches!(env.step(&nan), Err(EnvError::NonFiniteAction)));
    let mut inf = zero.clone();
    inf[spec.action_dim - 1] = f32::INFINITY;
    assert!(matches!(env.step(&inf), Err(EnvError::NonFiniteAction)));
    // Rejected actions take no step: the episode still lasts T steps.
    for t in 1..=spec.max_episode_steps {
        let step = env.step(&zero).unwrap();
        assert_eq!(step.truncated, t == spec.max_episode_steps, "step {t}");
        assert!(!step.terminated);
    }
    assert!(matches!(env.step(&zero), Err(EnvError::NotRunning)));
    env.reset(None).unwrap();
    assert!(env.step(&zero).is_ok());
}

/// Checks that `compute_reward` (and the packed `compute_rewards`) give each step's reward.
pub fn check_step_reward_is_compute_reward(steps: &[Step], env: &dyn Env) {
    let g = env.spec().goal_dim;
    let mut achieved = Vec::new();
    let mut desired = Vec::new();
    for s in steps {
        assert_eq!(
            s.reward,
            env.compute_reward(&s.obs.achieved_goal, &s.obs.desired_goal)
        );
        achieved.extend_from_slice(&s.obs.achieved_goal);
        desired.extend_from_slice(&s.obs.desired_goal);
    }
    let mut out = vec![f32::NAN; achieved.len() / g];
    env.compute_rewards(&achieved, &desired, &mut out);
    let rewards: Vec<f32> = steps.iter().map(|s| s.reward).collect();
    assert_eq!(out, rewards);
}
