//! An experiment file checked once and turned into units: the tunes, the sweeps and the final
//! runs, with every config built. Nothing is written here.

use gadrl_core::seeds::derive_seed;
use gadrl_core::{
    check_agent_for_task, AgentConfig, ConfigError, EnvConfig, ExecutorConfig, Fitness,
    Hyperparams, InverseEpochs, MeanSuccess, StopRule, TrainObjectiveConfig, TrainerConfig,
};
use gadrl_ga::GridConfig;
use serde::Serialize;

use super::config::{ExperimentFile, ExperimentSection, MethodSection, MethodTune, SweepSection};
use super::layout::{MethodEntry, StudyManifest, SweepEntry, TaskEntry, TuneEntry, STUDY_SCHEMA};
use crate::input::InputError;
use crate::tune_file::{check_name, clone_plugin, TuneFile, TuneSection};

/// A checked task.
pub struct PlannedTask {
    /// Its name (directory, table row).
    pub name: String,
    /// The task as configured.
    pub env: Box<dyn EnvConfig>,
    /// Its stop rule.
    pub stop: StopRule,
}

/// A checked method.
pub struct PlannedMethod {
    /// Its name.
    pub name: String,
    /// Its agent with the fixed settings.
    pub agent: Box<dyn AgentConfig>,
    /// Task fields it changes.
    pub task_set: Hyperparams,
    /// How it is tuned, if it is.
    pub tune: Option<PlannedTuneSettings>,
}

/// A method's tune settings that the runner needs after planning.
pub struct PlannedTuneSettings {
    /// The task index it tunes on, if one task serves all.
    pub tune_on: Option<usize>,
    /// Candidates re-evaluated before choosing.
    pub reevaluate_top: usize,
    /// Fresh seeds per re-evaluated candidate.
    pub reevaluate_seeds: Vec<u64>,
}

/// One tune to run: a method on a task (or a sweep), as a tune file.
pub struct TuneUnit {
    /// Whose tune it is.
    pub of: TuneOf,
    /// The task's index.
    pub task: usize,
    /// The tune, as `gadrl tune` would read it.
    pub file: TuneFile,
    /// At most this many candidates it asks (for progress), if its optimizer knows.
    pub max_candidates: Option<u64>,
}

/// Whose tune a [`TuneUnit`] is.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum TuneOf {
    /// A tuned method's (its index).
    Method(usize),
    /// A sweep's (its index).
    Sweep(usize),
}

/// One final run.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct FinalUnit {
    /// The method's index.
    pub method: usize,
    /// The task's index.
    pub task: usize,
    /// The seed.
    pub seed: u64,
}

/// A checked experiment.
pub struct StudyPlan {
    /// The manifest `experiment.json` will hold.
    pub manifest: StudyManifest,
    /// The tasks.
    pub tasks: Vec<PlannedTask>,
    /// The methods.
    pub methods: Vec<PlannedMethod>,
    /// Tunes of tuned methods.
    pub tunes: Vec<TuneUnit>,
    /// Sweeps.
    pub sweeps: Vec<TuneUnit>,
    /// Final runs, method-major.
    pub finals: Vec<FinalUnit>,
    /// The final runs' trainer settings (per task: its stop rule).
    pub trainer: TrainerConfig,
}

/// Names used as directories must be plain, unique and not collide with the study's own.
fn check_names<'a>(section: &str, names: impl Iterator<Item = &'a str>) -> Result<(), InputError> {
    let mut seen = std::collections::BTreeSet::new();
    for (i, name) in names.enumerate() {
        check_name(name).map_err(|e| e.under(&format!("{section}[{i}]")))?;
        if ["report", "sweeps", "experiment.json"].contains(&name) {
            return Err(InputError(format!(
                "invalid config: `{section}[{i}].name`: `{name}` is reserved for the study's own files"
            )));
        }
        if !seen.insert(name) {
            return Err(InputError(format!(
                "invalid config: `{section}[{i}].name`: `{name}` is used twice"
            )));
        }
    }
    Ok(())
}

/// The task as a method runs it: its reward and task fields applied.
pub fn task_with(
    env: &dyn EnvConfig,
    task_set: &Hyperparams,
) -> Result<Box<dyn EnvConfig>, ConfigError> {
    let boxed: Box<dyn EnvConfig> = serde_json::to_value(env)
        .and_then(serde_json::from_value)
        .map_err(|e| ConfigError::new("task", e.to_string()))?;
    let applied = task_set
        .apply(&boxed)
        .map_err(|e| ConfigError::new("task_set", e.to_string()))?;
    applied.validate()?;
    Ok(applied)
}

