//! The learning outcome the paper rests on, on the physics-free `point_reach` (sparse, 3-D):
//! with HER the agent solves it within 10 epochs; without HER, same settings, it does not.
//!
//! Settings: the baselines preset with 2×64 hidden layers (so the test runs in seconds) and
//! polyak 0.8. With the preset's polyak 0.95 the same agent needs about 18 epochs here
//! (seed 0: 0.55 at epoch 16, ≥ 0.85 from epoch 18) — tuning matters, which is the paper's
//! point.

use gadrl_core::{StopRule, Trainer, TrainerConfig};
use gadrl_ddpg_her::{DdpgConfig, DdpgHerConfig, PlainDdpgConfig, Variant};
use gadrl_tasks::PointReachConfig;

fn trainer(run_to_cap: bool) -> Trainer {
    Trainer::new(TrainerConfig {
        max_epochs: 10,
        stop: StopRule::FirstReach { threshold: 0.85 },
        run_to_cap,
        ..TrainerConfig::default()
    })
}

fn settings<V: Variant>() -> DdpgConfig<V> {
    DdpgConfig {
        hidden: vec![64, 64],
        polyak: 0.8,
        ..DdpgConfig::default()
    }
}

#[test]
fn ddpg_her_reaches_085_within_10_epochs_and_ddpg_does_not() {
    let task = PointReachConfig::default();
    let her: DdpgHerConfig = settings();
    let outcome = trainer(false)
        .run(&task, &her, 0, None, &mut |r| {
            eprintln!(
                "ddpg_her epoch {} success {:.2} ({:.1} s)",
                r.epoch, r.test_success_rate, r.wall_s
            )
        })
        .expect("ddpg_her trains");
    let reached = outcome
        .epochs_to_target
        .expect("ddpg_her reaches 0.85 within 10 epochs");
    assert!(reached <= 10, "{reached}");

    let plain: PlainDdpgConfig = settings();
    let outcome = trainer(true)
        .run(&task, &plain, 0, None, &mut |r| {
            eprintln!(
                "ddpg epoch {} success {:.2} ({:.1} s)",
                r.epoch, r.test_success_rate, r.wall_s
            )
        })
        .expect("ddpg trains");
    assert_eq!(outcome.records.len(), 10);
    let last = outcome.records.last().map_or(1.0, |r| r.test_success_rate);
    assert!(
        last <= 0.3,
        "ddpg without HER reached {last} after 10 epochs"
    );
}

/// aubo_reach's action is the new joint state in ±1.7 and two goal joints (−1.676, 1.391) lie
/// beyond ±1: with `max_u` following the task's bound the default agent solves it (seed 0:
/// 1.0 from epoch 2; the paper reports 16 epochs to its 10-consecutive rule), where a fixed
/// `max_u = 1` never succeeded.
#[test]
fn default_ddpg_her_solves_aubo_reach_within_30_epochs() {
    let trainer = Trainer::new(TrainerConfig {
        max_epochs: 30,
        ..TrainerConfig::default()
    });
    let outcome = trainer
        .run(
            &gadrl_tasks::AuboReachConfig::default(),
            &DdpgHerConfig::default(),
            0,
            None,
            &mut |r| {
                eprintln!(
                    "aubo_reach epoch {} success {:.2}",
                    r.epoch, r.test_success_rate
                )
            },
        )
        .expect("ddpg_her trains on aubo_reach");
    let reached = outcome
        .epochs_to_target
        .expect("success ≥ 0.85 within 30 epochs");
    assert!(reached <= 30, "{reached}");
}
