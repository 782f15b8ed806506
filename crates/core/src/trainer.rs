//! The one train → test loop every agent runs through.

use std::time::Instant;

use serde::{Deserialize, Serialize};

use crate::seeds::derive_seed;
use crate::{
    run_epochs, ActMode, AgentConfig, AgentError, CancelFlag, ConfigError, EnvClock, EnvConfig,
    EnvError, EpisodeLog, EpochLimits, EpochPlan, EpochRecord, FailureCause, StopRule,
    TrailingSuccess, TrainOutcome, VecEnv,
};
use crate::{Agent, Env};

/// Greedy test episodes per emulated worker by default: OpenAI baselines' HER ran
/// `n_test_rollouts = 10` of `rollout_batch_size = 2` episodes each, 20 per worker.
pub const DEFAULT_TEST_EPISODES: usize = 20;

/// The most test episodes per worker a config may ask for (every `n_test_episodes` in
/// gadrl's configs is checked against it, by [`TrainerConfig::check_test_episodes`]).
pub const MAX_TEST_EPISODES: u64 = 100_000;

/// The trainer's settings.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct TrainerConfig {
    /// Greedy test episodes after each epoch, per emulated worker of the agent (the paper's
    /// baselines: 10 per worker; default 20).
    pub n_test_episodes: usize,
    /// The epoch cap.
    pub max_epochs: u32,
    /// When the target counts as reached.
    pub stop: StopRule,
    /// Keep training to the cap after the target (final runs: full curves).
    pub run_to_cap: bool,
}

impl Default for TrainerConfig {
    fn default() -> Self {
        Self {
            n_test_episodes: DEFAULT_TEST_EPISODES,
            max_epochs: 50,
            stop: StopRule::default(),
            run_to_cap: false,
        }
    }
}

impl TrainerConfig {
    /// Checks a count of test episodes (at least 1, at most [`MAX_TEST_EPISODES`]), the
    /// error naming `key`.
    pub fn check_test_episodes(key: &str, n: usize) -> Result<(), ConfigError> {
        ConfigError::count(key, n as u64, MAX_TEST_EPISODES)
    }

    /// Checks the fields.
    pub fn validate(&self) -> Result<(), ConfigError> {
        Self::check_test_episodes("n_test_episodes", self.n_test_episodes)?;
        ConfigError::count("max_epochs", u64::from(self.max_epochs), 100_000)?;
        self.stop.validate().map_err(|e| e.under("stop"))
    }
}

/// Checks `agent` for `task` before anything runs: its own fields, then what depends on the
/// task (e.g. an action scale following its bounds), on one env built for the check.
pub fn check_agent_for_task(
    task: &dyn EnvConfig,
    agent: &dyn AgentConfig,
) -> Result<(), ConfigError> {
    agent.validate().map_err(|e| e.under("agent"))?;
    let env = task
        .build(0)
        .map_err(|e| ConfigError::new("task", e.to_string()))?;
    agent.validate_for(env.spec()).map_err(|e| e.under("agent"))
}

