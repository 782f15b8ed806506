//! The Fetch experts of gadrl-tasks, from observations alone, on real MuJoCo.

use gadrl_core::{Env, RewardKind};
use gadrl_env_mujoco::python::interpreter;
use gadrl_env_mujoco::python::PythonFetchEnv as FetchEnv;
use gadrl_tasks::{fetch_expert, FetchKind};

fn success_rate(kind: FetchKind, episodes: u64) -> f64 {
    let expert = fetch_expert::expert(kind);
    let mut env = FetchEnv::new(kind, RewardKind::Sparse, &interpreter(None), kind.name()).unwrap();
    let mut successes = 0;
    for seed in 0..episodes {
        let mut obs = env.reset(Some(1000 + seed)).unwrap();
        let mut success = false;
        for _ in 0..50 {
            let step = env.step(&expert(&obs)).unwrap();
            success = step.is_success;
            obs = step.obs;
        }
        successes += usize::from(success);
    }
    successes as f64 / episodes as f64
}

#[test]
fn experts_succeed_on_reach_push_and_pick_and_place() {
    for kind in [FetchKind::Reach, FetchKind::Push, FetchKind::PickAndPlace] {
        let rate = success_rate(kind, 50);
        eprintln!("{kind:?}: {rate:.2}");
        assert!(
            rate >= 0.9,
            "{kind:?} expert succeeded in {rate:.2} of 50 episodes"
        );
    }
}

#[test]
fn the_slide_expert_sometimes_lands_the_puck() {
    // Measured 0.30 over these episodes; a broken expert lands none.
    let rate = success_rate(FetchKind::Slide, 30);
    eprintln!("Slide: {rate:.2}");
    assert!(
        rate >= 0.2,
        "slide expert succeeded in {rate:.2} of 30 episodes"
    );
}
