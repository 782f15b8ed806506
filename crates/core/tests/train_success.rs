//! The trainer's trailing training success (`EpochRecord::train_success_rate`,
//! Stable-Baselines3's `rollout/success_rate`) against a recomputation from the training
//! episodes a test agent logs itself while it steps the VecEnv, for the ways the agents drive
//! it: rollouts carried across epochs with resets as episodes end (PPO, A2C), whole episodes
//! on up to n envs restarted each batch (DDPG+HER's `cycles`), one env at a time (`steps`).

use std::sync::{Arc, Mutex};

use gadrl_core::{
    read_progress, ActMode, Agent, AgentConfig, AgentError, Env, EnvConfig, EnvError, EnvSpec,
    EpochPlan, EpochRecord, EpochStats, Obs, ProgressCsv, Reset, Rollout, Step, StopRule, Trainer,
    TrainerConfig, VecEnv,
};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use serde::{Deserialize, Serialize};

const T: usize = 5;

/// Episodes of at most T steps; with `early`, each draws a length in 1..=T and ends before T
/// by termination. `is_success` is drawn afresh at every step, so only the last step's tells
/// an episode's success.
#[derive(Debug, Clone, Serialize, Deserialize)]
struct CoinConfig {
    early: bool,
}

struct Coin {
    spec: EnvSpec,
    early: bool,
    rng: ChaCha8Rng,
    t: usize,
    length: usize,
    running: bool,
}

#[typetag::serde(name = "test_coin")]
impl EnvConfig for CoinConfig {
    fn build(&self, seed: u64) -> Result<Box<dyn Env>, EnvError> {
        Ok(Box::new(Coin {
            spec: EnvSpec {
                name: "test_coin".into(),
                obs_dim: 1,
                goal_dim: 1,
                action_dim: 1,
                action_low: vec![-1.0],
                action_high: vec![1.0],
                max_episode_steps: T,
                dt: 1.0,
                epoch_episodes: 6,
            },
            early: self.early,
            rng: ChaCha8Rng::seed_from_u64(seed),
            t: 0,
            length: T,
            running: false,
        }))
    }
}

impl Coin {
    fn obs(&self) -> Obs {
        Obs {
            observation: vec![self.t as f32],
            achieved_goal: vec![0.0],
            desired_goal: vec![0.0],
        }
    }
}

impl Env for Coin {
    fn spec(&self) -> &EnvSpec {
        &self.spec
    }
    fn reset(&mut self, seed: Option<u64>) -> Result<Obs, EnvError> {
        if let Some(s) = seed {
            self.rng = ChaCha8Rng::seed_from_u64(s);
        }
        self.t = 0;
        self.length = if self.early {
            self.rng.gen_range(1..=T)
        } else {
            T
        };
        self.running = true;
        Ok(self.obs())
    }
    fn step(&mut self, _action: &[f32]) -> Result<Step, EnvError> {
        if !self.running {
            return Err(EnvError::NotRunning);
        }
        self.t += 1;
        let terminated = self.t == self.length && self.length < T;
        let truncated = self.t >= T;
        self.running = !(terminated || truncated);
        Ok(Step {
            obs: self.obs(),
            reward: -1.0,
            terminated,
            truncated,
            is_success: self.rng.gen_bool(0.4),
        })
    }
    fn compute_reward(&self, _: &[f32], _: &[f32]) -> f32 {
        -1.0
    }
}

/// How the test agent drives the VecEnv.
#[derive(Debug, Clone, Copy, Serialize, Deserialize)]
enum Schedule {
    /// PPO / A2C: `steps` vectorised steps per epoch with resets as episodes end, the rollout
    /// carried across epochs.
    Carry { steps: usize },
    /// DDPG+HER's `cycles` (and, on one env, the `steps` schedule): the plan's episodes of
    /// exactly T steps, in batches of up to n envs, each batch restarted.
    Whole,
}

/// The training episodes' successes, as the agent saw them end: in the order it stepped.
type Outcomes = Arc<Mutex<Vec<bool>>>;

#[derive(Debug, Clone, Serialize, Deserialize)]
struct LoggingConfig {
    n_envs: usize,
    schedule: Schedule,
    /// Epochs at the start that train nothing.
    idle_epochs: u32,
    #[serde(skip)]
    outcomes: Outcomes,
}

struct LoggingAgent {
    config: LoggingConfig,
    rollout: Rollout,
}

#[typetag::serde(name = "test_logging")]
impl AgentConfig for LoggingConfig {
    fn build(&self, _spec: &EnvSpec, _seed: u64) -> Result<Box<dyn Agent>, AgentError> {
        Ok(Box::new(LoggingAgent {
            config: self.clone(),
            rollout: Rollout::new(),
        }))
    }
    fn n_envs(&self) -> usize {
        self.n_envs
    }
}

impl LoggingAgent {
    /// One vectorised step; logs the rows whose episodes ended, in row order.
    fn step(
        &mut self,
        envs: &mut VecEnv,
        reset: Reset,
        stats: &mut EpochStats,
    ) -> Result<(), AgentError> {
        for (i, a) in self.rollout.actions_mut().iter_mut().enumerate() {
            *a = (i as f32 * 0.1).sin();
        }
        let rows = self.rollout.rows();
        let step = self.rollout.step(envs, reset)?;
        let mut outcomes = self.config.outcomes.lock().unwrap();
        for i in 0..rows {
            if step.done(i) {
                outcomes.push(step.is_success[i]);
                stats.episodes += 1;
            }
        }
        stats.env_steps += rows as u64;
        Ok(())
    }
}

impl Agent for LoggingAgent {
    fn act(&mut self, _obs: &Obs, _mode: ActMode, action: &mut [f32]) -> Result<(), AgentError> {
        action.fill(0.0);
        Ok(())
    }

