//! The tune's optimizers, ask/tell from Python: the same configs, search spaces, encodings and
//! seeds as `gadrl tune`, so a Python loop asks the candidates a Rust tune asks.
//!
//! A batch optimizer (the GA's `steady_state` and `generational` schemes, random search, the
//! grid) is asked a batch at a time inside; Python may take its candidates a few at a time and
//! tell them in any order, and the optimizer hears of the batch once all of it is told. An
//! asynchronous one (the GA's `steady_state_async`) is asked and told one candidate at a time.

use std::collections::BTreeMap;
use std::sync::{Arc, Mutex};

use gadrl_core::{
    answers_bar, cache_key, AsyncOptimizer, Candidate, Fitness, Hyperparams, InverseEpochs,
    OptimizerConfig, OptimizerContext, OptimizerError,
};
use gadrl_ga::{BinaryEncoding, Decoding, SpaceSpec};
use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;
use serde_json::{json, Value};

use crate::errors::{config_error, from_config, GadrlError};

/// A candidate as Python gets it: index, genome (bits), hyperparameters (JSON), the fitness it
/// must strictly beat to matter, and an earlier candidate whose result answers it.
type PyCandidate = (u64, Option<String>, String, Option<f64>, Option<u64>);

/// A scored candidate as Python gets it: index, genome, hyperparameters (JSON), fitness.
type PyScored = (u64, Option<String>, String, f64);

/// The state schema written by `state()`.
const STATE_SCHEMA: u32 = 1;

/// How an optimizer was made: enough to make it again.
#[derive(Clone)]
struct Recipe {
    config: Value,
    space: Value,
    encoding: Option<Value>,
    seed: u64,
    keep: usize,
    /// Sets asked first (`OptimizerContext::initial`): a JSON list of tables, `null` for none.
    initial: Value,
}

/// A told result that answers later candidates with the same genome: a finished result
/// answers any; one pruned while it had to beat `must_beat` answers those with a bar at
/// least as high (they would have been pruned no later).
#[derive(Clone, Copy)]
struct Answer {
    index: u64,
    pruned_below: Option<f64>,
}

struct AskTell {
    recipe: Recipe,
    optimizer: Box<dyn gadrl_core::Optimizer>,
    asynchronous: bool,
    /// Batch protocol: the optimizer's state before the current batch was asked.
    checkpoint: Value,
    /// Batch protocol: the current batch, the first `handed` of it given to Python.
    batch: Vec<Candidate>,
    handed: usize,
    /// Told results not yet passed on (batch protocol) by index, with whether each was pruned.
    told: BTreeMap<u64, (f64, bool)>,
    /// Results that answer later candidates, by cache key.
    answers: BTreeMap<String, Answer>,
}

/// The tune's cache key of `c` ([`cache_key`]).
fn key(c: &Candidate) -> String {
    cache_key(c.genome.as_ref(), &c.hyperparams)
}

fn optimizer_error(py: Python<'_>, e: OptimizerError) -> PyErr {
    match e {
        OptimizerError::Config(c) => from_config(py, &c),
        OptimizerError::TellMismatch { .. } => PyValueError::new_err(e.to_string()),
        other => GadrlError::new_err(other.to_string()),
    }
}

/// A field that did not deserialize, as a config error naming the key `key(path)` gives for
/// its path (`path` empty when the value itself is bad).
fn at_path(
    py: Python<'_>,
    e: serde_path_to_error::Error<serde_json::Error>,
    key: impl Fn(&str) -> String,
) -> PyErr {
    let path = e.path().to_string();
    let path = if path == "." { "" } else { path.as_str() };
    config_error(py, &key(path), e.into_inner())
}

fn json_error(e: serde_json::Error) -> PyErr {
    GadrlError::new_err(format!("optimizer state: {e}"))
}

