//! The ends of training episodes as the environments report them, and the trailing success
//! rate over them: Stable-Baselines3's `rollout/success_rate`.
//!
//! Stable-Baselines3 has no test episodes; the success it logs is the mean of
//! `info["is_success"]` at the last step of each of the last 100 *training* episodes (its
//! `ep_success_buffer`, a deque of maxlen 100, filled where the vectorised env reports an
//! episode done). The [`crate::Trainer`] measures the same for every agent without the agent's
//! help: its training [`VecEnv`](crate::VecEnv) is [`logged`](crate::VecEnv::logged), so each
//! env notes in one shared [`EpisodeLog`] every step that ends an episode (terminated or
//! truncated) with that step's `is_success`; after each epoch the trainer drains the log into
//! a [`TrailingSuccess`] window that lives across epochs.
//!
//! Which episodes count, whatever the agent's schedule:
//! - Every episode the env itself ends (a step with `terminated || truncated`), once: after
//!   that step the env counts nothing until it is reset again (a task refuses such steps
//!   anyway). The tasks of this workspace truncate at the spec's `max_episode_steps`, so the
//!   fixed-length episodes of DDPG+HER's `cycles` schedule (T steps on up to n envs, restarted
//!   with [`Rollout::start`](crate::Rollout::start)) and of the `steps` schedule (T steps on
//!   the first env) all end this way.
//! - The on-policy agents (PPO, A2C) reset an env the moment its episode ends
//!   ([`Reset::Done`](crate::Reset::Done)) and carry their rollout, with the episodes in
//!   flight, across epoch boundaries: an episode that began in one epoch is counted in the
//!   epoch where it ends, and never twice.
//! - An episode abandoned by a reset before the env ended it is not counted (nor is it by
//!   Stable-Baselines3's `Monitor`).
//! - Order: the order the episodes ended; several envs whose episodes end at the same
//!   vectorised step are noted in env index order ([`Rollout::step`](crate::Rollout::step)
//!   steps env 0, 1, … in turn).
//!
//! Test episodes run on an env of their own, outside the log.

use std::collections::VecDeque;
use std::sync::{Arc, Mutex, PoisonError};

use crate::{Env, EnvError, EnvSpec, Obs, Scene, Step};

/// How one training episode ended.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct EpisodeEnd {
    /// The index of its env in the [`VecEnv`](crate::VecEnv).
    pub env: usize,
    /// The steps it took.
    pub steps: usize,
    /// `is_success` at its last step.
    pub success: bool,
}

/// The ends of the episodes of every env it wrapped ([`EpisodeLog::wrap`]), in the order
/// they ended; clones share one log.
#[derive(Debug, Clone, Default)]
pub struct EpisodeLog(Arc<Mutex<Vec<EpisodeEnd>>>);

impl EpisodeLog {
    /// `env`, noting its episodes' ends here under the index `index`; it behaves exactly as
    /// `env`.
    pub fn wrap(&self, index: usize, env: Box<dyn Env>) -> Box<dyn Env> {
        Box::new(Logged {
            inner: env,
            index,
            log: self.clone(),
            steps: 0,
            running: false,
        })
    }

    /// The ends noted since the last drain, oldest first; the log is left empty.
    pub fn drain(&self) -> Vec<EpisodeEnd> {
        self.lock().drain(..).collect()
    }

    /// How many ends wait to be drained.
    pub fn len(&self) -> usize {
        self.lock().len()
    }

    /// Whether no end waits to be drained.
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    fn lock(&self) -> std::sync::MutexGuard<'_, Vec<EpisodeEnd>> {
        self.0.lock().unwrap_or_else(PoisonError::into_inner)
    }
}

/// An env that notes its episodes' ends in an [`EpisodeLog`]; every call passes through.
struct Logged {
    inner: Box<dyn Env>,
    index: usize,
    log: EpisodeLog,
    /// Steps of the running episode.
    steps: usize,
    /// Whether an episode runs: reset, and not yet ended by a step.
    running: bool,
}

impl Logged {
    fn started(&mut self, obs: Result<Obs, EnvError>) -> Result<Obs, EnvError> {
        self.running = obs.is_ok();
        self.steps = 0;
        obs
    }

    fn note(&mut self, step: &Step) {
        if !self.running {
            return;
        }
        self.steps += 1;
        if step.terminated || step.truncated {
            self.running = false;
            self.log.lock().push(EpisodeEnd {
                env: self.index,
                steps: self.steps,
                success: step.is_success,
            });
        }
    }
}

impl Env for Logged {
    fn spec(&self) -> &EnvSpec {
        self.inner.spec()
    }
    fn reset(&mut self, seed: Option<u64>) -> Result<Obs, EnvError> {
        let obs = self.inner.reset(seed);
        self.started(obs)
    }
    fn step(&mut self, action: &[f32]) -> Result<Step, EnvError> {
        let step = self.inner.step(action)?;
        self.note(&step);
        Ok(step)
    }
    fn step_into(&mut self, action: &[f32], out: &mut Step) -> Result<(), EnvError> {
        self.inner.step_into(action, out)?;
        self.note(out);
        Ok(())
    }
    fn reset_to(&mut self, recorded: &Obs) -> Result<Obs, EnvError> {
        let obs = self.inner.reset_to(recorded);
        self.started(obs)
    }
    fn scene(&self) -> Option<Scene> {
        self.inner.scene()
    }
    fn compute_reward(&self, achieved: &[f32], desired: &[f32]) -> f32 {
        self.inner.compute_reward(achieved, desired)
    }
    fn compute_rewards(&self, achieved: &[f32], desired: &[f32], out: &mut [f32]) {
        self.inner.compute_rewards(achieved, desired, out);
    }
}

