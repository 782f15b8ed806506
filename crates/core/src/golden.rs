//! Golden trajectories (schema 1, docs/results.md): the recorded reset and steps of a task
//! for fixed seeds and actions, and their replay on any [`Env`] — how one backend is measured
//! against another, and how a backend is checked against what it recorded.

use serde::{Deserialize, Serialize};

use crate::{Env, EnvError, Obs};

/// One recorded observation; after a step also its reward and success.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct GoldenObs {
    /// The observation.
    pub observation: Vec<f64>,
    /// The achieved goal.
    pub achieved_goal: Vec<f64>,
    /// The desired goal.
    pub desired_goal: Vec<f64>,
    /// The step's reward (absent for a reset).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub reward: Option<f64>,
    /// The step's success (absent for a reset).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub is_success: Option<bool>,
    /// Whether the step ended the episode (absent for a reset).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub terminated: Option<bool>,
    /// Whether the step hit the time limit (absent for a reset).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub truncated: Option<bool>,
}

impl GoldenObs {
    /// The record of an observation (a reset: no reward, success or episode end).
    pub fn from_obs(obs: &Obs) -> Self {
        let f64s = |v: &[f32]| v.iter().map(|&x| f64::from(x)).collect();
        Self {
            observation: f64s(&obs.observation),
            achieved_goal: f64s(&obs.achieved_goal),
            desired_goal: f64s(&obs.desired_goal),
            reward: None,
            is_success: None,
            terminated: None,
            truncated: None,
        }
    }

    /// The record of a step.
    pub fn from_step(step: &crate::Step) -> Self {
        Self {
            reward: Some(f64::from(step.reward)),
            is_success: Some(step.is_success),
            terminated: Some(step.terminated),
            truncated: Some(step.truncated),
            ..Self::from_obs(&step.obs)
        }
    }

    /// The recorded observation in single precision, as a task reports it.
    pub fn to_obs(&self) -> Obs {
        let f32s = |v: &[f64]| v.iter().map(|&x| x as f32).collect();
        Obs {
            observation: f32s(&self.observation),
            achieved_goal: f32s(&self.achieved_goal),
            desired_goal: f32s(&self.desired_goal),
        }
    }
}

/// One recorded run: a seed, its actions, the reset and every step.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct GoldenRun {
    /// The seed passed to `reset`.
    pub seed: u64,
    /// One action per step.
    pub actions: Vec<Vec<f32>>,
    /// The observation after `reset(seed)`.
    pub reset: GoldenObs,
    /// The observation after each action.
    pub steps: Vec<GoldenObs>,
}

/// A golden file, as `gadrl golden record` and `python/record_golden.py` write it.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct GoldenFile {
    /// Schema version (1).
    pub schema: u32,
    /// The task recorded (its type, or the bare task name for Python's files).
    pub task: String,
    /// Who recorded it (`gadrl`, or absent/`python` for the Python recorder).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub recorded_by: Option<String>,
    /// Which actions were taken (`random` or `expert`).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub actions: Option<String>,
    /// Versions of what recorded it, by name.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub versions: Option<serde_json::Map<String, serde_json::Value>>,
    /// The runs.
    pub runs: Vec<GoldenRun>,
}

/// How far a replayed run is from its recording (largest absolute differences).
#[derive(Debug, Clone, PartialEq)]
pub struct ReplayReport {
    /// The run's seed.
    pub seed: u64,
    /// At reset: observation and desired goal.
    pub reset_obs: f64,
    /// At reset: achieved goal.
    pub reset_achieved: f64,
    /// Steps replayed.
    pub steps: usize,
    /// Over the steps: observation and desired goal.
    pub max_obs: f64,
    /// Over the steps: achieved goal.
    pub max_achieved: f64,
    /// The first step whose difference exceeds the tolerance.
    pub first_beyond: Option<usize>,
    /// Over the steps with a recorded reward: the largest reward difference.
    pub max_reward: f64,
    /// Steps with a recorded reward and success.
    pub judged: usize,
    /// Of those, steps whose reward is within the tolerance.
    pub rewards_equal: usize,
    /// Of those, steps whose success is the same.
    pub successes_equal: usize,
}

