//! `mujoco.aubo_reach_dynamic` on the repository's Aubo i5 model.

use gadrl_core::{Env, EnvConfig, RewardKind};
use gadrl_env_mujoco::{AuboDynamicEnv, MujocoAuboReachDynamicConfig};
use gadrl_tasks::aubo_reach_dynamic as spec;
use rand::SeedableRng;

#[test]
fn spec_reset_and_replay() {
    let mut env = MujocoAuboReachDynamicConfig::default().build(0).unwrap();
    let s = env.spec().clone();
    assert_eq!(
        (s.obs_dim, s.goal_dim, s.action_dim, s.max_episode_steps),
        (12, 4, 4, 200)
    );
    let run = |env: &mut Box<dyn Env>| {
        let obs = env.reset(Some(11)).unwrap();
        let mut v = obs.observation.clone();
        for k in 0..4 {
            // The observation is [q, q − goal, q̇·dt], at rest after a reset.
            assert!((v[4 + k] - (obs.achieved_goal[k] - obs.desired_goal[k])).abs() < 1e-6);
            assert_eq!(v[8 + k], 0.0);
            assert!(obs.achieved_goal[k].abs() <= 1.7 && obs.desired_goal[k].abs() <= 1.7);
        }
        for _ in 0..15 {
            let step = env.step(&[0.7, -0.4, 0.2, 1.0]).unwrap();
            assert!(step.reward <= 0.0, "dense reward −d");
            v.extend(step.obs.observation);
        }
        v
    };
    let first = run(&mut env);
    assert_eq!(first, run(&mut env));
    // The episode starts where the shared spec's reset says.
    let obs = env.reset(Some(11)).unwrap();
    let (start, goal) = spec::sample_episode(&mut rand_chacha::ChaCha8Rng::seed_from_u64(11));
    assert_eq!(obs.desired_goal, goal.to_vec());
    for (got, want) in obs.achieved_goal.iter().zip(start) {
        assert!((got - want).abs() < 1e-6);
    }
}

#[test]
fn motion_takes_time_and_the_expert_reaches_the_goal() {
    let mut env = AuboDynamicEnv::new(
        RewardKind::Dense,
        &gadrl_env_mujoco::python::interpreter(None),
        0,
    )
    .unwrap();
    // From rest, one full-speed step moves each joint less than the kinematic 0.05 rad.
    let q0 = env.reset(Some(5)).unwrap().achieved_goal;
    let push: Vec<f32> = q0.iter().map(|q| -q.signum()).collect();
    let q1 = env.step(&push).unwrap().obs.achieved_goal;
    for k in 0..4 {
        let moved = (q1[k] - q0[k]) * push[k];
        assert!(moved > 0.0005 && moved < 0.045, "joint {k} moved {moved}");
    }
    // Let go after a few steps at speed: the arm coasts on.
    for _ in 0..5 {
        env.step(&push).unwrap();
    }
    let before = env.step(&[0.0; 4]).unwrap().obs.achieved_goal;
    let after = env.step(&[0.0; 4]).unwrap().obs.achieved_goal;
    let coast: f32 = (0..4).map(|k| (after[k] - before[k]) * push[k]).sum();
    assert!(coast > 0.005, "coasted {coast}");
    let speeds = env.joint_velocities();
    assert!(speeds.iter().any(|v| v.abs() > 0.05), "{speeds:?}");
    // The observation carries them, scaled by the control step.
    let obs = env.step(&[0.0; 4]).unwrap().obs;
    let speeds = env.joint_velocities();
    for (seen, v) in obs.observation[8..].iter().zip(speeds) {
        assert!((seen - v * 0.04).abs() < 1e-6);
    }

    // The scripted expert ends within 0.1 rad of the goal in at least 90 % of 20 episodes.
    let mut successes = 0;
    for seed in 0..20 {
        let mut obs = env.reset(Some(200 + seed)).unwrap();
        let mut success = false;
        for _ in 0..spec::MAX_EPISODE_STEPS {
            let step = env.step(&spec::expert(&obs)).unwrap();
            success = step.is_success;
            obs = step.obs;
        }
        successes += usize::from(success);
    }
    assert!(successes >= 18, "aubo_reach_dynamic expert: {successes}/20");
}
