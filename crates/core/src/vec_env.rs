//! Several environments stepped together: one rollout batch.

use crate::seeds::derive_seed;
use crate::{Env, EnvConfig, EnvError, EnvSpec, Obs, Step};

/// N environments of one task, stepped together.
pub struct VecEnv {
    envs: Vec<Box<dyn Env>>,
}

impl VecEnv {
    /// Wraps already-built environments; they must share one spec.
    pub fn new(envs: Vec<Box<dyn Env>>) -> Result<Self, EnvError> {
        let Some(first) = envs.first() else {
            return Err(EnvError::Backend("a VecEnv needs at least one env".into()));
        };
        let spec = first.spec().clone();
        if envs.iter().any(|e| *e.spec() != spec) {
            return Err(EnvError::Backend(
                "the envs of a VecEnv must share one spec".into(),
            ));
        }
        Ok(Self { envs })
    }

    /// Builds `n` environments from `config`, env `i` seeded from `(seed, i)`.
    pub fn from_config(config: &dyn EnvConfig, n: usize, seed: u64) -> Result<Self, EnvError> {
        let envs = (0..n.max(1))
            .map(|i| config.build(derive_seed(seed, "vec_env", i as u64)))
            .collect::<Result<Vec<_>, _>>()?;
        Self::new(envs)
    }

    /// Number of environments.
    pub fn len(&self) -> usize {
        self.envs.len()
    }

    /// Always false: a VecEnv holds at least one env.
    pub fn is_empty(&self) -> bool {
        self.envs.is_empty()
    }

    /// The shared spec.
    pub fn spec(&self) -> &EnvSpec {
        self.envs[0].spec()
    }

    /// These environments, each timed by `clock` (see [`EnvClock`](crate::EnvClock)).
    pub fn timed(self, clock: &crate::EnvClock) -> Self {
        Self {
            envs: self.envs.into_iter().map(|e| clock.wrap(e)).collect(),
        }
    }

    /// These environments, each noting its episodes' ends in `log` under its index (see
    /// [`EpisodeLog`](crate::EpisodeLog)): how the trainer sees every training episode end,
    /// whichever agent drives the envs.
    pub fn logged(self, log: &crate::EpisodeLog) -> Self {
        Self {
            envs: self
                .envs
                .into_iter()
                .enumerate()
                .map(|(i, e)| log.wrap(i, e))
                .collect(),
        }
    }

    /// The environments, for agents that drive them one by one.
    pub fn envs_mut(&mut self) -> &mut [Box<dyn Env>] {
        &mut self.envs
    }

    /// The first environment, e.g. for `compute_reward`.
    pub fn first(&self) -> &dyn Env {
        self.envs[0].as_ref()
    }

    /// Resets every env; with `Some(seed)` env `i` is reseeded from `(seed, i)`.
    pub fn reset(&mut self, seed: Option<u64>) -> Result<Vec<Obs>, EnvError> {
        self.envs
            .iter_mut()
            .enumerate()
            .map(|(i, e)| e.reset(seed.map(|s| derive_seed(s, "vec_env_reset", i as u64))))
            .collect()
    }

    /// Steps env `i` with `actions[i]`.
    pub fn step(&mut self, actions: &[Vec<f32>]) -> Result<Vec<Step>, EnvError> {
        if actions.len() != self.envs.len() {
            return Err(EnvError::Backend(format!(
                "{} actions for {} envs",
                actions.len(),
                self.envs.len()
            )));
        }
        self.envs
            .iter_mut()
            .zip(actions)
            .map(|(e, a)| e.step(a))
            .collect()
    }
}
