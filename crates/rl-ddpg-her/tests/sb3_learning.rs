//! The `sb3` preset learns: plain DDPG with Stable-Baselines3's settings (no HER) solves the
//! physics-free `point_reach` (3-D, 20 episodes of 50 steps per epoch) with its dense reward
//! `−distance`: test success ≥ 0.85 within 60 epochs on seed 0.
//!
//! The preset is used unchanged (400×300), so this is the slowest test of the crate (seed 0:
//! 0.85 first at epoch 29, about 5 minutes on 2 cores; 1000 gradient steps per epoch).
//! Smaller networks are not a shortcut here: 256×256 needs 31 epochs (3.5 minutes), and
//! 128×128 and 64×64 stay below 0.85 for 60 epochs (about 0.45 and 0.2) — the last few
//! centimetres of a dense distance reward need the capacity.

use gadrl_core::{RewardKind, StopRule, Trainer, TrainerConfig};
use gadrl_ddpg_her::PlainDdpgConfig;
use gadrl_tasks::PointReachConfig;

#[test]
fn ddpg_sb3_reaches_085_on_dense_point_reach_within_60_epochs() {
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
        .run(&task, &PlainDdpgConfig::sb3(), 0, None, &mut |r| {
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
