//! The Trainer on a physics-free task with a scripted learner whose skill grows per epoch.

use gadrl::core::{
    ActMode, Agent, AgentConfig, AgentError, EnvSpec, EpochPlan, EpochStats, Obs, StopRule,
    TrainError, Trainer, TrainerConfig, VecEnv,
};
use gadrl::tasks::PointReachConfig;
use serde::{Deserialize, Serialize};

/// Moves straight to the goal with probability `skill` per step, else stands still; skill
/// grows by `rate` per epoch. A NaN rate makes it diverge.
#[derive(Debug, Clone, Serialize, Deserialize)]
struct Scripted {
    rate: f64,
}

struct ScriptedAgent {
    skill: f64,
    rate: f64,
}

#[typetag::serde(name = "test_scripted")]
impl AgentConfig for Scripted {
    fn build(&self, _spec: &EnvSpec, _seed: u64) -> Result<Box<dyn Agent>, AgentError> {
        Ok(Box::new(ScriptedAgent {
            skill: 0.0,
            rate: self.rate,
        }))
    }
    fn n_envs(&self) -> usize {
        2
    }
}

impl Agent for ScriptedAgent {
    fn act(&mut self, obs: &Obs, _: ActMode, action: &mut [f32]) -> Result<(), AgentError> {
        let a = gadrl::tasks::point_reach::expert_action(obs);
        // Deterministic "skill": the agent acts on the goal only for goals it has learnt.
        let learnt = (obs.desired_goal[0] + 0.5) as f64 <= self.skill;
        for (o, e) in action.iter_mut().zip(a) {
            *o = if learnt { e } else { 0.0 };
        }
        Ok(())
    }

    fn train_epoch(
        &mut self,
        envs: &mut VecEnv,
        plan: &EpochPlan,
    ) -> Result<EpochStats, AgentError> {
        self.skill += self.rate;
        if !self.skill.is_finite() {
            return Err(AgentError::Diverged("skill is NaN".into()));
        }
        // Touch the envs as a learner would: one step each, to check the VecEnv is live.
        envs.reset(Some(u64::from(plan.epoch)))?;
        let zeros = vec![vec![0.0; envs.spec().action_dim]; envs.len()];
        envs.step(&zeros)?;
        Ok(EpochStats {
            episodes: plan.episodes as u64,
            env_steps: (plan.episodes * 50) as u64,
            gradient_steps: 400,
            diagnostics: vec![("skill".into(), self.skill)],
        })
    }

    fn save(&self, _: &std::path::Path) -> Result<(), AgentError> {
        Ok(())
    }
    fn load(&mut self, _: &std::path::Path) -> Result<(), AgentError> {
        Ok(())
    }
}

fn trainer(stop: StopRule, max_epochs: u32, run_to_cap: bool) -> Trainer {
    Trainer::new(TrainerConfig {
        n_test_episodes: 40,
        max_epochs,
        stop,
        run_to_cap,
    })
}

fn run(
    t: &Trainer,
    rate: f64,
    bound: Option<u32>,
) -> Result<gadrl::core::TrainOutcome, TrainError> {
    let mut seen = 0;
    let out = t.run(
        &PointReachConfig::default(),
        &Scripted { rate },
        11,
        bound,
        &mut |r| {
            seen += 1;
            assert_eq!(r.epoch, seen);
        },
    );
    if let Ok(o) = &out {
        assert_eq!(o.records.len(), seen as usize);
    }
    out
}

#[test]
fn success_grows_with_skill_and_first_reach_stops_the_run() {
    let t = trainer(StopRule::default(), 30, false);
    let o = run(&t, 0.1, None).unwrap();
    let curve = o.success_curve();
    assert!(curve[0] < 0.3, "{curve:?}");
    let target = o.epochs_to_target.expect("reaches 0.85");
    // Skill 0.1 per epoch covers the goal range [0, 1] in 10 epochs; 0.85 needs ~9.
    assert!((7..=10).contains(&target), "target at {target}: {curve:?}");
    assert_eq!(o.epochs_run(), target);
    let last = o.records.last().unwrap();
    assert_eq!(last.episodes, 20 * u64::from(target));
    assert_eq!(last.env_steps, 1000 * u64::from(target));
    assert_eq!(last.gradient_steps, 400 * u64::from(target));
    assert!(last.test_mean_return > -50.0 && last.test_mean_return < 0.0);
    assert!(last.wall_s >= o.records[0].wall_s);
    // The agent's diagnostics reach the epoch's record as they were reported.
    for r in &o.records {
        let skill = 0.1 * f64::from(r.epoch);
        assert_eq!(r.diagnostics.len(), 1);
        assert_eq!(r.diagnostics[0].0, "skill");
        assert!(
            (r.diagnostics[0].1 - skill).abs() < 1e-9,
            "{:?}",
            r.diagnostics
        );
    }
}