impl AskTell {
    fn build(py: Python<'_>, recipe: Recipe) -> PyResult<Self> {
        let config: Box<dyn OptimizerConfig> = serde_path_to_error::deserialize(&recipe.config)
            .map_err(|e| at_path(py, e, |path| path.to_string()))?;
        config.validate().map_err(|e| from_config(py, &e))?;
        let spec: SpaceSpec = serde_path_to_error::deserialize(&recipe.space).map_err(|e| {
            at_path(py, e, |path| {
                if path.is_empty() {
                    "space".to_string()
                } else {
                    format!("space.{path}")
                }
            })
        })?;
        let (space, default_decoding) = spec
            .resolve()
            .map_err(|e| from_config(py, &e.under("space")))?;
        let decoding: Decoding = match &recipe.encoding {
            None => default_decoding,
            Some(v) => {
                serde_json::from_value(v.clone()).map_err(|e| config_error(py, "encoding", e))?
            }
        };
        let encoding =
            BinaryEncoding::new(space.clone(), decoding).map_err(|e| from_config(py, &e))?;
        if recipe.keep == 0 {
            return Err(config_error(py, "keep", "must be at least 1"));
        }
        let initial: Vec<Hyperparams> = if recipe.initial.is_null() {
            Vec::new()
        } else {
            serde_path_to_error::deserialize(&recipe.initial)
                .map_err(|e| at_path(py, e, |path| format!("initial{path}")))?
        };
        let context = OptimizerContext {
            space,
            encoding: Arc::new(encoding),
            seed: recipe.seed,
            keep: recipe.keep,
            initial,
        };
        let mut optimizer = config.build(&context).map_err(|e| optimizer_error(py, e))?;
        let asynchronous = optimizer.as_async().is_some();
        let checkpoint = optimizer.save_state().map_err(|e| optimizer_error(py, e))?;
        Ok(Self {
            asynchronous,
            recipe,
            optimizer,
            checkpoint,
            batch: Vec::new(),
            handed: 0,
            told: BTreeMap::new(),
            answers: BTreeMap::new(),
        })
    }

    /// The earlier candidate whose result answers `c`: a told one (see [`Answer`]), else one
    /// asked before it and not yet told.
    fn duplicate_of(&self, c: &Candidate, asked: &[Candidate]) -> Option<u64> {
        let k = key(c);
        // The tune's rule, with must-beat fitnesses for bars (higher, stricter).
        if let Some(a) = self.answers.get(&k) {
            if answers_bar(a.pruned_below, c.must_beat) {
                return Some(a.index);
            }
        }
        asked
            .iter()
            .filter(|e| e.index < c.index && !self.told.contains_key(&e.index))
            .find(|e| key(e) == k && e.must_beat == c.must_beat)
            .map(|e| e.index)
    }

    fn to_python(&self, c: &Candidate, asked: &[Candidate]) -> PyCandidate {
        (
            c.index,
            c.genome.as_ref().map(ToString::to_string),
            serde_json::to_string(&c.hyperparams).unwrap_or_else(|_| "{}".into()),
            c.must_beat,
            self.duplicate_of(c, asked),
        )
    }

    /// The asynchronous protocol of an optimizer built with one.
    fn protocol(&mut self) -> PyResult<&mut dyn AsyncOptimizer> {
        self.optimizer
            .as_async()
            .ok_or_else(|| GadrlError::new_err("the optimizer has no asynchronous protocol"))
    }

    /// The asynchronous optimizer's candidates in flight (none for a batch one).
    fn in_flight(&mut self) -> Vec<Candidate> {
        self.optimizer
            .as_async()
            .map(|a| a.in_flight())
            .unwrap_or_default()
    }

