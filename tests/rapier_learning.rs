//! Default DDPG+HER learns rapier.fetch_reach: test success ≥ 0.85 within 10 epochs on seed 0.

use gadrl::core::{AgentConfig, EnvConfig, StopRule, Trainer, TrainerConfig};
use serde_json::json;

#[test]
fn default_ddpg_her_solves_rapier_fetch_reach_within_10_epochs() {
    let task: Box<dyn EnvConfig> =
        serde_json::from_value(json!({ "type": "rapier.fetch_reach" })).unwrap();
    let agent: Box<dyn AgentConfig> =
        serde_json::from_value(json!({ "type": "ddpg_her" })).unwrap();
    let trainer = Trainer::new(TrainerConfig {
        max_epochs: 10,
        stop: StopRule::default(),
        ..TrainerConfig::default()
    });
    let outcome = trainer
        .run(task.as_ref(), agent.as_ref(), 0, None, &mut |r| {
            println!("epoch {}: success {:.2}", r.epoch, r.test_success_rate)
        })
        .unwrap();
    let reached = outcome.epochs_to_target;
    assert!(
        reached.is_some_and(|e| e <= 10),
        "not reached: {:?}",
        outcome.success_curve()
    );
}
