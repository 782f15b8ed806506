mod common;

use common::{check_episode_limits, check_step_reward_is_compute_reward, rollout, success_rate};
use gadrl_core::{Env, EnvConfig, RewardKind};
use gadrl_tasks::point_reach::{expert_action, PointReach, PointReachConfig};

fn env(dim: usize, reward: RewardKind, seed: u64) -> PointReach {
    PointReach::new(&PointReachConfig { reward, dim }, seed).unwrap()
}

#[test]
fn spec_follows_dim() {
    for dim in [1, 3, 64] {
        let e = env(dim, RewardKind::Sparse, 0);
        let s = e.spec();
        assert_eq!(s.name, "point_reach");
        assert_eq!((s.obs_dim, s.goal_dim, s.action_dim), (dim, dim, dim));
        assert_eq!(s.action_low, vec![-1.0; dim]);
        assert_eq!(s.action_high, vec![1.0; dim]);
        assert_eq!(s.max_episode_steps, 50);
        assert_eq!(s.epoch_episodes, 20);
        assert_eq!(s.dt, 0.04);
    }
    let built = PointReachConfig::default().build(0).unwrap();
    assert_eq!(built.spec().obs_dim, 3);
}

#[test]
fn reset_starts_at_origin_with_goals_in_range() {
    let mut e = env(5, RewardKind::Sparse, 3);
    let mut seen_far = false;
    for _ in 0..200 {
        let obs = e.reset(None).unwrap();
        assert_eq!(obs.observation, vec![0.0; 5]);
        assert_eq!(obs.achieved_goal, vec![0.0; 5]);
        assert_eq!(obs.desired_goal.len(), 5);
        assert!(obs.desired_goal.iter().all(|g| (-0.5..=0.5).contains(g)));
        seen_far |= obs.desired_goal.iter().any(|g| g.abs() > 0.45);
    }
    assert!(seen_far, "goals should cover the whole range");
}

#[test]
fn seeding_is_deterministic() {
    let (mut a, mut b) = (env(3, RewardKind::Dense, 9), env(3, RewardKind::Dense, 9));
    // Same build seed: same stream of goals under reset(None).
    let goals_a: Vec<_> = (0..5).map(|_| a.reset(None).unwrap()).collect();
    let goals_b: Vec<_> = (0..5).map(|_| b.reset(None).unwrap()).collect();
    assert_eq!(goals_a, goals_b);
    // reset(None) continues the stream: consecutive goals differ.
    assert_ne!(goals_a[0].desired_goal, goals_a[1].desired_goal);
    // Another build seed gives other goals.
    let mut c = env(3, RewardKind::Dense, 10);
    assert_ne!(c.reset(None).unwrap(), goals_a[0]);
    // reset(Some(s)) twice gives the same observation, then None continues from there.
    let first = a.reset(Some(42)).unwrap();
    let next = a.reset(None).unwrap();
    assert_eq!(b.reset(Some(42)).unwrap(), first);
    assert_ne!(next.desired_goal, first.desired_goal);
    assert_eq!(b.reset(None).unwrap(), next);
    assert_eq!(a.reset(Some(42)).unwrap(), first);
    assert_eq!(c.reset(Some(42)).unwrap(), first);
    // Same seed, same actions: the same trajectory.
    let policy = |o: &gadrl_core::Obs| vec![0.3, -0.7, (o.observation[0] * 10.0).sin()];
    let ta = rollout(&mut a, 5, policy);
    let tb = rollout(&mut b, 5, policy);
    assert_eq!(ta, tb);
    assert_ne!(ta, rollout(&mut b, 6, policy));
}

#[test]
fn point_moves_by_scaled_clipped_action() {
    let mut e = env(3, RewardKind::Sparse, 0);
    e.reset(Some(0)).unwrap();
    let s = e.step(&[1.0, -0.5, 0.2]).unwrap();
    let want = [0.05, -0.025, 0.01];
    for (p, w) in s.obs.observation.iter().zip(want) {
        assert!((p - w).abs() < 1e-7, "{p} vs {w}");
    }
    assert_eq!(s.obs.observation, s.obs.achieved_goal);
    // Out-of-bounds actions are clipped to [-1, 1].
    let s = e.step(&[5.0, -3.0, 0.0]).unwrap();
    let want = [0.1, -0.075, 0.01];
    for (p, w) in s.obs.observation.iter().zip(want) {
        assert!((p - w).abs() < 1e-6, "{p} vs {w}");
    }
    // The goal stays put during the episode.
    let goal = s.obs.desired_goal.clone();
    assert_eq!(e.step(&[0.0; 3]).unwrap().obs.desired_goal, goal);
}