/// The success rate of the last `capacity` episodes (Stable-Baselines3's
/// `ep_success_buffer`: [`TrailingSuccess::SB3_WINDOW`] = 100).
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct TrailingSuccess {
    window: VecDeque<bool>,
    capacity: usize,
}

impl Default for TrailingSuccess {
    fn default() -> Self {
        Self::new(Self::SB3_WINDOW)
    }
}

impl TrailingSuccess {
    /// Stable-Baselines3's window: `deque(maxlen=100)`.
    pub const SB3_WINDOW: usize = 100;

    /// An empty window of the last `capacity` episodes (at least 1).
    pub fn new(capacity: usize) -> Self {
        let capacity = capacity.max(1);
        Self {
            window: VecDeque::with_capacity(capacity),
            capacity,
        }
    }

    /// Adds the newest episode's success, dropping the oldest once the window is full.
    pub fn push(&mut self, success: bool) {
        if self.window.len() == self.capacity {
            self.window.pop_front();
        }
        self.window.push_back(success);
    }

    /// How many episodes the window holds (at most its capacity).
    pub fn len(&self) -> usize {
        self.window.len()
    }

    /// Whether no episode has been added.
    pub fn is_empty(&self) -> bool {
        self.window.is_empty()
    }

    /// The share of successes among the episodes held; `None` before the first.
    pub fn rate(&self) -> Option<f64> {
        if self.window.is_empty() {
            return None;
        }
        let successes = self.window.iter().filter(|s| **s).count();
        Some(successes as f64 / self.window.len() as f64)
    }
}

impl Extend<bool> for TrailingSuccess {
    fn extend<I: IntoIterator<Item = bool>>(&mut self, successes: I) {
        for s in successes {
            self.push(s);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Episodes of 2 steps; success on every step of odd-numbered episodes.
    struct Pairs {
        spec: EnvSpec,
        t: usize,
        episode: usize,
    }

    impl Env for Pairs {
        fn spec(&self) -> &EnvSpec {
            &self.spec
        }
        fn reset(&mut self, _: Option<u64>) -> Result<Obs, EnvError> {
            self.t = 0;
            self.episode += 1;
            Ok(Obs::default())
        }
        fn step(&mut self, _: &[f32]) -> Result<Step, EnvError> {
            self.t += 1;
            Ok(Step {
                reward: self.t as f32,
                truncated: self.t >= 2,
                is_success: self.episode % 2 == 1,
                ..Step::default()
            })
        }
        fn compute_reward(&self, a: &[f32], d: &[f32]) -> f32 {
            a[0] - d[0]
        }
    }

    fn pairs() -> Box<dyn Env> {
        Box::new(Pairs {
            spec: EnvSpec {
                name: "pairs".into(),
                obs_dim: 0,
                goal_dim: 1,
                action_dim: 1,
                action_low: vec![-1.0],
                action_high: vec![1.0],
                max_episode_steps: 2,
                dt: 1.0,
                epoch_episodes: 1,
            },
            t: 0,
            episode: 0,
        })
    }

    #[test]
    fn notes_each_ended_episode_once_with_its_last_steps_success() {
        let log = EpisodeLog::default();
        let mut a = log.wrap(0, pairs());
        let mut b = log.clone().wrap(1, pairs());
        assert_eq!(a.spec().name, "pairs");
        assert_eq!(a.compute_reward(&[3.0], &[1.0]), 2.0);
        // A step before any reset counts nothing.
        a.step(&[0.0]).unwrap();
        assert!(log.is_empty());
        a.reset(None).unwrap();
        b.reset(None).unwrap();
        let mut out = Step::default();
        a.step_into(&[0.0], &mut out).unwrap();
        assert_eq!(out.reward, 1.0, "step_into reached the inner env");
        b.step(&[0.0]).unwrap();
        assert!(log.is_empty(), "no episode ended yet");
        b.step(&[0.0]).unwrap();
        // Stepping on after the end (the inner env allows it) counts nothing more.
        b.step(&[0.0]).unwrap();
        a.reset(None).unwrap();
        a.step(&[0.0]).unwrap();
        a.step(&[0.0]).unwrap();
        let ends = log.drain();
        assert_eq!(
            ends,
            vec![
                EpisodeEnd {
                    env: 1,
                    steps: 2,
                    success: true
                },
                EpisodeEnd {
                    env: 0,
                    steps: 2,
                    success: false
                },
            ]
        );
        assert!(log.is_empty(), "drained");
    }

    #[test]
    fn the_window_keeps_the_last_episodes() {
        let mut w = TrailingSuccess::new(3);
        assert_eq!(w.rate(), None);
        w.push(true);
        assert_eq!(w.rate(), Some(1.0));
        w.extend([false, false, false]);
        assert_eq!((w.len(), w.rate()), (3, Some(0.0)));
        w.extend([true, true]);
        assert_eq!(w.rate(), Some(2.0 / 3.0));
        assert_eq!(TrailingSuccess::default(), TrailingSuccess::new(100));
    }
}