/// The experiment as `experiment.json` records it: everything but where the tunes' evaluations
/// ran (not what they are; a resume may change it).
fn recorded_config(file: &ExperimentFile) -> Result<serde_json::Value, InputError> {
    let mut config = serde_json::to_value(file)
        .map_err(|e| InputError(format!("the config cannot be recorded: {e}")))?;
    if let Some(x) = config.get_mut("experiment").and_then(|x| x.as_object_mut()) {
        x.shift_remove("executor");
    }
    Ok(config)
}

/// The value at a dotted key path of a serialised config.
fn value_at(config: &serde_json::Value, key: &str) -> Option<serde_json::Value> {
    key.split('.').try_fold(config, |v, k| v.get(k)).cloned()
}

/// What planning one method gives.
struct MethodPlan {
    planned: PlannedMethod,
    entry: MethodEntry,
    tunes: Vec<TuneUnit>,
    /// Seeds its tuning uses, with what uses them (for the disjointness check).
    seeds: Vec<(u64, String)>,
}

/// What planning a method's tune gives.
struct TunePlan {
    settings: PlannedTuneSettings,
    entry: TuneEntry,
    units: Vec<TuneUnit>,
    seeds: Vec<(u64, String)>,
}

/// The task named `name`, or an error listing the experiment's tasks.
fn task_index(tasks: &[PlannedTask], name: &str, at: &str) -> Result<usize, InputError> {
    tasks.iter().position(|t| t.name == name).ok_or_else(|| {
        let known: Vec<&str> = tasks.iter().map(|t| t.name.as_str()).collect();
        InputError(format!(
            "invalid config: `{at}`: `{name}` is not a task of this experiment (its tasks: {})",
            known.join(", ")
        ))
    })
}

/// A plugin's `type` name.
fn type_of<T: Serialize + ?Sized>(plugin: &T) -> String {
    serde_json::to_value(plugin)
        .ok()
        .and_then(|v| value_at(&v, "type"))
        .and_then(|v| v.as_str().map(String::from))
        .unwrap_or_default()
}

impl StudyPlan {
    /// Checks every field of `file` and builds every unit.
    pub fn build(file: &ExperimentFile) -> Result<Self, InputError> {
        let x = &file.experiment;
        check_experiment(file)?;
        let tasks = plan_tasks(file)?;
        check_names("method", file.methods.iter().map(|m| m.name.as_str()))?;
        let mut methods = Vec::new();
        let mut entries = Vec::new();
        let mut tunes = Vec::new();
        let mut tuning_seeds = Vec::new();
        for (mi, m) in file.methods.iter().enumerate() {
            let plan = plan_method(x, mi, m, &tasks)?;
            methods.push(plan.planned);
            entries.push(plan.entry);
            tunes.extend(plan.tunes);
            tuning_seeds.extend(plan.seeds);
        }
        // Final runs are the measurement: none may reuse a seed the tuning saw.
        let final_seeds: Vec<u64> = (0..x.seeds as u64).collect();
        for (seed, what) in &tuning_seeds {
            if final_seeds.contains(seed) {
                return Err(InputError(format!(
                    "invalid config: final seed {seed} is also {what}; change `experiment.tune_seed`"
                )));
            }
        }
        check_names("sweep", file.sweeps.iter().map(|s| s.name.as_str()))?;
        let mut sweeps = Vec::new();
        let mut sweep_entries = Vec::new();
        for (si, s) in file.sweeps.iter().enumerate() {
            let (unit, entry) = plan_sweep(x, si, s, &tasks)?;
            sweeps.push(unit);
            sweep_entries.push(entry);
        }
        let finals = (0..methods.len())
            .flat_map(|method| {
                let seeds = final_seeds.clone();
                (0..tasks.len()).flat_map(move |task| {
                    seeds
                        .clone()
                        .into_iter()
                        .map(move |seed| FinalUnit { method, task, seed })
                })
            })
            .collect();
        let manifest = StudyManifest {
            schema: STUDY_SCHEMA,
            gadrl_version: gadrl_core::VERSION.into(),
            name: x.name.clone(),
            config: recorded_config(file)?,
            max_epochs: x.max_epochs,
            final_seeds,
            tasks: tasks
                .iter()
                .map(|t| TaskEntry {
                    name: t.name.clone(),
                    task_type: type_of(&t.env),
                    stop: t.stop,
                })
                .collect(),
            methods: entries,
            sweeps: sweep_entries,
        };
        Ok(Self {
            manifest,
            tasks,
            methods,
            tunes,
            sweeps,
            finals,
            trainer: TrainerConfig {
                n_test_episodes: x.n_test_episodes,
                max_epochs: x.max_epochs,
                stop: x.stop,
                run_to_cap: true,
            },
        })
    }
}

