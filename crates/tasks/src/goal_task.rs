//! What every goal task holds besides its physics — its spec, its goal rule, its episode
//! bookkeeping — and the tail every step ends with: count the step, truncate at T, reward
//! and success from the goals.

use gadrl_core::{EnvError, EnvSpec, Obs, Step};
use rand_chacha::ChaCha8Rng;

use crate::{clip_component, Episode, GoalRule};

/// A goal task's spec, goal rule and episode state.
#[derive(Debug, Clone)]
pub struct GoalTask {
    /// The task's spec.
    pub spec: EnvSpec,
    /// Reward and success.
    pub rule: GoalRule,
    episode: Episode,
}

impl GoalTask {
    /// A task of `spec` and `rule` whose RNG is seeded with `seed`; no episode runs.
    pub fn new(spec: EnvSpec, rule: GoalRule, seed: u64) -> Self {
        Self {
            spec,
            rule,
            episode: Episode::new(seed),
        }
    }

    /// Starts an episode ([`Episode::begin`]): the RNG for sampling its start and goal.
    pub fn begin(&mut self, seed: Option<u64>) -> &mut ChaCha8Rng {
        self.episode.begin(seed)
    }

    /// Checks that an episode runs and that `action` fits the spec.
    pub fn check(&self, action: &[f32]) -> Result<(), EnvError> {
        self.episode.check(&self.spec, action)
    }

    /// [`GoalTask::check`], then `action` clipped to the bounds.
    pub fn clipped(&self, action: &[f32]) -> Result<Vec<f32>, EnvError> {
        self.episode.action(&self.spec, action)
    }

    /// [`GoalTask::check`], then `action` clipped to the bounds into the reused `out` (of the
    /// action's width): the allocation-free [`GoalTask::clipped`].
    pub fn clip_into(&self, action: &[f32], out: &mut [f32]) -> Result<(), EnvError> {
        self.check(action)?;
        for (i, (o, &a)) in out.iter_mut().zip(action).enumerate() {
            *o = self.clip(i, a);
        }
        Ok(())
    }

    /// Component `i` of an action clipped to the bounds.
    pub fn clip(&self, i: usize, a: f32) -> f32 {
        clip_component(&self.spec, i, a)
    }

    /// The step tail into `out`, whose observation the task has written: counts the step
    /// (truncated at T; never terminated) and fills reward and success from the goals.
    pub fn finish_into(&mut self, out: &mut Step) {
        let truncated = self.episode.advance(&self.spec);
        self.rule.finish_step(out, false, truncated);
    }

    /// The step tail for arriving at `obs`.
    pub fn finish(&mut self, obs: Obs) -> Step {
        let truncated = self.episode.advance(&self.spec);
        self.rule.step(obs, false, truncated)
    }

    /// The reward for `achieved` when `desired` was asked for.
    pub fn reward(&self, achieved: &[f32], desired: &[f32]) -> f32 {
        self.rule.reward(achieved, desired)
    }
}
