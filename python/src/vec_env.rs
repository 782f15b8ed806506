//! Several envs of one task, stepped together on threads with the interpreter's lock
//! released, their results packed into one array per quantity (no per-env Python objects).
//! Autoreset follows Gymnasium 1.x's default (next step): the step after an episode ends
//! resets that env instead of stepping it.

use std::sync::Mutex;

use gadrl_core::{EnvError, EnvSpec, Obs, Step};
use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;
use pyo3::types::PyByteArray;

use crate::bytes::{f32s, f64_array_of, flags};
use crate::env::{compute_rewards, ObsArrays};
use crate::errors::{from_env, GadrlError, ResetNeeded};
use crate::task::task_config;

/// What one env did this step.
#[derive(Default)]
struct Slot {
    step: Step,
    /// It was reset this step (autoreset) instead of stepped.
    reset: bool,
    /// Its episode ended: the next step resets it.
    ended: bool,
}

struct State {
    envs: Vec<Box<dyn gadrl_core::Env>>,
    slots: Vec<Slot>,
    started: bool,
}

/// `num_envs` envs of one task (`gadrl.make_vec` wraps it in a `gymnasium.vector.VectorEnv`).
#[pyclass(module = "gadrl._gadrl", frozen)]
pub(crate) struct VecEnv {
    spec: EnvSpec,
    threads: usize,
    state: Mutex<State>,
}

/// The packed observations of `obs` (one per env).
fn pack<'py, 'a>(
    py: Python<'py>,
    obs: impl Iterator<Item = &'a Obs> + Clone,
    n: usize,
) -> PyResult<ObsArrays<'py>> {
    let flat = |part: fn(&Obs) -> &[f32]| {
        obs.clone()
            .flat_map(move |o| part(o).iter().map(|&v| f64::from(v)))
            .collect::<Vec<f64>>()
    };
    let (o, a, d) = (
        flat(|o| &o.observation),
        flat(|o| &o.achieved_goal),
        flat(|o| &o.desired_goal),
    );
    debug_assert!(n == 0 || o.len() % n == 0);
    Ok((
        f64_array_of(py, o.into_iter())?,
        f64_array_of(py, a.into_iter())?,
        f64_array_of(py, d.into_iter())?,
    ))
}

impl VecEnv {
    /// Runs `f` on every env (its index, the env, its slot) with the interpreter's lock
    /// released: the envs split into `threads` runs of neighbours, the calling thread taking
    /// the first and a scoped thread each other one. Threads started per step cost ~10 µs
    /// each; a pool's idle workers would spin on the cores the interpreter needs between steps.
    fn each_env(
        &self,
        py: Python<'_>,
        state: &mut State,
        f: impl Fn(usize, &mut dyn gadrl_core::Env, &mut Slot) -> Result<(), EnvError> + Sync,
    ) -> PyResult<()> {
        let State { envs, slots, .. } = state;
        let per = envs.len().div_ceil(self.threads.max(1)).max(1);
        let run = |first: usize, envs: &mut [Box<dyn gadrl_core::Env>], slots: &mut [Slot]| {
            envs.iter_mut()
                .zip(slots.iter_mut())
                .enumerate()
                .try_for_each(|(k, (env, slot))| f(first + k, env.as_mut(), slot))
        };
        py.detach(|| {
            std::thread::scope(|scope| {
                let mut chunks = envs.chunks_mut(per).zip(slots.chunks_mut(per)).enumerate();
                let Some((_, (envs0, slots0))) = chunks.next() else {
                    return Ok(());
                };
                let others: Vec<_> = chunks
                    .map(|(c, (e, s))| scope.spawn(move || run(c * per, e, s)))
                    .collect();
                let mut result = run(0, envs0, slots0);
                for handle in others {
                    let r = handle.join().unwrap_or_else(|_| {
                        Err(EnvError::Backend("an env thread panicked".into()))
                    });
                    result = result.and(r);
                }
                result
            })
        })
        .map_err(|e| from_env(py, e))
    }

    fn state(&self) -> PyResult<std::sync::MutexGuard<'_, State>> {
        crate::errors::lock_env(&self.state)
    }
}

/// The step's results: observations, rewards, terminated, truncated, is_success, and which
/// envs were reset this step.
type StepArrays<'py> = (
    ObsArrays<'py>,
    Bound<'py, PyByteArray>,
    Bound<'py, PyByteArray>,
    Bound<'py, PyByteArray>,
    Bound<'py, PyByteArray>,
    Bound<'py, PyByteArray>,
);