impl ReplayReport {
    /// The largest difference of any kind (infinite if a success differs).
    pub fn worst(&self) -> f64 {
        if self.successes_equal < self.judged {
            return f64::INFINITY;
        }
        [
            self.reset_obs,
            self.reset_achieved,
            self.max_obs,
            self.max_achieved,
            self.max_reward,
        ]
        .into_iter()
        .fold(0.0, f64::max)
    }
}

/// Why a run cannot be replayed on a task.
#[derive(Debug, thiserror::Error)]
pub enum ReplayError {
    /// The task's observation parts have other widths than the recording's.
    #[error("{what}: the task gives {got} values, the fixture {want}")]
    Width {
        /// Which part, at which step.
        what: String,
        /// The task's width.
        got: usize,
        /// The recording's width.
        want: usize,
    },
    /// The task failed a reset or refused a recorded action.
    #[error("{what}: {source}")]
    Env {
        /// At which step.
        what: String,
        /// The task's error.
        source: EnvError,
    },
}

fn max_diff(what: String, got: &[f32], want: &[f64]) -> Result<f64, ReplayError> {
    if got.len() != want.len() {
        return Err(ReplayError::Width {
            what,
            got: got.len(),
            want: want.len(),
        });
    }
    Ok(got
        .iter()
        .zip(want)
        .map(|(&g, &w)| (f64::from(g) - w).abs())
        .fold(0.0, f64::max))
}

/// `[observation and desired goal, achieved goal]` differences of `got` from `want`.
fn obs_diff(what: &str, got: &Obs, want: &GoldenObs) -> Result<[f64; 2], ReplayError> {
    let obs = max_diff(
        format!("{what} observation"),
        &got.observation,
        &want.observation,
    )?;
    let desired = max_diff(
        format!("{what} desired_goal"),
        &got.desired_goal,
        &want.desired_goal,
    )?;
    let achieved = max_diff(
        format!("{what} achieved_goal"),
        &got.achieved_goal,
        &want.achieved_goal,
    )?;
    Ok([obs.max(desired), achieved])
}

/// How a replay starts its episode.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Start {
    /// `reset(seed)`: the task's own RNG makes the recorded start (same backend).
    Seed,
    /// `reset_to(recorded reset)`: the task is put in the recorded start (another backend,
    /// whose RNG made it).
    Recorded,
}

/// Replays `run` on `env`: the start `start`, then the recorded actions until the recording
/// or the episode ends, comparing every observation, reward and success.
pub fn replay(
    env: &mut dyn Env,
    run: &GoldenRun,
    tolerance: f64,
    start: Start,
) -> Result<ReplayReport, ReplayError> {
    let name = format!("seed {}", run.seed);
    let env_error = |what: String| move |source| ReplayError::Env { what, source };
    let obs = match start {
        Start::Seed => env.reset(Some(run.seed)),
        Start::Recorded => env.reset_to(&run.reset.to_obs()),
    }
    .map_err(env_error(format!("{name} reset")))?;
    let [reset_obs, reset_achieved] = obs_diff(&format!("{name} reset"), &obs, &run.reset)?;
    let mut report = ReplayReport {
        seed: run.seed,
        reset_obs,
        reset_achieved,
        steps: 0,
        max_obs: 0.0,
        max_achieved: 0.0,
        first_beyond: None,
        max_reward: 0.0,
        judged: 0,
        rewards_equal: 0,
        successes_equal: 0,
    };
    for (t, (action, want)) in run.actions.iter().zip(&run.steps).enumerate() {
        let what = format!("{name} step {t}");
        let step = env.step(action).map_err(env_error(what.clone()))?;
        let [d_obs, d_achieved] = obs_diff(&what, &step.obs, want)?;
        report.steps += 1;
        if report.first_beyond.is_none() && d_obs.max(d_achieved) > tolerance {
            report.first_beyond = Some(t);
        }
        report.max_obs = report.max_obs.max(d_obs);
        report.max_achieved = report.max_achieved.max(d_achieved);
        if let (Some(r), Some(s)) = (want.reward, want.is_success) {
            let d_reward = (f64::from(step.reward) - r).abs();
            report.judged += 1;
            report.max_reward = report.max_reward.max(d_reward);
            report.rewards_equal += usize::from(d_reward <= tolerance);
            report.successes_equal += usize::from(step.is_success == s);
        }
        if step.terminated || step.truncated {
            break;
        }
    }
    Ok(report)
}