    fn train_epoch(
        &mut self,
        envs: &mut VecEnv,
        plan: &EpochPlan,
    ) -> Result<EpochStats, AgentError> {
        let mut stats = EpochStats::default();
        if plan.epoch <= self.config.idle_epochs {
            return Ok(stats);
        }
        match self.config.schedule {
            Schedule::Carry { steps } => {
                if !self.rollout.is_started() {
                    self.rollout.start(envs, envs.len())?;
                }
                for _ in 0..steps {
                    self.step(envs, Reset::Done, &mut stats)?;
                }
            }
            Schedule::Whole => {
                let mut done = 0;
                while done < plan.episodes {
                    let m = (plan.episodes - done).min(envs.len());
                    self.rollout.start(envs, m)?;
                    for _ in 0..T {
                        self.step(envs, Reset::Never, &mut stats)?;
                    }
                    done += m;
                }
            }
        }
        Ok(stats)
    }

    fn save(&self, _: &std::path::Path) -> Result<(), AgentError> {
        Ok(())
    }

    fn load(&mut self, _: &std::path::Path) -> Result<(), AgentError> {
        Ok(())
    }
}

/// Mean of the last min(100, n) outcomes; `None` for none.
fn trailing_mean(outcomes: &[bool]) -> Option<f64> {
    let last = &outcomes[outcomes.len().saturating_sub(100)..];
    (!last.is_empty()).then(|| last.iter().filter(|s| **s).count() as f64 / last.len() as f64)
}

/// Trains `agent` on `task` for `epochs` epochs; checks every epoch's record against the
/// agent's own log and returns the records and the whole log.
fn check(task: CoinConfig, agent: LoggingConfig, epochs: u32) -> (Vec<EpochRecord>, Vec<bool>) {
    let trainer = Trainer::new(TrainerConfig {
        n_test_episodes: 3,
        max_epochs: epochs,
        stop: StopRule::FirstReach { threshold: 1.0 },
        run_to_cap: true,
    });
    let outcomes = agent.outcomes.clone();
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join(ProgressCsv::FILE);
    let mut csv = ProgressCsv::create(&path, vec![]).unwrap();
    let mut seen = Vec::new();
    let outcome = trainer
        .run(&task, &agent, 7, None, &mut |r| {
            let log = outcomes.lock().unwrap();
            assert_eq!(
                r.train_success_rate,
                trailing_mean(&log),
                "epoch {} after {} training episodes",
                r.epoch,
                log.len()
            );
            assert_eq!(r.episodes, log.len() as u64, "epoch {}", r.epoch);
            csv.append(r).unwrap();
            seen.push(r.clone());
        })
        .unwrap();
    assert_eq!(outcome.records, seen);
    assert_eq!(seen.len(), epochs as usize);
    // progress.csv carries the same values, bit for bit.
    let rows = read_progress(&path).unwrap();
    let read: Vec<_> = rows.iter().map(|r| r.train_success_rate).collect();
    let recorded: Vec<_> = seen.iter().map(|r| r.train_success_rate).collect();
    assert_eq!(read, recorded);
    let log = outcomes.lock().unwrap().clone();
    (seen, log)
}

/// The run covers the window's slide: over 100 episodes, and some epoch where the trailing
/// 100 and the mean of all episodes so far differ.
fn assert_window_slid(records: &[EpochRecord], log: &[bool]) {
    assert!(log.len() > 150, "{} episodes", log.len());
    let slid = records.iter().any(|r| {
        let so_far = &log[..r.episodes as usize];
        let all = so_far.iter().filter(|s| **s).count() as f64 / so_far.len().max(1) as f64;
        so_far.len() > 100 && r.train_success_rate != Some(all)
    });
    assert!(
        slid,
        "the trailing window never differed from the mean of all"
    );
    let distinct: std::collections::BTreeSet<u64> = records
        .iter()
        .filter_map(|r| r.train_success_rate.map(f64::to_bits))
        .collect();
    assert!(distinct.len() > 3, "{distinct:?}");
}

#[test]
fn carried_rollouts_count_each_episode_once_in_the_epoch_it_ends() {
    // 3 envs, 7 vectorised steps an epoch: episodes of 1..=5 steps straddle epoch ends.
    let agent = LoggingConfig {
        n_envs: 3,
        schedule: Schedule::Carry { steps: 7 },
        idle_epochs: 2,
        outcomes: Outcomes::default(),
    };
    let (records, log) = check(CoinConfig { early: true }, agent, 40);
    // Nothing trained yet: no rate, and an empty cell (checked above through progress.csv).
    assert_eq!(records[0].train_success_rate, None);
    assert_eq!(records[1].train_success_rate, None);
    assert!(records[2].train_success_rate.is_some());
    assert_window_slid(&records, &log);
}

#[test]
fn whole_episode_batches_on_several_envs_count_in_env_order() {
    // 6 episodes an epoch on 4 envs: a batch of 4, then one of 2 (rows < envs).
    let agent = LoggingConfig {
        n_envs: 4,
        schedule: Schedule::Whole,
        idle_epochs: 0,
        outcomes: Outcomes::default(),
    };
    let (records, log) = check(CoinConfig { early: false }, agent, 30);
    assert_eq!(records[0].episodes, 6);
    assert_window_slid(&records, &log);
}

#[test]
fn one_env_stepped_episode_by_episode_counts_every_episode() {
    let agent = LoggingConfig {
        n_envs: 1,
        schedule: Schedule::Whole,
        idle_epochs: 0,
        outcomes: Outcomes::default(),
    };
    let (records, log) = check(CoinConfig { early: false }, agent, 30);
    assert_eq!(records.last().unwrap().episodes, 180);
    assert_window_slid(&records, &log);
}