#[pymethods]
impl VecEnv {
    /// `num_envs` envs of `task` with the fields of `fields_json`; env `i` is built with seed
    /// `seed + i`. `threads` (default: one per core, at most `num_envs`) step them.
    #[new]
    #[pyo3(signature = (task, fields_json, num_envs, seed, threads=None))]
    fn new(
        py: Python<'_>,
        task: &str,
        fields_json: &str,
        num_envs: usize,
        seed: u64,
        threads: Option<usize>,
    ) -> PyResult<Self> {
        if !(1..=65_536).contains(&num_envs) {
            return Err(PyValueError::new_err(format!(
                "num_envs must be in 1..=65536, got {num_envs}"
            )));
        }
        let config = task_config(py, task, fields_json)?;
        let envs = (0..num_envs as u64)
            .map(|i| config.build(seed.wrapping_add(i)))
            .collect::<Result<Vec<_>, _>>()
            .map_err(|e| from_env(py, e))?;
        let cores = std::thread::available_parallelism().map_or(1, |n| n.get());
        let threads = threads.unwrap_or(cores).clamp(1, num_envs);
        Ok(Self {
            spec: envs[0].spec().clone(),
            threads,
            state: Mutex::new(State {
                slots: (0..num_envs).map(|_| Slot::default()).collect(),
                envs,
                started: false,
            }),
        })
    }

    /// The task's spec as JSON.
    fn spec_json(&self) -> PyResult<String> {
        serde_json::to_string(&self.spec).map_err(|e| GadrlError::new_err(e.to_string()))
    }

    /// The number of envs.
    #[getter]
    fn num_envs(&self) -> PyResult<usize> {
        Ok(self.state()?.envs.len())
    }

    /// The number of threads stepping them.
    #[getter]
    fn threads(&self) -> usize {
        self.threads
    }

    /// Resets every env, env `i` with `seeds[i]` (`None`: continue its stream).
    fn reset<'py>(&self, py: Python<'py>, seeds: Vec<Option<u64>>) -> PyResult<ObsArrays<'py>> {
        let mut guard = self.state()?;
        let state = &mut *guard;
        let n = state.envs.len();
        if seeds.len() != n {
            return Err(PyValueError::new_err(format!(
                "reset got {} seeds for {n} envs",
                seeds.len()
            )));
        }
        self.each_env(py, state, |i, env, slot| {
            slot.step.obs = env.reset(seeds[i])?;
            slot.reset = true;
            slot.ended = false;
            Ok(())
        })?;
        state.started = true;
        pack(py, state.slots.iter().map(|s| &s.step.obs), n)
    }

    /// Steps every env with its float32 action (`actions`: the bytes of a
    /// `(num_envs, action_dim)` array); an env whose episode ended last step is reset instead.
    fn step<'py>(&self, py: Python<'py>, actions: &[u8]) -> PyResult<StepArrays<'py>> {
        let actions = f32s(actions, "actions")?;
        let mut guard = self.state()?;
        let state = &mut *guard;
        let n = state.envs.len();
        let dim = self.spec.action_dim;
        if actions.len() != n * dim {
            return Err(PyValueError::new_err(format!(
                "actions must have shape ({n}, {dim}), got {} values",
                actions.len()
            )));
        }
        if let Some(i) = actions
            .chunks_exact(dim.max(1))
            .position(|a| a.iter().any(|v| !v.is_finite()))
        {
            return Err(PyValueError::new_err(format!(
                "the action of env {i} holds a non-finite value"
            )));
        }
        if !state.started {
            return Err(ResetNeeded::new_err(
                "step() called before reset(): call reset() first",
            ));
        }
        self.each_env(py, state, |i, env, slot| {
            if slot.ended {
                let obs = env.reset(None)?;
                slot.step = Step {
                    obs,
                    ..Step::default()
                };
                slot.reset = true;
                slot.ended = false;
            } else {
                env.step_into(&actions[i * dim..(i + 1) * dim], &mut slot.step)?;
                slot.reset = false;
                slot.ended = slot.step.terminated || slot.step.truncated;
            }
            Ok(())
        })?;
        let slots = &state.slots;
        Ok((
            pack(py, slots.iter().map(|s| &s.step.obs), n)?,
            f64_array_of(py, slots.iter().map(|s| f64::from(s.step.reward)))?,
            flags(py, slots.iter().map(|s| s.step.terminated))?,
            flags(py, slots.iter().map(|s| s.step.truncated))?,
            flags(py, slots.iter().map(|s| s.step.is_success))?,
            flags(py, slots.iter().map(|s| s.reset))?,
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
        compute_rewards(py, state.envs[0].as_ref(), achieved, desired)
    }
}
