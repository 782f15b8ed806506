//! Train each of the paper's four methods once on point_reach and compare epochs to 0.85.
//!
//! `cargo run --release --example compare_agents`
//!
//! Every agent goes through the same `Trainer`: an epoch is the task's episodes × T env
//! steps of the agent's own learning, then the same greedy test, so the epochs compare.
//! DDPG+HER runs on the sparse reward it was made for; PPO, A2C and Stable-Baselines3's
//! DDPG on the dense one, as the paper ran its baselines. About four minutes on two cores,
//! most of it Stable-Baselines3's DDPG (one update of 256 transitions per env step).

use gadrl::a2c::A2cConfig;
use gadrl::core::{AgentConfig, RewardKind, StopRule, Trainer, TrainerConfig};
use gadrl::ddpg_her::{DdpgHerConfig, PlainDdpgConfig};
use gadrl::ppo::PpoConfig;
use gadrl::tasks::PointReachConfig;

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let trainer = Trainer::new(TrainerConfig {
        max_epochs: 60,
        stop: StopRule::FirstReach { threshold: 0.85 },
        ..TrainerConfig::default()
    });
    let task = |reward| PointReachConfig {
        reward,
        ..PointReachConfig::default()
    };
    let methods: Vec<(&str, RewardKind, Box<dyn AgentConfig>)> = vec![
        (
            "DDPG+HER",
            RewardKind::Sparse,
            Box::new(DdpgHerConfig {
                hidden: vec![64, 64],
                ..DdpgHerConfig::default()
            }),
        ),
        ("PPO", RewardKind::Dense, Box::new(PpoConfig::default())),
        ("A2C", RewardKind::Dense, Box::new(A2cConfig::default())),
        (
            "DDPG (sb3, 256×256)",
            RewardKind::Dense,
            Box::new(PlainDdpgConfig {
                hidden: vec![256, 256],
                ..PlainDdpgConfig::sb3()
            }),
        ),
    ];
    println!(
        "{:<22} {:>8} {:>10} {:>8}",
        "method", "epochs", "env steps", "wall s"
    );
    for (name, reward, agent) in methods {
        let outcome = trainer.run(&task(reward), agent.as_ref(), 0, None, &mut |_| {})?;
        let last = outcome.records.last();
        match outcome.epochs_to_target {
            Some(e) => println!(
                "{name:<22} {e:>8} {:>10} {:>8.1}",
                last.map_or(0, |r| r.env_steps),
                last.map_or(0.0, |r| r.wall_s)
            ),
            None => println!(
                "{name:<22} {:>8} (success {:.2} after 60 epochs)",
                "—",
                last.map_or(0.0, |r| r.test_success_rate)
            ),
        }
    }
    Ok(())
}
