//! A fixed-seed DDPG+HER run gives the networks recorded in `fixtures/` — the guard that a
//! refactor of the rollout, the update or their plumbing changed no number. The fixture was
//! written by the code before the shared rollout (`GADRL_WRITE_FIXTURES=1` rewrites it, to be
//! done only for an intended change of behaviour, and said so in the commit).

use gadrl_core::{Agent, EnvConfig, EpochPlan, VecEnv};
use gadrl_ddpg_her::{DdpgAgent, DdpgHerConfig, WithHer};
use gadrl_tasks::PointReachConfig;
use serde::{Deserialize, Serialize};

const FIXTURE: &str = concat!(
    env!("CARGO_MANIFEST_DIR"),
    "/tests/fixtures/ddpg_her_point_reach_seed4.json"
);

#[derive(Serialize, Deserialize)]
struct Networks {
    actor: Vec<f32>,
    critic: Vec<f32>,
}

fn flat(params: &[Vec<f32>]) -> Vec<f32> {
    params.iter().flatten().copied().collect()
}

fn train() -> Networks {
    let task = PointReachConfig::default();
    let spec = task.build(0).expect("task").spec().clone();
    let config = DdpgHerConfig {
        hidden: vec![16, 16],
        batch_size: 32,
        n_batches: 3,
        ..DdpgHerConfig::default()
    };
    let mut agent = DdpgAgent::<WithHer>::new(&config, &spec, 4).expect("agent");
    let mut envs = VecEnv::from_config(&task, 2, 5).expect("envs");
    for epoch in 1..=2 {
        let plan = EpochPlan {
            epoch,
            episodes: 20,
        };
        agent.train_epoch(&mut envs, &plan).expect("epoch");
    }
    Networks {
        actor: flat(agent.networks().actor.params()),
        critic: flat(agent.networks().critic.params()),
    }
}

#[test]
fn a_fixed_seed_run_gives_the_recorded_networks() {
    let now = train();
    if std::env::var_os("GADRL_WRITE_FIXTURES").is_some() {
        let json = serde_json::to_string(&now).expect("json");
        std::fs::write(FIXTURE, json).expect("fixture written");
        return;
    }
    let text = std::fs::read_to_string(FIXTURE).expect("fixture");
    let recorded: Networks = serde_json::from_str(&text).expect("fixture json");
    for (name, a, b) in [
        ("actor", &now.actor, &recorded.actor),
        ("critic", &now.critic, &recorded.critic),
    ] {
        assert_eq!(a.len(), b.len(), "{name}: parameter count");
        // Tolerance for another CPU's kernels (FMA or not); on one machine they are equal.
        for (i, (x, y)) in a.iter().zip(b).enumerate() {
            assert!(
                (x - y).abs() <= 1e-4 * (1.0 + y.abs()),
                "{name} parameter {i}: {x} now, {y} recorded"
            );
        }
    }
}
