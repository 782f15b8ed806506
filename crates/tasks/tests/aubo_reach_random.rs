mod common;

use common::{check_episode_limits, check_step_reward_is_compute_reward, rollout, success_rate};
use gadrl_core::{Env, EnvConfig, Obs, RewardKind};
use gadrl_tasks::aubo_reach_random::{expert_action, AuboReachRandom, AuboReachRandomConfig};

fn env(reward: RewardKind, seed: u64) -> AuboReachRandom {
    AuboReachRandom::new(&AuboReachRandomConfig { reward }, seed)
}

#[test]
fn spec_and_default_reward() {
    let e = AuboReachRandomConfig::default().build(0).unwrap();
    let s = e.spec();
    assert_eq!(s.name, "aubo_reach_random");
    assert_eq!((s.obs_dim, s.goal_dim, s.action_dim), (8, 4, 4));
    assert_eq!(s.action_low, vec![-1.0; 4]);
    assert_eq!(s.action_high, vec![1.0; 4]);
    assert_eq!(s.max_episode_steps, 200);
    assert_eq!(s.epoch_episodes, 20);
    assert_eq!(AuboReachRandomConfig::default().reward, RewardKind::Dense);
}

#[test]
fn reset_draws_start_and_goal_in_the_joint_range() {
    let mut e = env(RewardKind::Dense, 4);
    let mut starts = Vec::new();
    for _ in 0..200 {
        let obs = e.reset(None).unwrap();
        for x in obs.achieved_goal.iter().chain(&obs.desired_goal) {
            assert!((-1.7..=1.7).contains(x));
        }
        assert_eq!(&obs.observation[..4], &obs.achieved_goal[..]);
        for i in 0..4 {
            let diff = obs.achieved_goal[i] - obs.desired_goal[i];
            assert!((obs.observation[4 + i] - diff).abs() < 1e-6);
        }
        assert_ne!(obs.achieved_goal, obs.desired_goal);
        starts.push(obs.achieved_goal[0]);
    }
    assert!(starts.iter().any(|&x| x > 1.5) && starts.iter().any(|&x| x < -1.5));
}

#[test]
fn seeding_is_deterministic() {
    let (mut a, mut b) = (env(RewardKind::Dense, 1), env(RewardKind::Dense, 1));
    let first = a.reset(None).unwrap();
    assert_eq!(b.reset(None).unwrap(), first);
    let second = a.reset(None).unwrap();
    assert_ne!(second.desired_goal, first.desired_goal);
    assert_ne!(second.achieved_goal, first.achieved_goal);
    let s1 = a.reset(Some(8)).unwrap();
    assert_eq!(a.reset(Some(8)).unwrap(), s1);
    assert_eq!(b.reset(Some(8)).unwrap(), s1);
    let policy = |o: &Obs| vec![-0.5, 0.9, o.observation[0].cos(), 1.0];
    assert_eq!(rollout(&mut a, 3, policy), rollout(&mut b, 3, policy));
}

#[test]
fn joints_move_by_scaled_action_within_the_range() {
    let mut e = env(RewardKind::Dense, 0);
    let q0 = e.reset(Some(0)).unwrap().achieved_goal;
    let s = e.step(&[1.0, -1.0, 0.4, 3.0]).unwrap();
    let want = [q0[0] + 0.05, q0[1] - 0.05, q0[2] + 0.02, q0[3] + 0.05];
    for (q, w) in s.obs.achieved_goal.iter().zip(want) {
        assert!((q - w.clamp(-1.7, 1.7)).abs() < 1e-6, "{q} vs {w}");
    }
    // Pushing one way for a whole episode ends at the joint limit, not beyond.
    for _ in 0..100 {
        e.step(&[1.0, -1.0, 1.0, -1.0]).unwrap();
    }
    let s = e.step(&[1.0, -1.0, 1.0, -1.0]).unwrap();
    assert_eq!(s.obs.achieved_goal, vec![1.7, -1.7, 1.7, -1.7]);
    let s = e.step(&[-1.0, 1.0, 0.0, 0.0]).unwrap();
    assert!((s.obs.achieved_goal[0] - 1.65).abs() < 1e-6);
    assert!((s.obs.achieved_goal[1] + 1.65).abs() < 1e-6);
}

#[test]
fn rewards_and_success_thresholds() {
    let dense = env(RewardKind::Dense, 0);
    let sparse = env(RewardKind::Sparse, 0);
    let g = [0.5, -0.5, 1.0, 0.0];
    let inside = [0.5, -0.5, 1.0, 0.099];
    let outside = [0.5, -0.5, 1.101, 0.0];
    assert!((dense.compute_reward(&inside, &g) + 0.099).abs() < 1e-5);
    assert!((dense.compute_reward(&outside, &g) + 0.101).abs() < 1e-5);
    assert_eq!(sparse.compute_reward(&inside, &g), 0.0);
    assert_eq!(sparse.compute_reward(&outside, &g), -1.0);
}

#[test]
fn step_reward_is_compute_reward_and_success_flips_at_the_threshold() {
    for reward in [RewardKind::Dense, RewardKind::Sparse] {
        let mut e = env(reward, 2);
        let steps = rollout(&mut e, 11, expert_action);
        check_step_reward_is_compute_reward(&steps, &e);
        for s in &steps {
            let d = gadrl_tasks::goal::distance(&s.obs.achieved_goal, &s.obs.desired_goal);
            assert_eq!(s.is_success, d < 0.1);
            if reward == RewardKind::Dense {
                assert_eq!(s.reward, -d);
            }
        }
        assert!(!steps[0].is_success && steps.last().unwrap().is_success);
    }
}

#[test]
fn expert_succeeds_and_doing_nothing_does_not() {
    let mut e = env(RewardKind::Dense, 0);
    let rate = success_rate(&mut e, 50, expert_action);
    assert!(rate >= 0.95, "expert success {rate}");
    let idle = success_rate(&mut e, 50, |_| vec![0.0; 4]);
    assert!(idle < 0.1, "zero policy success {idle}");
}

#[test]
fn truncation_and_errors() {
    check_episode_limits(&mut env(RewardKind::Dense, 0));
}
