//! The `gadrl tune FILE` config: one objective, one optimizer (`gadrl list` shows every field).

use std::path::Path;
use std::sync::Arc;

use gadrl_core::{
    ConfigError, ExecutorConfig, ExecutorContext, Fitness, GradedEpochs, ObjectiveConfig,
    ObjectiveContext, OptimizerConfig, OptimizerContext, StopRule, TuneSettings, Tuner,
};
use gadrl_ga::{BinaryEncoding, Decoding, GaConfig, SpaceSpec};
use schemars::JsonSchema;
use serde::{Deserialize, Serialize};

use crate::input::InputError;

/// A whole tune file: `[tune]` and `[objective]`.
#[derive(Debug, Serialize, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct TuneFile {
    /// How to search.
    pub tune: TuneSection,
    /// What a candidate is evaluated on (a plugin: `type = "..."`).
    #[schemars(schema_with = "crate::schema::objective")]
    pub objective: Box<dyn ObjectiveConfig>,
}

fn default_name() -> String {
    "tune".into()
}
fn default_optimizer() -> Box<dyn OptimizerConfig> {
    Box::new(GaConfig::default())
}
fn default_fitness() -> Box<dyn Fitness> {
    Box::new(GradedEpochs {})
}
fn default_max_epochs() -> u32 {
    50
}
fn default_seeds() -> usize {
    1
}
fn default_keep_top() -> usize {
    1
}
fn is_one(n: &usize) -> bool {
    *n == 1
}

/// `[tune]`.
#[derive(Debug, Serialize, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct TuneSection {
    /// Names the results directory (`results/<name>` by default).
    #[serde(default = "default_name")]
    pub name: String,
    /// Drives the optimizer and the evaluation seeds.
    #[serde(default)]
    pub seed: u64,
    /// The optimizer plugin (default: the GA with the paper's settings).
    #[serde(default = "default_optimizer")]
    #[schemars(schema_with = "crate::schema::optimizer")]
    pub optimizer: Box<dyn OptimizerConfig>,
    /// The fitness plugin (default `graded_epochs`: 1 / epochs to the target, and below every
    /// reaching candidate, by how close it came, one that never reaches it; the paper's is
    /// `inverse_epochs`).
    #[serde(default = "default_fitness")]
    #[schemars(schema_with = "crate::schema::fitness")]
    pub fitness: Box<dyn Fitness>,
    /// When an evaluation reached its target (default first_reach 0.85).
    #[serde(default)]
    pub stop: StopRule,
    /// Epoch cap per evaluation.
    #[serde(default = "default_max_epochs")]
    pub max_epochs: u32,
    /// The search space: a preset name or a list of parameters.
    #[serde(default)]
    pub space: SpaceSpec,
    /// How a genome decodes: `binary` (the default) or `paper` (the original code's reading,
    /// opt-in for reproducing it).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub encoding: Option<Decoding>,
    /// Seeds averaged per evaluation.
    #[serde(default = "default_seeds")]
    pub seeds_per_evaluation: usize,
    /// Sets the search evaluates first, in order, counted in its budget (Optuna's
    /// `enqueue_trial`): each a table of the searched keys, put on the space's grid (clamped
    /// to each range, rounded to its nearest value). A study's tune lists its agent's
    /// defaults here unless `start_from_defaults = false`.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub initial: Vec<gadrl_core::Hyperparams>,
    /// How many of the best candidates the tune must find exactly (≥ 1; default 1, the best
    /// only): an optimizer that prunes (random search) stops a candidate only once it can no
    /// longer enter these. A study sets it to its `reevaluate_top`. Left out of the recorded
    /// config at 1, so tunes recorded before it existed still resume.
    #[serde(default = "default_keep_top", skip_serializing_if = "is_one")]
    pub keep_top: usize,
    /// Evaluations run at once (default: one per core).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub threads: Option<usize>,
    /// Where evaluations run: `{ type = "local" }` (the default, in this process) or
    /// `{ type = "slurm", ... }` (Slurm job arrays). Not part of the tune's identity: a tune
    /// started locally may be resumed on a cluster and back.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    #[schemars(schema_with = "crate::schema::executor")]
    pub executor: Option<Box<dyn ExecutorConfig>>,
}

