//! One env, stepped from Python.

use std::sync::Mutex;

use gadrl::render::{draw, Frame};
use gadrl_core::{EnvSpec, Step};
use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;
use pyo3::types::PyByteArray;

use crate::bytes::{f32s, f64_array, f64_array_of};
use crate::errors::{from_env, GadrlError, ResetNeeded};
use crate::task::task_config;

/// An observation as three float64 `bytearray`s: observation, achieved goal, desired goal.
pub(crate) type ObsArrays<'py> = (
    Bound<'py, PyByteArray>,
    Bound<'py, PyByteArray>,
    Bound<'py, PyByteArray>,
);

struct State {
    env: Box<dyn gadrl_core::Env>,
    step: Step,
    /// Between a reset and the episode's end.
    running: bool,
    /// Whether the last step (false after a reset) counted as a success, for the picture.
    success: bool,
}

/// One env of a registered task (`gadrl.make` wraps it in a `gymnasium.Env`).
#[pyclass(module = "gadrl._gadrl", frozen)]
pub(crate) struct Env {
    spec: EnvSpec,
    task: String,
    state: Mutex<State>,
}

impl Env {
    fn state(&self) -> PyResult<std::sync::MutexGuard<'_, State>> {
        crate::errors::lock_env(&self.state)
    }
}

#[pymethods]
impl Env {
    /// Builds task `task` with the fields of `fields_json` (a JSON object); `seed` seeds it
    /// until the first `reset(seed)`.
    #[new]
    fn new(py: Python<'_>, task: &str, fields_json: &str, seed: u64) -> PyResult<Self> {
        let config = task_config(py, task, fields_json)?;
        let env = config.build(seed).map_err(|e| from_env(py, e))?;
        Ok(Self {
            spec: env.spec().clone(),
            task: task.to_string(),
            state: Mutex::new(State {
                env,
                step: Step::default(),
                running: false,
                success: false,
            }),
        })
    }

    /// The task's spec as JSON (dimensions, action bounds, episode length, control step).
    fn spec_json(&self) -> PyResult<String> {
        serde_json::to_string(&self.spec).map_err(|e| GadrlError::new_err(e.to_string()))
    }

    /// The registered task name.
    #[getter]
    fn task(&self) -> &str {
        &self.task
    }

    /// Starts an episode (`seed` reseeds the task; `None` continues its stream).
    #[pyo3(signature = (seed=None))]
    fn reset<'py>(&self, py: Python<'py>, seed: Option<u64>) -> PyResult<ObsArrays<'py>> {
        let mut guard = self.state()?;
        let state = &mut *guard;
        let obs = py
            .detach(|| state.env.reset(seed))
            .map_err(|e| from_env(py, e))?;
        state.running = true;
        state.success = false;
        Ok((
            f64_array(py, &obs.observation)?,
            f64_array(py, &obs.achieved_goal)?,
            f64_array(py, &obs.desired_goal)?,
        ))
    }

    /// One step with the float32 action in `action` (an array's bytes): the observation,
    /// reward, terminated, truncated and is_success.
    #[allow(clippy::type_complexity)]
    fn step<'py>(
        &self,
        py: Python<'py>,
        action: &[u8],
    ) -> PyResult<(ObsArrays<'py>, f64, bool, bool, bool)> {
        let action = f32s(action, "action")?;
        let mut guard = self.state()?;
        let state = &mut *guard;
        if !state.running {
            return Err(ResetNeeded::new_err(
                "step() called on an episode that is not running: call reset() first",
            ));
        }
        let State { env, step, .. } = state;
        py.detach(|| env.step_into(&action, step))
            .map_err(|e| from_env(py, e))?;
        state.running = !(step.terminated || step.truncated);
        state.success = step.is_success;
        let s = &state.step;
        Ok((
            (
                f64_array(py, &s.obs.observation)?,
                f64_array(py, &s.obs.achieved_goal)?,
                f64_array(py, &s.obs.desired_goal)?,
            ),
            f64::from(s.reward),
            s.terminated,
            s.truncated,
            s.is_success,
        ))
    }

    /// The rewards for goals packed `goal_dim` apart (float32 bytes), as float64 bytes.
    fn compute_rewards<'py>(
        &self,
        py: Python<'py>,
        achieved: &[u8],
        desired: &[u8],
    ) -> PyResult<Bound<'py, PyByteArray>> {
        let state = self.state()?;
        compute_rewards(py, state.env.as_ref(), achieved, desired)
    }

    /// Whether the task has a world to draw.
    fn has_scene(&self) -> PyResult<bool> {
        Ok(self.state()?.env.scene().is_some())
    }

    /// The current state drawn (three views side by side) as `(width, height, rgb bytes)`;
    /// `None` for a task without a world.
    fn render<'py>(
        &self,
        py: Python<'py>,
    ) -> PyResult<Option<(u32, u32, Bound<'py, PyByteArray>)>> {
        let (scene, success) = {
            let state = self.state()?;
            (state.env.scene(), state.success)
        };
        let Some(scene) = scene else {
            return Ok(None);
        };
        let (w, h, frames) = py
            .detach(|| draw(&[Frame { scene, success }]))
            .map_err(|e| GadrlError::new_err(e.to_string()))?;
        let Some(frame) = frames.into_iter().next() else {
            return Ok(None);
        };
        Ok(Some((w, h, PyByteArray::new(py, &frame))))
    }
}

/// The rewards `env` gives for goals packed `goal_dim` apart (float32 bytes), as float64
/// bytes.
pub(crate) fn compute_rewards<'py>(
    py: Python<'py>,
    env: &dyn gadrl_core::Env,
    achieved: &[u8],
    desired: &[u8],
) -> PyResult<Bound<'py, PyByteArray>> {
    let achieved = f32s(achieved, "achieved_goal")?;
    let desired = f32s(desired, "desired_goal")?;
    let g = env.spec().goal_dim.max(1);
    if achieved.len() != desired.len() || achieved.len() % g != 0 {
        return Err(PyValueError::new_err(format!(
            "achieved_goal and desired_goal must hold the same number of goals of {g} values \
             each, got {} and {} values",
            achieved.len(),
            desired.len()
        )));
    }
    let mut out = vec![0.0f32; achieved.len() / g];
    env.compute_rewards(&achieved, &desired, &mut out);
    f64_array_of(py, out.iter().map(|&r| f64::from(r)))
}
