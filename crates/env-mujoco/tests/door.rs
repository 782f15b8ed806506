//! `mujoco.door_reach` and `mujoco.door_open` on the repository's MJCF model.

use gadrl_core::{Env, EnvConfig, Obs};
use gadrl_env_mujoco::{DoorEnv, MujocoDoorOpenConfig, MujocoDoorReachConfig};
use gadrl_tasks::door::{self, DoorTask};
use rand::SeedableRng;

/// Successes of `expert` over 50 seeded episodes, judged at the last step.
fn expert_successes(env: &mut dyn Env, expert: fn(&Obs) -> Vec<f32>) -> usize {
    (0..50)
        .filter(|seed| {
            let mut obs = env.reset(Some(100 + seed)).unwrap();
            let mut success = false;
            for _ in 0..env.spec().max_episode_steps {
                let step = env.step(&expert(&obs)).unwrap();
                success = step.is_success;
                obs = step.obs;
            }
            success
        })
        .count()
}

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
    let successes = expert_successes(env.as_mut(), door::reach_expert);
    assert!(successes >= 45, "door_reach expert: {successes}/50");
}

#[test]
fn door_open_goal_is_the_hinge_and_the_expert_pushes_it_open() {
    let mut env = MujocoDoorOpenConfig::default().build(0).unwrap();
    let s = env.spec().clone();
    assert_eq!((s.obs_dim, s.goal_dim, s.action_dim), (21, 1, 3));
    // The episode starts where the shared spec's reset says.
    let obs = env.reset(Some(7)).unwrap();
    let start = door::sample_reset(&mut rand_chacha::ChaCha8Rng::seed_from_u64(7));
    assert_eq!(obs.desired_goal, vec![door::OPEN_ANGLE]);
    assert!((obs.achieved_goal[0] - start.hinge).abs() < 1e-6);
    for k in 0..3 {
        assert!((obs.observation[k] - start.grip[k]).abs() < 1e-6);
    }
    // Standing still opens nothing: no success, sparse reward −1.
    let step = env.step(&[0.0; 3]).unwrap();
    assert!(!step.is_success && step.reward == -1.0);
    // The gripper is solid: pushing the handle swings the door (it must not pass through).
    let successes = expert_successes(env.as_mut(), DoorTask::Open.expert());
    assert!(successes >= 45, "door_open expert: {successes}/50");
}

#[test]
fn door_hinge_angle_is_the_open_task_achieved_goal() {
    let mut env = DoorEnv::new(
        DoorTask::Open,
        Default::default(),
        &gadrl_env_mujoco::python::interpreter(None),
        0,
    )
    .unwrap();
    let mut obs = env.reset(Some(3)).unwrap();
    for _ in 0..20 {
        obs = env.step(&door::open_expert(&obs)).unwrap().obs;
    }
    let hinge = env.hinge_angle().unwrap();
    assert!((obs.achieved_goal[0] - hinge).abs() < 1e-6);
    assert!(hinge > door::OPEN_ANGLE, "after 20 pushing steps: {hinge}");
    assert!(
        hinge <= door::HINGE_RANGE.1 + 0.02,
        "past the stop: {hinge}"
    );
}

/// `DoorEnv::new` runs on the bridge a config runs on by default (native); it defaulted to
/// the Python bridge.
#[test]
fn door_env_new_runs_on_the_configs_default_bridge() {
    let env = DoorEnv::new(
        DoorTask::Reach,
        Default::default(),
        &gadrl_env_mujoco::python::interpreter(None),
        0,
    )
    .unwrap();
    assert_eq!(env.bridge(), MujocoDoorReachConfig::default().bridge);
    assert_eq!(env.bridge(), MujocoDoorOpenConfig::default().bridge);
    assert_eq!(env.bridge(), gadrl_env_mujoco::Bridge::Native);
}