    fn ask(&mut self, py: Python<'_>, n: Option<usize>) -> PyResult<Vec<PyCandidate>> {
        if self.asynchronous {
            let new = self
                .protocol()?
                .ask_more(n.unwrap_or(1))
                .map_err(|e| optimizer_error(py, e))?;
            let in_flight = self.in_flight();
            return Ok(new.iter().map(|c| self.to_python(c, &in_flight)).collect());
        }
        if self.handed == self.batch.len() && self.told.len() == self.batch.len() {
            // Between batches.
            self.batch.clear();
            self.handed = 0;
            self.told.clear();
            if self.optimizer.is_finished() {
                return Ok(Vec::new());
            }
            self.checkpoint = self
                .optimizer
                .save_state()
                .map_err(|e| optimizer_error(py, e))?;
            self.batch = self.optimizer.ask().map_err(|e| optimizer_error(py, e))?;
        }
        let remaining = self.batch.len() - self.handed;
        let take = n.unwrap_or(remaining).min(remaining);
        let start = self.handed;
        self.handed += take;
        let asked = &self.batch[..self.handed];
        Ok(self.batch[start..start + take]
            .iter()
            .map(|c| self.to_python(c, asked))
            .collect())
    }

    fn tell(&mut self, py: Python<'_>, index: u64, fitness: f64, pruned: bool) -> PyResult<()> {
        let candidate = if self.asynchronous {
            self.in_flight().into_iter().find(|c| c.index == index)
        } else {
            self.batch[..self.handed]
                .iter()
                .find(|c| c.index == index)
                .cloned()
        };
        let Some(candidate) = candidate else {
            return Err(PyValueError::new_err(format!(
                "candidate #{index} is not waiting for a result (never asked, or told already)"
            )));
        };
        if self.told.contains_key(&index) {
            return Err(PyValueError::new_err(format!(
                "candidate #{index} was told already"
            )));
        }
        self.remember(&candidate, pruned);
        if self.asynchronous {
            self.protocol()?
                .tell_one(index, fitness)
                .map_err(|e| optimizer_error(py, e))?;
            return Ok(());
        }
        self.told.insert(index, (fitness, pruned));
        if self.told.len() == self.batch.len() {
            let fitness: Vec<f64> = self
                .batch
                .iter()
                .map(|c| self.told.get(&c.index).map_or(f64::NEG_INFINITY, |t| t.0))
                .collect();
            self.optimizer
                .tell(&fitness)
                .map_err(|e| optimizer_error(py, e))?;
        }
        Ok(())
    }

    fn remember(&mut self, c: &Candidate, pruned: bool) {
        let new = Answer {
            index: c.index,
            pruned_below: if pruned { c.must_beat } else { None },
        };
        let slot = self.answers.entry(key(c)).or_insert(new);
        // Keep the result that answers the most: a finished one, else the one pruned latest
        // (under the lowest bar). Told results come in any order, so a kept pruned one gives
        // way to a new one it would not have answered itself (bars are never NaN: they are
        // told fitnesses, finite or −∞).
        let better =
            slot.pruned_below.is_some() && !answers_bar(slot.pruned_below, new.pruned_below);
        if better {
            *slot = new;
        }
    }

    fn state(&self) -> PyResult<Value> {
        let optimizer = if self.asynchronous {
            self.optimizer
                .save_state()
                .map_err(|e| GadrlError::new_err(e.to_string()))?
        } else {
            self.checkpoint.clone()
        };
        let told: Vec<Value> = self
            .told
            .iter()
            .map(|(i, (f, p))| json!([i, f.is_finite().then_some(*f), p]))
            .collect();
        let answers: serde_json::Map<String, Value> = self
            .answers
            .iter()
            .map(|(k, a)| (k.clone(), json!([a.index, a.pruned_below])))
            .collect();
        Ok(json!({
            "schema": STATE_SCHEMA,
            "gadrl_version": gadrl_core::VERSION,
            "optimizer_config": self.recipe.config,
            "space": self.recipe.space,
            "encoding": self.recipe.encoding,
            "seed": self.recipe.seed,
            "keep": self.recipe.keep,
            "initial": self.recipe.initial,
            "optimizer": optimizer,
            "asked": self.batch[..self.handed].iter().map(|c| c.index).collect::<Vec<_>>(),
            "told": told,
            "answers": answers,
        }))
    }

