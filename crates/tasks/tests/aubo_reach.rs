mod common;

use common::{check_episode_limits, check_step_reward_is_compute_reward, rollout};
use gadrl_core::{Env, EnvConfig, RewardKind};
use gadrl_tasks::aubo::FIXED_GOAL;
use gadrl_tasks::aubo_reach::{expert_action, AuboReach, AuboReachConfig};

fn env(reward: RewardKind) -> AuboReach {
    AuboReach::new(&AuboReachConfig { reward }, 0)
}

#[test]
fn spec_is_the_papers() {
    let e = AuboReachConfig::default().build(0).unwrap();
    let s = e.spec();
    assert_eq!(s.name, "aubo_reach");
    assert_eq!((s.obs_dim, s.goal_dim, s.action_dim), (8, 4, 4));
    assert_eq!(s.action_low, vec![-1.7; 4]);
    assert_eq!(s.action_high, vec![1.7; 4]);
    assert_eq!(s.max_episode_steps, 50);
    assert_eq!(s.epoch_episodes, 20);
    assert_eq!(AuboReachConfig::default().reward, RewardKind::Sparse);
}

#[test]
fn fixed_start_and_goal() {
    let mut e = env(RewardKind::Sparse);
    for seed in [None, Some(1), Some(2), None] {
        let obs = e.reset(seed).unwrap();
        assert_eq!(obs.achieved_goal, vec![0.0; 4]);
        assert_eq!(obs.desired_goal, vec![-0.503, 0.605, -1.676, 1.391]);
        assert_eq!(
            obs.observation,
            vec![0.0, 0.0, 0.0, 0.0, 0.503, -0.605, 1.676, -1.391]
        );
    }
}

#[test]
fn action_sets_the_clipped_joint_state() {
    let mut e = env(RewardKind::Sparse);
    e.reset(None).unwrap();
    let s = e.step(&[2.0, -3.0, 0.5, -0.25]).unwrap();
    assert_eq!(s.obs.achieved_goal, vec![1.7, -1.7, 0.5, -0.25]);
    assert_eq!(&s.obs.observation[..4], &[1.7, -1.7, 0.5, -0.25]);
    let rel = s.obs.observation[4..].iter();
    for ((r, q), g) in rel.zip(&s.obs.achieved_goal).zip(FIXED_GOAL) {
        assert!((r - (q - g)).abs() < 1e-6);
    }
    // The next action replaces the state; it does not add to it.
    let s = e.step(&[0.1, 0.1, 0.1, 0.1]).unwrap();
    assert_eq!(s.obs.achieved_goal, vec![0.1; 4]);
}

#[test]
fn rewards_and_success_thresholds() {
    let sparse = env(RewardKind::Sparse);
    let dense = env(RewardKind::Dense);
    let g = FIXED_GOAL;
    let inside = [g[0] + 0.099, g[1], g[2], g[3]];
    let outside = [g[0], g[1] - 0.101, g[2], g[3]];
    assert_eq!(sparse.compute_reward(&inside, &g), 0.0);
    assert_eq!(sparse.compute_reward(&outside, &g), -1.0);
    assert!((dense.compute_reward(&inside, &g) + 0.099).abs() < 1e-5);
    assert!((dense.compute_reward(&outside, &g) + 0.101).abs() < 1e-5);

    for (reward, e) in [(RewardKind::Sparse, sparse), (RewardKind::Dense, dense)] {
        let mut e = e;
        e.reset(None).unwrap();
        let s_in = e.step(&inside).unwrap();
        let s_out = e.step(&outside).unwrap();
        let s_start = e.step(&[0.0; 4]).unwrap();
        assert!(s_in.is_success);
        assert!(!s_out.is_success);
        assert!(!s_start.is_success);
        if reward == RewardKind::Sparse {
            assert_eq!((s_in.reward, s_out.reward), (0.0, -1.0));
        } else {
            let d0 = FIXED_GOAL.iter().map(|x| x * x).sum::<f32>().sqrt();
            assert!((s_start.reward + d0).abs() < 1e-5);
        }
        check_step_reward_is_compute_reward(&[s_in, s_out, s_start], &e);
    }
}

#[test]
fn expert_solves_it_in_one_step() {
    let mut e = env(RewardKind::Sparse);
    let steps = rollout(&mut e, 0, expert_action);
    assert_eq!(steps.len(), 50);
    assert!(steps.iter().all(|s| s.is_success && s.reward == 0.0));
}

#[test]
fn truncation_and_errors() {
    check_episode_limits(&mut env(RewardKind::Sparse));
}
