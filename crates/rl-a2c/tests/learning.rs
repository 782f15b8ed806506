//! A2C with Stable-Baselines3's defaults learns dense `point_reach` (3-D, 20 episodes of 50
//! steps per epoch): test success ≥ 0.85 within 60 epochs on seed 0.

use gadrl_a2c::A2cConfig;
use gadrl_core::{RewardKind, StopRule, Trainer, TrainerConfig};
use gadrl_tasks::PointReachConfig;

#[test]
fn a2c_reaches_085_on_dense_point_reach_within_60_epochs() {
    let task = PointReachConfig {
        reward: RewardKind::Dense,
        ..PointReachConfig::default()
    };
    let trainer = Trainer::new(TrainerConfig {
        max_epochs: 60,
        stop: StopRule::FirstReach { threshold: 0.85 },
        ..TrainerConfig::default()
    });
    let outcome = trainer
        .run(&task, &A2cConfig::default(), 0, None, &mut |r| {
            eprintln!(
                "a2c epoch {} success {:.2} return {:.1} ({:.1} s) {:?}",
                r.epoch, r.test_success_rate, r.test_mean_return, r.wall_s, r.diagnostics
            )
        })
        .expect("a2c trains");
    let reached = outcome
        .epochs_to_target
        .expect("a2c reaches 0.85 within 60 epochs");
    assert!(reached <= 60, "{reached}");
}