#[test]
fn rewards_and_success_on_hand_made_goals() {
    for reward in [RewardKind::Sparse, RewardKind::Dense] {
        let e = env(2, reward, 0);
        let near = e.compute_reward(&[0.0, 0.0], &[0.03, 0.04]); // d = 0.05 exactly-ish
        let inside = e.compute_reward(&[0.0, 0.0], &[0.0, 0.049]);
        let outside = e.compute_reward(&[0.0, 0.0], &[0.0, 0.051]);
        let far = e.compute_reward(&[0.1, 0.1], &[0.4, 0.5]);
        match reward {
            RewardKind::Sparse => {
                assert_eq!(inside, 0.0);
                assert_eq!(outside, -1.0);
                assert_eq!(far, -1.0);
                assert!(near == 0.0 || near == -1.0);
            }
            RewardKind::Dense => {
                assert!((inside + 0.049).abs() < 1e-6);
                assert!((outside + 0.051).abs() < 1e-6);
                assert!((far + 0.5).abs() < 1e-6);
            }
        }
    }
}

#[test]
fn step_reward_and_success_follow_the_state_after_the_step() {
    for reward in [RewardKind::Sparse, RewardKind::Dense] {
        let mut e = env(1, reward, 0);
        // Find a seed whose goal lies far enough out to approach it in small steps.
        let (seed, goal) = (0..)
            .map(|s| (s, e.reset(Some(s)).unwrap().desired_goal[0]))
            .find(|(_, g)| *g > 0.3)
            .unwrap();
        e.reset(Some(seed)).unwrap();
        // Go to 0.06 short of the goal, then step across the threshold.
        let mut pos = 0.0f32;
        let target = goal - 0.06;
        while target - pos > 0.05 {
            e.step(&[1.0]).unwrap();
            pos += 0.05;
        }
        let a = (target - pos) / 0.05;
        let mut s = e.step(&[a]).unwrap();
        let mut steps = vec![s.clone()];
        // d goes 0.06 → 0.052 → 0.048 → 0.0: across the 0.05 threshold, both sides.
        for (a, expect_success) in [(0.16, false), (0.08, true), (0.96, true)] {
            s = e.step(&[a]).unwrap();
            let d = (s.obs.achieved_goal[0] - goal).abs();
            assert_eq!(s.is_success, expect_success, "d = {d}");
            let want = match reward {
                RewardKind::Sparse => -f32::from(u8::from(!expect_success)),
                RewardKind::Dense => -d,
            };
            assert!((s.reward - want).abs() < 1e-6, "{} vs {want}", s.reward);
            steps.push(s.clone());
        }
        assert!(!steps[0].is_success);
        check_step_reward_is_compute_reward(&steps, &e);
    }
}

#[test]
fn compute_reward_equals_step_reward_along_trajectories() {
    for reward in [RewardKind::Sparse, RewardKind::Dense] {
        let mut e = env(3, reward, 1);
        let steps = rollout(&mut e, 77, |o| {
            expert_action(o).iter().map(|a| a * 0.3).collect()
        });
        assert!(steps.iter().any(|s| s.is_success) && steps.iter().any(|s| !s.is_success));
        check_step_reward_is_compute_reward(&steps, &e);
    }
}

#[test]
fn truncation_and_errors() {
    check_episode_limits(&mut env(3, RewardKind::Sparse, 0));
    check_episode_limits(&mut env(1, RewardKind::Dense, 0));
}

#[test]
fn expert_succeeds_and_doing_nothing_does_not() {
    let mut e = env(3, RewardKind::Sparse, 0);
    let rate = success_rate(&mut e, 100, expert_action);
    assert!(rate >= 0.95, "expert success {rate}");
    let idle = success_rate(&mut e, 100, |_| vec![0.0; 3]);
    assert!(idle < 0.1, "zero policy success {idle}");
}

#[test]
fn expert_action_is_clipped_and_points_at_the_goal() {
    let obs = gadrl_core::Obs {
        observation: vec![0.0, 0.0],
        achieved_goal: vec![0.0, 0.0],
        desired_goal: vec![0.4, -0.2],
    };
    assert_eq!(expert_action(&obs), vec![1.0, -0.5]);
}