/// The `[experiment]` table's own fields, and that there is something to compare.
fn check_experiment(file: &ExperimentFile) -> Result<(), InputError> {
    let x = &file.experiment;
    check_name(&x.name).map_err(|e| e.under("experiment"))?;
    ConfigError::count("experiment.seeds", x.seeds as u64, 10_000)?;
    ConfigError::count("experiment.max_epochs", u64::from(x.max_epochs), 100_000)?;
    ConfigError::count(
        "experiment.n_test_episodes",
        x.n_test_episodes as u64,
        100_000,
    )?;
    x.stop.validate().map_err(|e| e.under("experiment.stop"))?;
    if file.tasks.is_empty() || file.methods.is_empty() {
        return Err(InputError(
            "invalid config: an experiment needs at least one [[task]] and one [[method]]".into(),
        ));
    }
    Ok(())
}

/// Every `[[task]]`, checked, with its name and stop rule resolved.
fn plan_tasks(file: &ExperimentFile) -> Result<Vec<PlannedTask>, InputError> {
    let mut tasks = Vec::new();
    for (i, t) in file.tasks.iter().enumerate() {
        let at = format!("task[{i}]");
        t.env
            .validate()
            .map_err(|e| e.under(&format!("{at}.env")))?;
        let stop = t.stop.unwrap_or(file.experiment.stop);
        stop.validate()
            .map_err(|e| e.under(&format!("{at}.stop")))?;
        tasks.push(PlannedTask {
            name: t.name.clone().unwrap_or_else(|| type_of(&t.env)),
            env: clone_plugin(&t.env)?,
            stop,
        });
    }
    check_names("task", tasks.iter().map(|t| t.name.as_str()))?;
    Ok(tasks)
}

/// One `[[method]]`: its agent checked on every task (as the method changes the task), and
/// its tunes.
fn plan_method(
    x: &ExperimentSection,
    mi: usize,
    m: &MethodSection,
    tasks: &[PlannedTask],
) -> Result<MethodPlan, InputError> {
    let at = format!("method[{mi}]");
    m.agent
        .validate()
        .map_err(|e| e.under(&format!("{at}.agent")))?;
    let mut task_set = m.task_set.clone();
    if let Some(reward) = &m.reward {
        task_set.insert("reward", reward.clone());
    }
    for (ti, t) in tasks.iter().enumerate() {
        let task = task_with(t.env.as_ref(), &task_set)
            .map_err(|e| e.under(&format!("{at} on task[{ti}] ({})", t.name)))?;
        check_agent_for_task(task.as_ref(), m.agent.as_ref())
            .map_err(|e| e.under(&format!("{at} on task[{ti}] ({})", t.name)))?;
    }
    let agent_json = serde_json::to_value(&m.agent)
        .map_err(|e| InputError(format!("`{at}.agent` cannot be recorded: {e}")))?;
    let tune = match &m.tune {
        Some(tune) => Some(plan_tune(x, mi, m, tune, &task_set, tasks)?),
        None => None,
    };
    // The agent's own values of the searched keys: the "defaults" column of the report.
    let mut defaults = Hyperparams::new();
    for key in tune.iter().flat_map(|t| &t.entry.keys) {
        if let Some(v) = value_at(&agent_json, key) {
            defaults.insert(key.clone(), v);
        }
    }
    let (settings, entry, units, seeds) = match tune {
        Some(t) => (Some(t.settings), Some(t.entry), t.units, t.seeds),
        None => (None, None, Vec::new(), Vec::new()),
    };
    Ok(MethodPlan {
        entry: MethodEntry {
            name: m.name.clone(),
            agent_type: type_of(&m.agent),
            workers: m.agent.workers(),
            defaults,
            tune: entry,
        },
        planned: PlannedMethod {
            name: m.name.clone(),
            agent: clone_plugin(&m.agent)?,
            task_set,
            tune: settings,
        },
        tunes: units,
        seeds,
    })
}

