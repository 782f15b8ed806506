//! Rollouts over a [`VecEnv`] into packed, reused buffers: the acting loop every agent shares.
//!
//! A [`Rollout`] holds the current observation of each env (row `i` = env `i`), packed
//! `obs_dim` / `goal_dim` floats apart, an action buffer the agent fills, and the packed result
//! of the last step. Steady-state stepping allocates nothing here: the buffers are sized once
//! and the envs write into a reused [`Step`] ([`crate::Env::step_into`]).
//!
//! ```text
//! rollout.start(envs, rows)?;                  // reset envs[..rows]
//! loop {
//!     policy(rollout.current(), rollout.actions_mut());
//!     let step = rollout.step(envs, Reset::Done)?;  // rewards, flags, the obs after the step
//!     ...                                       // store; done rows have been reset already
//! }
//! ```

use crate::{EnvError, EnvSpec, Obs, Step, VecEnv};

/// Observations of several envs, packed row by row.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct ObsBatch {
    /// Rows in use.
    pub rows: usize,
    /// Observation width.
    pub obs_dim: usize,
    /// Goal width.
    pub goal_dim: usize,
    /// `rows × obs_dim` observations.
    pub observation: Vec<f32>,
    /// `rows × goal_dim` achieved goals.
    pub achieved_goal: Vec<f32>,
    /// `rows × goal_dim` desired goals.
    pub desired_goal: Vec<f32>,
}

impl ObsBatch {
    /// `rows` zeroed rows of `spec`'s widths.
    pub fn new(spec: &EnvSpec, rows: usize) -> Self {
        let mut batch = Self {
            obs_dim: spec.obs_dim,
            goal_dim: spec.goal_dim,
            ..Self::default()
        };
        batch.resize(rows);
        batch
    }

    fn resize(&mut self, rows: usize) {
        self.rows = rows;
        self.observation.resize(rows * self.obs_dim, 0.0);
        self.achieved_goal.resize(rows * self.goal_dim, 0.0);
        self.desired_goal.resize(rows * self.goal_dim, 0.0);
    }

    /// Writes `obs` into row `i`.
    pub fn set_row(&mut self, i: usize, obs: &Obs) -> Result<(), EnvError> {
        let (od, gd) = (self.obs_dim, self.goal_dim);
        if obs.observation.len() != od
            || obs.achieved_goal.len() != gd
            || obs.desired_goal.len() != gd
        {
            return Err(EnvError::Backend(format!(
                "an observation of widths ({}, {}, {}) for a task of ({od}, {gd}, {gd})",
                obs.observation.len(),
                obs.achieved_goal.len(),
                obs.desired_goal.len()
            )));
        }
        self.observation[i * od..(i + 1) * od].copy_from_slice(&obs.observation);
        self.achieved_goal[i * gd..(i + 1) * gd].copy_from_slice(&obs.achieved_goal);
        self.desired_goal[i * gd..(i + 1) * gd].copy_from_slice(&obs.desired_goal);
        Ok(())
    }

    /// Copies row `from` of `other` into row `i`.
    pub fn copy_row(&mut self, i: usize, other: &ObsBatch, from: usize) {
        let (od, gd) = (self.obs_dim, self.goal_dim);
        self.observation[i * od..(i + 1) * od]
            .copy_from_slice(&other.observation[from * od..(from + 1) * od]);
        self.achieved_goal[i * gd..(i + 1) * gd]
            .copy_from_slice(&other.achieved_goal[from * gd..(from + 1) * gd]);
        self.desired_goal[i * gd..(i + 1) * gd]
            .copy_from_slice(&other.desired_goal[from * gd..(from + 1) * gd]);
    }

    /// Row `i`'s observation.
    pub fn observation(&self, i: usize) -> &[f32] {
        &self.observation[i * self.obs_dim..(i + 1) * self.obs_dim]
    }

    /// Row `i`'s achieved goal.
    pub fn achieved_goal(&self, i: usize) -> &[f32] {
        &self.achieved_goal[i * self.goal_dim..(i + 1) * self.goal_dim]
    }

    /// Row `i`'s desired goal.
    pub fn desired_goal(&self, i: usize) -> &[f32] {
        &self.desired_goal[i * self.goal_dim..(i + 1) * self.goal_dim]
    }
}