    fn from_state(py: Python<'_>, state: &Value) -> PyResult<Self> {
        let bad = |what: &str| GadrlError::new_err(format!("optimizer state: {what}"));
        if state.get("schema").and_then(Value::as_u64) != Some(u64::from(STATE_SCHEMA)) {
            return Err(bad(
                "not a gadrl optimizer state of this version (schema 1)",
            ));
        }
        let field = |k: &str| {
            state
                .get(k)
                .cloned()
                .ok_or_else(|| bad(&format!("no `{k}`")))
        };
        let recipe = Recipe {
            config: field("optimizer_config")?,
            space: field("space")?,
            encoding: state.get("encoding").filter(|v| !v.is_null()).cloned(),
            seed: field("seed")?
                .as_u64()
                .ok_or_else(|| bad("`seed` is not a count"))?,
            keep: field("keep")?
                .as_u64()
                .ok_or_else(|| bad("`keep` is not a count"))? as usize,
            // States written before initial sets existed have none.
            initial: state.get("initial").cloned().unwrap_or(Value::Null),
        };
        let mut this = Self::build(py, recipe)?;
        this.optimizer
            .load_state(field("optimizer")?)
            .map_err(|e| optimizer_error(py, e))?;
        let asked: Vec<u64> = serde_json::from_value(field("asked")?).map_err(json_error)?;
        let told: Vec<(u64, Option<f64>, bool)> =
            serde_json::from_value(field("told")?).map_err(json_error)?;
        let answers: BTreeMap<String, (u64, Option<f64>)> =
            serde_json::from_value(field("answers")?).map_err(json_error)?;
        this.answers = answers
            .into_iter()
            .map(|(k, (index, pruned_below))| {
                (
                    k,
                    Answer {
                        index,
                        pruned_below,
                    },
                )
            })
            .collect();
        if !this.asynchronous {
            this.checkpoint = field("optimizer")?;
            if !asked.is_empty() {
                // The batch is asked again from the checkpoint: the same candidates.
                this.batch = this.optimizer.ask().map_err(|e| optimizer_error(py, e))?;
                this.handed = asked.len();
                let again: Vec<u64> = this
                    .batch
                    .iter()
                    .take(asked.len())
                    .map(|c| c.index)
                    .collect();
                if again != asked || this.handed > this.batch.len() {
                    return Err(bad(
                        "the optimizer asks another batch than the state recorded",
                    ));
                }
                for (index, fitness, pruned) in told {
                    if !asked.contains(&index) {
                        return Err(bad("a told candidate that was not asked"));
                    }
                    this.told
                        .insert(index, (fitness.unwrap_or(f64::NEG_INFINITY), pruned));
                }
            }
        }
        Ok(this)
    }
}

/// An optimizer driven from Python by ask/tell (`gadrl.GA`, `gadrl.RandomSearch` and
/// `gadrl.Optimizer` wrap it).
#[pyclass(module = "gadrl._gadrl", frozen)]
pub(crate) struct Optimizer {
    inner: Mutex<AskTell>,
}

impl Optimizer {
    fn inner(&self) -> PyResult<std::sync::MutexGuard<'_, AskTell>> {
        self.inner
            .lock()
            .map_err(|_| GadrlError::new_err("the optimizer was poisoned by an earlier failure"))
    }
}

fn parse(py: Python<'_>, what: &str, text: &str) -> PyResult<Value> {
    serde_json::from_str(text).map_err(|e| config_error(py, what, e))
}