/// A checked tune file, ready to run.
pub struct BuiltTune {
    /// The driver.
    pub tuner: Tuner,
    /// How many evaluations run at once.
    pub threads: usize,
    /// The tune's name.
    pub name: String,
    /// The configured executor, built by [`BuiltTune::attach_executor`] once the directory
    /// exists.
    executor: Option<Box<dyn ExecutorConfig>>,
}

impl BuiltTune {
    /// Builds the configured executor over the tune directory `dir` and hands it to the
    /// tuner (no executor configured: the tuner runs evaluations in this process).
    pub fn attach_executor(
        &mut self,
        dir: &Path,
        parallel: bool,
        cancel: &gadrl_core::CancelFlag,
    ) -> Result<(), InputError> {
        let Some(config) = &self.executor else {
            return Ok(());
        };
        let program = std::env::current_exe()
            .map_err(|e| InputError(format!("cannot find the gadrl program: {e}")))?;
        let context = ExecutorContext {
            evaluator: self.tuner.evaluator(),
            parallel,
            dir: dir.to_path_buf(),
            program,
            name: self.name.clone(),
            identity: self.tuner.identity(),
            cancel: cancel.clone(),
        };
        let executor = config
            .build(&context)
            .map_err(|e| InputError(format!("`tune.executor`: {e}")))?;
        self.tuner.set_executor(executor);
        Ok(())
    }
}

impl TuneFile {
    /// Checks every field and builds the optimizer, objective and driver. Nothing is written.
    pub fn build(&self) -> Result<BuiltTune, InputError> {
        let t = &self.tune;
        check_name(&t.name).map_err(|e| e.under("tune"))?;
        ConfigError::count("tune.max_epochs", u64::from(t.max_epochs), 100_000)?;
        ConfigError::count(
            "tune.seeds_per_evaluation",
            t.seeds_per_evaluation as u64,
            1_000,
        )?;
        ConfigError::count(
            "tune.keep_top",
            t.keep_top as u64,
            gadrl_ga::MAX_EVALUATIONS,
        )?;
        if let Some(n) = t.threads {
            ConfigError::count("tune.threads", n as u64, 4_096)?;
        }
        t.stop.validate().map_err(|e| e.under("tune.stop"))?;
        t.optimizer
            .validate()
            .map_err(|e| e.under("tune.optimizer"))?;
        if let Some(executor) = &t.executor {
            executor.validate().map_err(|e| e.under("tune.executor"))?;
        }
        let (space, default_decoding) = t.space.resolve().map_err(|e| e.under("tune.space"))?;
        let encoding = BinaryEncoding::new(space.clone(), t.encoding.unwrap_or(default_decoding))
            .map_err(|e| e.under("tune"))?;
        self.objective
            .validate(&space)
            .map_err(|e| e.under("objective"))?;

        let optimizer_context = OptimizerContext {
            space: space.clone(),
            encoding: Arc::new(encoding),
            seed: t.seed,
            keep: t.keep_top,
            initial: t.initial.clone(),
        };
        let optimizer = t
            .optimizer
            .build(&optimizer_context)
            .map_err(|e| InputError(format!("invalid config: `tune.optimizer`: {e}")))?;
        let objective = self
            .objective
            .build(&ObjectiveContext {
                max_epochs: t.max_epochs,
                stop: t.stop,
                run_to_cap: t.fitness.needs_full_curve(),
            })
            .map_err(|e| e.under("objective"))?;
        let fitness: Box<dyn Fitness> = clone_plugin(&t.fitness)?;
        let mut config = serde_json::to_value(self)
            .map_err(|e| InputError(format!("config cannot be recorded: {e}")))?;
        // Where evaluations run is not what they are: a resume may change it.
        if let Some(tune) = config.get_mut("tune").and_then(|t| t.as_object_mut()) {
            tune.shift_remove("executor");
        }
        let threads = t.threads.unwrap_or_else(|| {
            std::thread::available_parallelism()
                .map(|n| n.get())
                .unwrap_or(1)
        });
        let settings = TuneSettings {
            seed: t.seed,
            seeds_per_evaluation: t.seeds_per_evaluation,
            max_epochs: t.max_epochs,
            parallel: threads > 1,
            config,
        };
        let max_candidates = t.optimizer.max_candidates(&space);
        Ok(BuiltTune {
            tuner: Tuner::new(settings, optimizer, objective, fitness, max_candidates),
            threads,
            name: t.name.clone(),
            executor: t.executor.as_ref().map(clone_plugin).transpose()?,
        })
    }
}