/// What one step of every env in use returned, packed.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct StepBatch {
    /// The observations right after the action, before any reset: for a row that ended, its
    /// final observation (what a value bootstrap on truncation needs).
    pub next: ObsBatch,
    /// Rewards, one per row.
    pub reward: Vec<f32>,
    /// Whether the row's episode ended by the task's own rule.
    pub terminated: Vec<bool>,
    /// Whether the row's episode hit its step limit.
    pub truncated: Vec<bool>,
    /// Whether the task counts the row's state as a success.
    pub is_success: Vec<bool>,
}

impl StepBatch {
    fn resize(&mut self, spec: &EnvSpec, rows: usize) {
        if self.next.obs_dim != spec.obs_dim || self.next.goal_dim != spec.goal_dim {
            self.next = ObsBatch::new(spec, rows);
        }
        self.next.resize(rows);
        self.reward.resize(rows, 0.0);
        self.terminated.resize(rows, false);
        self.truncated.resize(rows, false);
        self.is_success.resize(rows, false);
    }

    /// Whether row `i`'s episode ended (terminated or truncated).
    pub fn done(&self, i: usize) -> bool {
        self.terminated[i] || self.truncated[i]
    }
}

/// Whether [`Rollout::step`] resets the envs whose episodes ended.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Reset {
    /// Reset ended envs at once (on-policy rollouts that run through episode ends).
    Done,
    /// Never reset (fixed-length episodes the agent restarts itself with
    /// [`Rollout::start`]).
    Never,
}

/// The packed buffers of a rollout over a [`VecEnv`] (see the module docs).
#[derive(Debug, Clone, Default)]
pub struct Rollout {
    current: ObsBatch,
    actions: Vec<f32>,
    last: StepBatch,
    step: Step,
    action_dim: usize,
    started: bool,
}

impl Rollout {
    /// Empty buffers; sized by the first [`Rollout::start`].
    pub fn new() -> Self {
        Self::default()
    }

    /// Resets `envs[..rows]` (each continuing its own seed stream) and makes their
    /// observations current.
    pub fn start(&mut self, envs: &mut VecEnv, rows: usize) -> Result<(), EnvError> {
        if rows == 0 || rows > envs.len() {
            return Err(EnvError::Backend(format!(
                "a rollout over {rows} of {} envs",
                envs.len()
            )));
        }
        let spec = envs.spec().clone();
        if self.current.obs_dim != spec.obs_dim || self.current.goal_dim != spec.goal_dim {
            self.current = ObsBatch::new(&spec, rows);
        }
        self.current.resize(rows);
        self.action_dim = spec.action_dim;
        self.actions.resize(rows * spec.action_dim, 0.0);
        self.last.resize(&spec, rows);
        for (i, env) in envs.envs_mut()[..rows].iter_mut().enumerate() {
            let obs = env.reset(None)?;
            self.current.set_row(i, &obs)?;
        }
        self.started = true;
        Ok(())
    }

    /// Whether [`Rollout::start`] has run (on-policy agents start once and carry the
    /// rollout across epochs).
    pub fn is_started(&self) -> bool {
        self.started
    }

    /// Rows in use.
    pub fn rows(&self) -> usize {
        self.current.rows
    }

    /// The current observations: what the next actions answer.
    pub fn current(&self) -> &ObsBatch {
        &self.current
    }

    /// The actions of the next step, `rows × action_dim`, for the agent to fill.
    pub fn actions_mut(&mut self) -> &mut [f32] {
        &mut self.actions
    }

    /// The actions of the next (or, after [`Rollout::step`], the last) step.
    pub fn actions(&self) -> &[f32] {
        &self.actions
    }

    /// The current observations and the action buffer at once (the agent reads one and
    /// writes the other).
    pub fn current_and_actions(&mut self) -> (&ObsBatch, &mut [f32]) {
        (&self.current, &mut self.actions)
    }

    /// The result of the last step.
    pub fn last(&self) -> &StepBatch {
        &self.last
    }