/// A method's `tune`: one tune file per task it tunes on (each built, so checked), and the
/// seeds they and the re-evaluations use.
fn plan_tune(
    x: &ExperimentSection,
    mi: usize,
    m: &MethodSection,
    tune: &MethodTune,
    task_set: &Hyperparams,
    tasks: &[PlannedTask],
) -> Result<TunePlan, InputError> {
    let at = format!("method[{mi}].tune");
    let tune_on = match &tune.tune_on {
        Some(name) => Some(task_index(tasks, name, &format!("{at}.tune_on"))?),
        None => None,
    };
    ConfigError::count(
        &format!("{at}.reevaluate_seeds"),
        tune.reevaluate_seeds as u64,
        1_000,
    )?;
    let targets: Vec<usize> = match tune_on {
        Some(t) => vec![t],
        None => (0..tasks.len()).collect(),
    };
    let mut keys = Vec::new();
    let mut units = Vec::new();
    let mut seeds = Vec::new();
    for ti in targets {
        let file = tune_unit(x, tune, m, task_set, &tasks[ti])
            .map_err(|e| InputError(format!("{e} (in `{at}` on task {})", tasks[ti].name)))?;
        let built = file.build()?;
        for s in built.tuner.evaluation_seeds() {
            seeds.push((s, format!("a tuning seed of {}", m.name)));
        }
        let (space, _) = file.tune.space.resolve().map_err(|e| e.under(&at))?;
        keys = space.params.iter().map(|p| p.key.clone()).collect();
        units.push(TuneUnit {
            of: TuneOf::Method(mi),
            task: ti,
            max_candidates: built.tuner.max_candidates(),
            file,
        });
    }
    let reevaluate_seeds: Vec<u64> = (0..tune.reevaluate_seeds as u64)
        .map(|i| derive_seed(x.tune_seed, "reevaluation", i) >> 1)
        .collect();
    if tune.reevaluate_top > 0 {
        for &s in &reevaluate_seeds {
            seeds.push((s, format!("a re-evaluation seed of {}", m.name)));
        }
    }
    Ok(TunePlan {
        entry: TuneEntry {
            optimizer: type_of(&tune.optimizer),
            tune_on: tune_on.map(|t| tasks[t].name.clone()),
            max_epochs: tune.max_epochs,
            reevaluate_top: tune.reevaluate_top,
            keys,
        },
        settings: PlannedTuneSettings {
            tune_on,
            reevaluate_top: tune.reevaluate_top,
            reevaluate_seeds,
        },
        units,
        seeds,
    })
}

/// One `[[sweep]]`: a grid over one parameter, every value to the cap (mean success).
fn plan_sweep(
    x: &ExperimentSection,
    si: usize,
    s: &SweepSection,
    tasks: &[PlannedTask],
) -> Result<(TuneUnit, SweepEntry), InputError> {
    let at = format!("sweep[{si}]");
    let ti = task_index(tasks, &s.task, &format!("{at}.task"))?;
    let (space, _) = s
        .space
        .resolve()
        .map_err(|e| e.under(&format!("{at}.space")))?;
    if space.params.len() != 1 {
        return Err(InputError(format!(
            "invalid config: `{at}.space`: a sweep varies one parameter, this space has {}",
            space.params.len()
        )));
    }
    let file = TuneFile {
        tune: TuneSection {
            name: s.name.clone(),
            seed: x.tune_seed,
            optimizer: Box::new(GridConfig { points: s.points }),
            fitness: Box::new(MeanSuccess {}),
            stop: tasks[ti].stop,
            max_epochs: s.max_epochs.unwrap_or(x.max_epochs),
            space: clone_plugin(&s.space)?,
            encoding: None,
            seeds_per_evaluation: 1,
            threads: None,
            executor: executor_of(x)?,
        },
        objective: Box::new(TrainObjectiveConfig {
            task: clone_plugin(&tasks[ti].env)?,
            agent: clone_plugin(&s.agent)?,
            n_test_episodes: x.n_test_episodes,
        }),
    };
    let built = file
        .build()
        .map_err(|e| InputError(format!("{e} (in `{at}`)")))?;
    let entry = SweepEntry {
        name: s.name.clone(),
        task: tasks[ti].name.clone(),
        key: space.params[0].key.clone(),
    };
    let unit = TuneUnit {
        of: TuneOf::Sweep(si),
        task: ti,
        max_candidates: built.tuner.max_candidates(),
        file,
    };
    Ok((unit, entry))
}

/// The experiment's executor, for each of its tunes.
fn executor_of(x: &ExperimentSection) -> Result<Option<Box<dyn ExecutorConfig>>, InputError> {
    x.executor.as_ref().map(clone_plugin).transpose()
}

/// The tune file of `method` on `task`.
fn tune_unit(
    x: &ExperimentSection,
    tune: &MethodTune,
    method: &MethodSection,
    task_set: &Hyperparams,
    task: &PlannedTask,
) -> Result<TuneFile, InputError> {
    let fitness: Box<dyn Fitness> = match &tune.fitness {
        Some(f) => clone_plugin(f)?,
        None => Box::new(InverseEpochs {}),
    };
    Ok(TuneFile {
        tune: TuneSection {
            name: "tune".into(),
            seed: x.tune_seed,
            optimizer: clone_plugin(&tune.optimizer)?,
            fitness,
            stop: task.stop,
            max_epochs: tune.max_epochs,
            space: clone_plugin(&tune.space)?,
            encoding: tune.encoding,
            seeds_per_evaluation: tune.seeds_per_evaluation,
            threads: None,
            executor: executor_of(x)?,
        },
        objective: Box::new(TrainObjectiveConfig {
            task: task_with(task.env.as_ref(), task_set).map_err(InputError::from)?,
            agent: clone_plugin(&method.agent)?,
            n_test_episodes: x.n_test_episodes,
        }),
    })
}