/// Why a training run stopped without an outcome.
#[derive(Debug, thiserror::Error)]
pub enum TrainError {
    /// The agent failed (e.g. diverged).
    #[error(transparent)]
    Agent(#[from] AgentError),
    /// The environment failed.
    #[error(transparent)]
    Env(#[from] EnvError),
    /// The trainer's cancellation flag was set; the run stopped before an epoch.
    #[error("cancelled")]
    Cancelled,
}

impl TrainError {
    /// Whose doing the failure was: the candidate's (divergence, non-finite actions, a
    /// config that does not fit), or the machine's (I/O, the physics backend or its bridge,
    /// a bug such as a buffer of the wrong length). A cancelled run is neither: it is
    /// reported as the machine's (no result).
    pub fn cause(&self) -> FailureCause {
        match self {
            Self::Agent(e) => e.cause(),
            Self::Env(e) => e.cause(),
            Self::Cancelled => FailureCause::Machine,
        }
    }
}

/// Runs an agent on a task: per epoch, `train_epoch`, then greedy test episodes
/// (success = `is_success` at the last step), recorded. Each record also carries the
/// success rate of the last 100 training episodes (Stable-Baselines3's
/// `rollout/success_rate`), which the trainer reads off the training envs themselves (an
/// [`EpisodeLog`] over them, drained after each epoch), so that it means the same for every
/// agent.
#[derive(Debug, Clone, Default)]
pub struct Trainer {
    /// The settings.
    pub config: TrainerConfig,
    /// Once set, runs stop before their next epoch with [`TrainError::Cancelled`].
    pub cancel: Option<CancelFlag>,
}

impl Trainer {
    /// A trainer with these settings.
    pub fn new(config: TrainerConfig) -> Self {
        Self {
            config,
            cancel: None,
        }
    }

    /// The same trainer, stopping its runs before the next epoch once `cancel` is set.
    pub fn cancelled_by(self, cancel: CancelFlag) -> Self {
        Self {
            cancel: Some(cancel),
            ..self
        }
    }

    /// Trains a fresh agent from `agent` on `task` with `seed`. `bound` prunes (stop after that
    /// many epochs without the target); `on_epoch` sees each record as it is made.
    pub fn run(
        &self,
        task: &dyn EnvConfig,
        agent: &dyn AgentConfig,
        seed: u64,
        bound: Option<u32>,
        on_epoch: &mut dyn FnMut(&EpochRecord),
    ) -> Result<TrainOutcome, TrainError> {
        self.run_keeping_agent(task, agent, seed, bound, on_epoch)
            .map(|(outcome, _)| outcome)
    }

    /// As [`Trainer::run`], and hands back the trained agent (to save it, say).
    pub fn run_keeping_agent(
        &self,
        task: &dyn EnvConfig,
        agent: &dyn AgentConfig,
        seed: u64,
        bound: Option<u32>,
        on_epoch: &mut dyn FnMut(&EpochRecord),
    ) -> Result<(TrainOutcome, Box<dyn Agent>), TrainError> {
        // Setup (envs, agent) is timed apart: running times are training and test only.
        let setup = Instant::now();
        let clock = EnvClock::default();
        // The log outside the clock: noting an episode's end is not simulation.
        let episode_log = EpisodeLog::default();
        let mut envs = VecEnv::from_config(task, agent.n_envs(), derive_seed(seed, "train", 0))?
            .timed(&clock)
            .logged(&episode_log);
        let mut train_success = TrailingSuccess::default();
        let mut test_env = clock.wrap(task.build(derive_seed(seed, "test", 0))?);
        let spec = envs.spec().clone();
        // `build` checks the config against the task once (AgentConfig's contract).
        let mut learner = agent.build(&spec, derive_seed(seed, "agent", 0))?;
        let setup_s = setup.elapsed().as_secs_f64();
        let workers = agent.workers().max(1);
        let n_test = self.config.n_test_episodes * workers;
        let start = Instant::now();
        let mut action = vec![0.0f32; spec.action_dim];
        let mut totals = EpochRecord::default();
        let limits = EpochLimits {
            max_epochs: self.config.max_epochs,
            bound,
            run_to_cap: self.config.run_to_cap,
        };
        // Only the first test episode of the run is reset with a seed; the rest continue the
        // test env's stream.
        let mut test_reset = Some(derive_seed(seed, "test_reset", 0));
        let outcome = run_epochs(limits, &self.config.stop, |epoch| {
            if self.cancel.as_ref().is_some_and(CancelFlag::is_cancelled) {
                return Err(TrainError::Cancelled);
            }
            let plan = EpochPlan {
                epoch,
                episodes: spec.epoch_episodes * workers,
            };
            let stats = learner.train_epoch(&mut envs, &plan)?;
            totals.env_steps += stats.env_steps;
            totals.episodes += stats.episodes;
            totals.gradient_steps += stats.gradient_steps;
            // The training episodes that ended in this epoch, in the order they ended.
            train_success.extend(episode_log.drain().iter().map(|end| end.success));

            let (successes, total_return) = test_episodes(
                learner.as_mut(),
                test_env.as_mut(),
                n_test,
                spec.max_episode_steps,
                &mut test_reset,
                &mut action,
            )?;
            let n = n_test as f64;
            let record = EpochRecord {
                epoch,
                wall_s: start.elapsed().as_secs_f64(),
                env_s: clock.seconds(),
                test_success_rate: successes as f64 / n,
                test_mean_return: total_return / n,
                train_success_rate: train_success.rate(),
                diagnostics: stats.diagnostics,
                ..totals.clone()
            };
            on_epoch(&record);
            Ok::<_, TrainError>(record)
        })?;
        Ok((TrainOutcome { setup_s, ..outcome }, learner))
    }
}

/// Runs `n` greedy test episodes of `agent` on `env`, each at most `max_steps` long (a
/// success is `is_success` at its last step): the successes and the summed return. The
/// first reset takes `reset_seed` (then `None`, so later episodes continue the env's
/// stream); `action` is the buffer the agent acts into.
fn test_episodes(
    agent: &mut dyn Agent,
    env: &mut dyn Env,
    n: usize,
    max_steps: usize,
    reset_seed: &mut Option<u64>,
    action: &mut [f32],
) -> Result<(usize, f64), TrainError> {
    let (mut successes, mut total_return) = (0usize, 0.0f64);
    for _ in 0..n {
        let mut obs = env.reset(reset_seed.take())?;
        let mut success = false;
        for _ in 0..max_steps {
            agent.act(&obs, ActMode::Greedy, action)?;
            let step = env.step(action)?;
            total_return += f64::from(step.reward);
            success = step.is_success;
            obs = step.obs;
            if step.terminated || step.truncated {
                break;
            }
        }
        successes += usize::from(success);
    }
    Ok((successes, total_return))
}

#[cfg(test)]
mod cause_tests {
    use super::*;

    /// What a candidate caused is a result; what the machine caused is not.
    #[test]
    fn failures_are_the_candidates_or_the_machines() {
        use FailureCause::{Candidate, Machine};
        let cases: Vec<(TrainError, FailureCause)> = vec![
            (
                AgentError::Diverged("critic loss NaN".into()).into(),
                Candidate,
            ),
            (EnvError::NonFiniteAction.into(), Candidate),
            (AgentError::Env(EnvError::NonFiniteAction).into(), Candidate),
            (
                EnvError::Backend("the bridge raised".into()).into(),
                Machine,
            ),
            (
                AgentError::Env(EnvError::Backend("x".into())).into(),
                Machine,
            ),
            (EnvError::NotRunning.into(), Machine),
            (
                AgentError::Io {
                    context: "writing".into(),
                    source: std::io::Error::other("EIO"),
                }
                .into(),
                Machine,
            ),
            (TrainError::Cancelled, Machine),
        ];
        for (error, cause) in cases {
            assert_eq!(error.cause(), cause, "{error}");
        }
    }
}