/// The longest name a tune, task or method may have: it names a directory (at most 255
/// bytes on common filesystems), checked before anything runs.
pub const MAX_NAME_CHARS: usize = 100;

/// A results directory's name: one plain path component (no separator, not `.` or `..`) of
/// at most [`MAX_NAME_CHARS`] characters.
pub fn check_name(name: &str) -> Result<(), ConfigError> {
    if name.chars().count() > MAX_NAME_CHARS {
        return Err(ConfigError::new(
            "name",
            format!(
                "must be at most {MAX_NAME_CHARS} characters (it names a directory), got {}",
                name.chars().count()
            ),
        ));
    }
    let plain = !name.trim().is_empty()
        && !name.contains(['/', '\\'])
        && name != "."
        && name != ".."
        && !name.chars().any(char::is_control);
    if plain {
        Ok(())
    } else {
        Err(ConfigError::new(
            "name",
            format!("must be a plain directory name (no path separators, not `.` or `..`), got {name:?}"),
        ))
    }
}

/// A copy of a plugin trait object through its serialised form (`&dyn EnvConfig` into a
/// `Box<dyn EnvConfig>` too).
pub(crate) fn clone_plugin<T, U>(value: &T) -> Result<U, InputError>
where
    T: Serialize + ?Sized,
    U: serde::de::DeserializeOwned,
{
    serde_json::to_value(value)
        .and_then(serde_json::from_value)
        .map_err(|e| InputError(format!("config cannot be copied: {e}")))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::input::parse_toml;

    const TUNE: &str = r#"
[tune]
optimizer = { type = "random_search", evaluations = 4, batch = 2 }

[objective]
type = "synthetic_epochs"
"#;

    fn with(line: &str) -> TuneFile {
        let text = TUNE.replace("[objective]", &format!("{line}\n\n[objective]"));
        parse_toml(&text, "tune.toml").unwrap()
    }

    #[test]
    fn keep_top_defaults_to_1_is_checked_and_recorded_only_when_set() {
        let file: TuneFile = parse_toml(TUNE, "tune.toml").unwrap();
        assert_eq!(file.tune.keep_top, 1);
        file.build().unwrap();
        // At 1 it is left out of the recorded config: older tunes still resume.
        let config = serde_json::to_value(&file).unwrap();
        assert!(config["tune"].get("keep_top").is_none());
        let file = with("keep_top = 3");
        assert_eq!(file.tune.keep_top, 3);
        file.build().unwrap();
        assert_eq!(serde_json::to_value(&file).unwrap()["tune"]["keep_top"], 3);
        let err = with("keep_top = 0").build().err().unwrap().to_string();
        assert!(err.contains("tune.keep_top"), "{err}");
    }

    #[test]
    fn a_study_keeps_its_reevaluated_top_k() {
        let study = |reevaluate: &str| {
            let text = format!(
                r#"
[experiment]
name = "keep"
seeds = 1
max_epochs = 4

[[task]]
env = {{ type = "point_reach" }}

[[method]]
name = "tuned"
agent = {{ type = "ddpg_her" }}
tune = {{ optimizer = {{ type = "random_search", evaluations = 4 }}, space = [{{ key = "gamma", low = 0.9, high = 0.99 }}], max_epochs = 4{reevaluate} }}
"#
            );
            let plan =
                crate::plan::StudyPlan::build(&parse_toml(&text, "keep.toml").unwrap()).unwrap();
            plan.tunes[0].file.tune.keep_top
        };
        assert_eq!(study(""), 1);
        assert_eq!(study(", reevaluate_top = 0"), 1);
        assert_eq!(study(", reevaluate_top = 3"), 3);
    }
}
