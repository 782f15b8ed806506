//! `mujoco.door_reach` on the repository's MJCF model.

use gadrl_core::{Env, EnvConfig};
use gadrl_env_mujoco::MujocoDoorReachConfig;
use gadrl_tasks::door;

#[test]
fn door_reach_spec_reset_and_expert() {
    let mut env = MujocoDoorReachConfig::default().build(0).unwrap();
    let s = env.spec().clone();
    assert_eq!(
        (s.obs_dim, s.goal_dim, s.action_dim, s.max_episode_steps),
        (21, 3, 3, 50)
    );
    // Same seed, same reset and trajectory.
    let run = |env: &mut Box<dyn Env>| {
        let mut v = env.reset(Some(4)).unwrap().observation;
        for _ in 0..10 {
            v.extend(env.step(&[0.3, 0.1, -0.2]).unwrap().obs.observation);
        }
        v
    };
    let first = run(&mut env);
    assert_eq!(first, run(&mut env));
    // target − grip is the difference of the first two blocks.
    for k in 0..3 {
        assert!((first[6 + k] - (first[3 + k] - first[k])).abs() < 1e-6);
    }
    // The scripted expert reaches the target point in at least 90 % of 50 episodes.
    let mut successes = 0;
    for seed in 0..50 {
        let mut obs = env.reset(Some(100 + seed)).unwrap();
        let mut success = false;
        for _ in 0..50 {
            let step = env.step(&door::reach_expert(&obs)).unwrap();
            success = step.is_success;
            obs = step.obs;
        }
        successes += usize::from(success);
    }
    assert!(successes >= 45, "door_reach expert: {successes}/50");
}