#[test]
fn the_same_seed_gives_the_same_curve() {
    let t = trainer(StopRule::default(), 12, true);
    let strip = |o: gadrl::core::TrainOutcome| {
        o.records
            .iter()
            .map(|r| (r.test_success_rate, r.test_mean_return))
            .collect::<Vec<_>>()
    };
    assert_eq!(
        strip(run(&t, 0.1, None).unwrap()),
        strip(run(&t, 0.1, None).unwrap())
    );
}

#[test]
fn the_bound_prunes_and_the_cap_ends_never_reaching_runs() {
    let t = trainer(StopRule::default(), 30, false);
    let o = run(&t, 0.1, Some(4)).unwrap();
    assert_eq!(
        (o.pruned_at, o.epochs_run(), o.epochs_to_target),
        (Some(4), 4, None)
    );
    let o = run(&t, 0.0, None).unwrap();
    assert_eq!((o.epochs_to_target, o.epochs_run()), (None, 30));
}

#[test]
fn consecutive_rule_and_run_to_cap() {
    let stop = StopRule::Consecutive {
        n: 3,
        threshold: 1.0,
    };
    let o = run(&trainer(stop, 20, true), 0.1, None).unwrap();
    let curve = o.success_curve();
    let first_full = curve.iter().position(|s| *s >= 1.0).unwrap() as u32 + 1;
    assert_eq!(o.epochs_to_target, Some(first_full + 2), "{curve:?}");
    assert_eq!(o.epochs_run(), 20);
}

#[test]
fn divergence_is_an_error() {
    let t = trainer(StopRule::default(), 10, false);
    let err = run(&t, f64::NAN, None).unwrap_err();
    assert!(
        matches!(err, TrainError::Agent(AgentError::Diverged(_))),
        "{err}"
    );
}

#[test]
fn a_set_cancel_flag_stops_the_run_before_its_next_epoch() {
    let flag = gadrl::core::CancelFlag::new();
    let t = trainer(StopRule::default(), 30, true).cancelled_by(flag.clone());
    let mut epochs = 0;
    let out = t.run(
        &PointReachConfig::default(),
        &Scripted { rate: 0.1 },
        11,
        None,
        &mut |r| {
            epochs = r.epoch;
            if r.epoch == 3 {
                flag.cancel();
            }
        },
    );
    assert!(matches!(out, Err(TrainError::Cancelled)), "{out:?}");
    assert_eq!(epochs, 3, "no epoch starts after the flag is set");
}

/// A run whose lock is taken from it (a `--break-lock` elsewhere) stops writing at once and
/// stops training before its next epoch (it trained on to its cap), ending with the lost
/// lock's error and no `run.json`.
#[test]
fn a_run_that_loses_its_lock_stops_before_its_next_epoch() {
    use gadrl::core::{DirLock, Hyperparams};
    use gadrl::run_dir::{train_run, RunSpec};
    let dir = tempfile::tempdir().unwrap();
    let lock = DirLock::acquire(dir.path()).unwrap();
    // Never reaches the target: without the lost lock it would run all 30 epochs.
    let t = trainer(StopRule::default(), 30, false);
    let none = Hyperparams::new();
    let spec = RunSpec {
        task: &PointReachConfig::default(),
        agent: &Scripted { rate: 0.0 },
        trainer: &t,
        seed: 1,
        hyperparams: &none,
        task_set: &none,
        save_agent: false,
    };
    let lease = r#"{"host":"node-17","pid":4242,"gadrl":"0.1.0","token":"x","heartbeat_unix":1.0}"#;
    let mut seen = 0;
    let err = train_run(dir.path(), &lock, &spec, &mut |_| {
        seen += 1;
        if seen == 1 {
            std::fs::write(dir.path().join(DirLock::FILE), lease).unwrap();
        }
    })
    .unwrap_err();
    assert!(err.to_string().contains("lost its lock"), "{err}");
    assert_eq!(seen, 2, "epoch 2 was refused its line, and no epoch 3 ran");
    let csv = std::fs::read_to_string(dir.path().join("progress.csv")).unwrap();
    assert_eq!(csv.lines().count(), 2, "the header and epoch 1: {csv}");
    assert!(!dir.path().join("run.json").exists());
}