#[pymethods]
impl Optimizer {
    /// An optimizer of config `config_json` (a JSON object with its `type`) over the space
    /// `space_json` (a preset name or a list of parameters), `encoding_json` (`"binary"` or
    /// `"paper"`; null: the space's default), seeded with `seed`, keeping the `keep` best
    /// exactly (its pruning bound).
    #[new]
    fn new(
        py: Python<'_>,
        config_json: &str,
        space_json: &str,
        encoding_json: &str,
        seed: u64,
        keep: usize,
        initial_json: &str,
    ) -> PyResult<Self> {
        let encoding = parse(py, "encoding", encoding_json)?;
        let recipe = Recipe {
            config: parse(py, "optimizer", config_json)?,
            space: parse(py, "space", space_json)?,
            encoding: (!encoding.is_null()).then_some(encoding),
            seed,
            keep,
            initial: parse(py, "initial", initial_json)?,
        };
        Ok(Self {
            inner: Mutex::new(AskTell::build(py, recipe)?),
        })
    }

    /// Continues from a `state()`.
    #[staticmethod]
    fn from_state(py: Python<'_>, state_json: &str) -> PyResult<Self> {
        let state: Value = serde_json::from_str(state_json).map_err(json_error)?;
        Ok(Self {
            inner: Mutex::new(AskTell::from_state(py, &state)?),
        })
    }

    /// Up to `n` candidates to evaluate (`None`: the rest of the current batch, or one for an
    /// asynchronous optimizer); empty while it waits for results, and once finished.
    #[pyo3(signature = (n=None))]
    fn ask(&self, py: Python<'_>, n: Option<usize>) -> PyResult<Vec<PyCandidate>> {
        self.inner()?.ask(py, n)
    }

    /// The fitness of asked candidate `index` (`None`: the evaluation failed; higher is
    /// better). `pruned`: it was trained only to its epoch bound and did not beat the bar.
    #[pyo3(signature = (index, fitness, pruned=false))]
    fn tell(&self, py: Python<'_>, index: u64, fitness: Option<f64>, pruned: bool) -> PyResult<()> {
        let fitness = match fitness {
            None => f64::NEG_INFINITY,
            Some(f) if f.is_nan() || f == f64::INFINITY => {
                return Err(PyValueError::new_err(format!(
                    "fitness of candidate #{index} is {f}; give a finite number, or None for a failed evaluation"
                )))
            }
            Some(f) => f,
        };
        self.inner()?.tell(py, index, fitness, pruned)
    }

    /// Whether nothing more will be asked.
    fn is_finished(&self) -> PyResult<bool> {
        let inner = self.inner()?;
        Ok(inner.optimizer.is_finished()
            && inner.handed == inner.batch.len()
            && inner.told.len() == inner.batch.len())
    }

    /// Whether candidates are asked and told one at a time.
    #[getter]
    fn asynchronous(&self) -> PyResult<bool> {
        Ok(self.inner()?.asynchronous)
    }

    /// Candidates asked and not yet told, by index.
    fn pending(&self) -> PyResult<Vec<u64>> {
        let mut inner = self.inner()?;
        Ok(if inner.asynchronous {
            inner.in_flight().iter().map(|c| c.index).collect()
        } else {
            inner.batch[..inner.handed]
                .iter()
                .map(|c| c.index)
                .filter(|i| !inner.told.contains_key(i))
                .collect()
        })
    }

    /// The best told candidate as `(index, genome, hyperparameters JSON, fitness)`.
    fn best(&self) -> PyResult<Option<PyScored>> {
        Ok(self.inner()?.optimizer.best().map(|s| {
            (
                s.index,
                s.genome.as_ref().map(ToString::to_string),
                serde_json::to_string(&s.hyperparams).unwrap_or_else(|_| "{}".into()),
                s.fitness,
            )
        }))
    }

    /// Everything needed to continue, as JSON (`from_state` reads it).
    fn state(&self) -> PyResult<String> {
        serde_json::to_string(&self.inner()?.state()?).map_err(json_error)
    }
}

/// The epochs a run may train before it can no longer strictly beat `must_beat` under the
/// paper's fitness (1 / epochs to the target), one seed per evaluation; `None`: no bound.
#[pyfunction]
pub(crate) fn epoch_bound(must_beat: f64, max_epochs: u32) -> Option<u32> {
    InverseEpochs {}.epoch_bound(must_beat, max_epochs, 1)
}