    /// Steps every env in use with its row of the actions. The result's `next` holds the
    /// observations right after the step; the current observations become those, except that
    /// with [`Reset::Done`] an env whose episode ended is reset and its row of the current
    /// observations is the new episode's first.
    pub fn step(&mut self, envs: &mut VecEnv, reset: Reset) -> Result<&StepBatch, EnvError> {
        if !self.started {
            return Err(EnvError::NotRunning);
        }
        let (rows, ad) = (self.current.rows, self.action_dim);
        for (i, env) in envs.envs_mut()[..rows].iter_mut().enumerate() {
            env.step_into(&self.actions[i * ad..(i + 1) * ad], &mut self.step)?;
            let step = &self.step;
            self.last.next.set_row(i, &step.obs)?;
            self.last.reward[i] = step.reward;
            self.last.terminated[i] = step.terminated;
            self.last.truncated[i] = step.truncated;
            self.last.is_success[i] = step.is_success;
            if reset == Reset::Done && (step.terminated || step.truncated) {
                let obs = env.reset(None)?;
                self.current.set_row(i, &obs)?;
            } else {
                self.current.copy_row(i, &self.last.next, i);
            }
        }
        Ok(&self.last)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::Env;

    /// A counter env: the observation is the step count, goal the env's index; episodes of 3.
    struct Counter {
        spec: EnvSpec,
        id: f32,
        t: usize,
        resets: usize,
    }

    impl Env for Counter {
        fn spec(&self) -> &EnvSpec {
            &self.spec
        }
        fn reset(&mut self, _seed: Option<u64>) -> Result<Obs, EnvError> {
            self.t = 0;
            self.resets += 1;
            Ok(self.obs())
        }
        fn step(&mut self, action: &[f32]) -> Result<Step, EnvError> {
            self.t += 1;
            Ok(Step {
                obs: self.obs(),
                reward: action[0],
                terminated: false,
                truncated: self.t == 3,
                is_success: false,
            })
        }
        fn compute_reward(&self, _: &[f32], _: &[f32]) -> f32 {
            0.0
        }
    }

    impl Counter {
        fn obs(&self) -> Obs {
            Obs {
                observation: vec![self.t as f32, self.resets as f32],
                achieved_goal: vec![self.id],
                desired_goal: vec![-self.id],
            }
        }
    }

    fn envs(n: usize) -> VecEnv {
        let spec = EnvSpec {
            name: "counter".into(),
            obs_dim: 2,
            goal_dim: 1,
            action_dim: 1,
            action_low: vec![-1.0],
            action_high: vec![1.0],
            max_episode_steps: 3,
            dt: 1.0,
            epoch_episodes: 1,
        };
        let envs = (0..n)
            .map(|i| {
                Box::new(Counter {
                    spec: spec.clone(),
                    id: i as f32,
                    t: 0,
                    resets: 0,
                }) as Box<dyn Env>
            })
            .collect();
        VecEnv::new(envs).expect("one spec")
    }

    #[test]
    fn packs_rows_and_resets_ended_envs_after_recording_their_final_observation() {
        let mut envs = envs(3);
        let mut r = Rollout::new();
        assert!(r.step(&mut envs, Reset::Done).is_err(), "not started");
        r.start(&mut envs, 2).expect("start");
        assert_eq!(r.current().observation, vec![0.0, 1.0, 0.0, 1.0]);
        assert_eq!(r.current().desired_goal, vec![-0.0, -1.0]);
        for t in 1..=3 {
            r.actions_mut().copy_from_slice(&[t as f32, -(t as f32)]);
            let s = r.step(&mut envs, Reset::Done).expect("step");
            assert_eq!(s.reward, vec![t as f32, -(t as f32)]);
            assert_eq!(s.next.observation(1), &[t as f32, 1.0]);
            assert_eq!(s.truncated, vec![t == 3, t == 3]);
        }
        // The ended envs were reset: their current rows are a new episode's first.
        assert_eq!(r.current().observation, vec![0.0, 2.0, 0.0, 2.0]);
        // The third env was never touched.
        assert_eq!(r.rows(), 2);
    }

    #[test]
    fn without_resets_the_final_observation_stays_current() {
        let mut envs = envs(1);
        let mut r = Rollout::new();
        r.start(&mut envs, 1).expect("start");
        for _ in 0..3 {
            r.step(&mut envs, Reset::Never).expect("step");
        }
        assert_eq!(r.current().observation, vec![3.0, 1.0]);
        assert!(r.start(&mut envs, 2).is_err(), "more rows than envs");
    }
}
