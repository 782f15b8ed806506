//! The `sb3` preset learns: plain DDPG with Stable-Baselines3's settings (no HER) solves the
//! physics-free `point_reach` (3-D, 20 episodes of 50 steps per epoch) with its dense reward
//! `−distance`: test success ≥ 0.85 within 60 epochs on seed 0.
//!
//! The preset with 256×256 hidden layers instead of its 400×300, to keep the suite short
//! (1000 gradient steps per epoch, each stepping the critic before the actor's gradient, as
//! SB3 does; seed 0: 0.85 first at epoch 19, about 2.3 minutes on 2 cores; the full 400×300
//! reaches it at epoch 23, and the `sb3_1x` preset's 400×300 at epoch 26). With both
//! gradients taken before either step (`update_order = "simultaneous"`, what this preset did
//! before) it was epoch 31 (400×300: 29), and smaller networks were no shortcut: 128×128 and
//! 64×64 stayed below 0.85 for 60 epochs (about 0.45 and 0.2) — the last few centimetres of
//! a dense distance reward need the capacity.

use gadrl_core::{RewardKind, StopRule, Trainer, TrainerConfig};
use gadrl_ddpg_her::PlainDdpgConfig;
use gadrl_tasks::PointReachConfig;

#[test]
fn ddpg_sb3_reaches_085_on_dense_point_reach_within_60_epochs() {
    let task = PointReachConfig {
        reward: RewardKind::Dense,
        ..PointReachConfig::default()
    };
    let config = PlainDdpgConfig {
        hidden: vec![256, 256],
        ..PlainDdpgConfig::sb3()
    };
    let trainer = Trainer::new(TrainerConfig {
        max_epochs: 60,
        stop: StopRule::FirstReach { threshold: 0.85 },
        ..TrainerConfig::default()
    });
    let outcome = trainer
        .run(&task, &config, 0, None, &mut |r| {
            eprintln!(
                "ddpg sb3 epoch {} success {:.2} return {:.2} ({:.1} s) {:?}",
                r.epoch, r.test_success_rate, r.test_mean_return, r.wall_s, r.diagnostics
            )
        })
        .expect("ddpg trains");
    let reached = outcome
        .epochs_to_target
        .expect("ddpg sb3 reaches 0.85 within 60 epochs");
    assert!(reached <= 60, "{reached}");
}
