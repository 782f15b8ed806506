//! An experiment file checked once and turned into units: the tunes, the sweeps and the final
//! runs, with every config built. Nothing is written here.

use gadrl_core::seeds::derive_seed;
use gadrl_core::{
    check_agent_for_task, AgentConfig, ConfigError, EnvConfig, ExecutorConfig, Fitness,
    GradedEpochs, HyperparamError, Hyperparams, MeanSuccess, SearchSpace, StopRule,
    TrainObjectiveConfig, TrainerConfig,
};
use gadrl_ga::GridConfig;
use serde::Serialize;

use crate::config::{ExperimentFile, ExperimentSection, MethodSection, MethodTune, SweepSection};
use crate::input::InputError;
use crate::layout::{
    FinalCap, MethodEntry, StudyManifest, SweepEntry, TaskEntry, TuneEntry, STUDY_SCHEMA,
};
pub use crate::layout::{FinalUnit, TuneOf};
use crate::tune_file::{check_name, clone_plugin, BuiltTune, TuneFile, TuneSection};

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
    /// Its agent on each task, in task order: `agent` with the task's `agent_on` settings
    /// applied (the agent of its final runs there, and the base of its tune there).
    pub agents: Vec<Box<dyn AgentConfig>>,
    /// Task fields it changes.
    pub task_set: Hyperparams,
    /// How it is tuned, if it is.
    pub tune: Option<PlannedTuneSettings>,
}

/// A method's tune settings that the runner needs after planning (which tune each task's
/// final runs use: [`StudyManifest::tune_task`]).
pub struct PlannedTuneSettings {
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
        // Compared without case: on a case-insensitive filesystem (macOS, Windows) `DDPG`
        // and `ddpg` are one directory.
        let folded = name.to_lowercase();
        if ["report", "sweeps", "experiment.json", "sessions.jsonl"].contains(&folded.as_str()) {
            return Err(InputError(format!(
                "invalid config: `{section}[{i}].name`: `{name}` is reserved for the study's own files"
            )));
        }
        if !seen.insert(folded) {
            return Err(InputError(format!(
                "invalid config: `{section}[{i}].name`: `{name}` is used twice (names are \
                 compared without case: they name directories)"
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

/// `config`'s values at the key paths `keys` (those it has).
fn values_at<'a>(
    config: &serde_json::Value,
    keys: impl Iterator<Item = &'a String>,
) -> Hyperparams {
    let mut values = Hyperparams::new();
    for key in keys {
        if let Some(v) = value_at(config, key) {
            values.insert(key.clone(), v);
        }
    }
    values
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
/// A plugin's `type` (the registered name), from its serialised form.
pub(crate) fn type_of<T: Serialize + ?Sized>(plugin: &T) -> String {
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
        let final_seeds: Vec<u64> = (0..x.seeds as u64).collect();
        check_final_seeds(&final_seeds, &tuning_seeds)?;
        check_names("sweep", file.sweeps.iter().map(|s| s.name.as_str()))?;
        let mut sweeps = Vec::new();
        let mut sweep_entries = Vec::new();
        for (si, s) in file.sweeps.iter().enumerate() {
            let (unit, entry) = plan_sweep(x, si, s, &tasks)?;
            sweeps.push(unit);
            sweep_entries.push(entry);
        }
        let finals = final_units(&entries, &tasks, &final_seeds);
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
                run_to_cap: !x.stop_at_target,
            },
        })
    }
}

/// Final runs are the measurement: none may reuse a seed the tuning saw.
fn check_final_seeds(
    final_seeds: &[u64],
    tuning_seeds: &[(u64, String)],
) -> Result<(), InputError> {
    for (seed, what) in tuning_seeds {
        if final_seeds.contains(seed) {
            return Err(InputError(format!(
                "invalid config: final seed {seed} is also {what}; change `experiment.tune_seed`"
            )));
        }
    }
    Ok(())
}

/// The final runs, method-major: each method on each task it runs on with each final seed.
fn final_units(
    methods: &[MethodEntry],
    tasks: &[PlannedTask],
    final_seeds: &[u64],
) -> Vec<FinalUnit> {
    let mut units = Vec::new();
    for (method, m) in methods.iter().enumerate() {
        for (task, t) in tasks.iter().enumerate() {
            if !m.runs_on(&t.name) {
                continue;
            }
            for &seed in final_seeds {
                units.push(FinalUnit { method, task, seed });
            }
        }
    }
    units
}

/// The `[experiment]` table's own fields, and that there is something to compare.
fn check_experiment(file: &ExperimentFile) -> Result<(), InputError> {
    let x = &file.experiment;
    check_name(&x.name).map_err(|e| e.under("experiment"))?;
    ConfigError::count("experiment.seeds", x.seeds as u64, 10_000)?;
    ConfigError::count("experiment.max_epochs", u64::from(x.max_epochs), 100_000)?;
    gadrl_core::TrainerConfig::check_test_episodes(
        "experiment.n_test_episodes",
        x.n_test_episodes,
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
    check_method_tasks(&at, m, tasks)?;
    if let Some(row) = &m.paper_row {
        check_paper_row(&format!("{at}.paper_row"), row)?;
    }
    let mut task_set = m.task_set.clone();
    if let Some(reward) = &m.reward {
        task_set.insert("reward", reward.clone());
    }
    let agents = plan_agents(mi, m, tasks)?;
    check_agents(&at, m, &task_set, tasks, &agents)?;
    let agent_json = serde_json::to_value(&m.agent)
        .map_err(|e| InputError(format!("`{at}.agent` cannot be recorded: {e}")))?;
    let tune = match &m.tune {
        Some(tune) => Some(plan_tune(x, mi, m, tune, &task_set, tasks, &agents)?),
        None => None,
    };
    // The agent's own values of the searched keys: the "defaults" column of the report.
    let defaults = values_at(&agent_json, tune.iter().flat_map(|t| &t.entry.keys));
    let final_caps = plan_caps(x, mi, m, &task_set, tasks)?;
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
            final_caps,
            paper_row: m.paper_row.clone(),
            agent_on: m.agent_on.clone(),
            tasks: m.tasks.clone(),
        },
        planned: PlannedMethod {
            name: m.name.clone(),
            agent: clone_plugin(&m.agent)?,
            agents,
            task_set,
            tune: settings,
        },
        tunes: units,
        seeds,
    })
}

/// A method's `tasks`: each a task of the experiment, none twice, and every task its tune
/// names (`tune_on`, `tune_separately`) among them.
fn check_method_tasks(
    at: &str,
    m: &MethodSection,
    tasks: &[PlannedTask],
) -> Result<(), InputError> {
    for (i, name) in m.tasks.iter().enumerate() {
        task_index(tasks, name, &format!("{at}.tasks[{i}]"))?;
        if m.tasks[..i].contains(name) {
            return Err(InputError(format!(
                "invalid config: `{at}.tasks[{i}]`: `{name}` is listed twice"
            )));
        }
    }
    if m.tasks.is_empty() {
        return Ok(());
    }
    // Settings for a task the method never runs on are a mistake, not a no-op.
    if let Some(name) = m.agent_on.keys().find(|n| !m.tasks.contains(n)) {
        return Err(InputError(format!(
            "invalid config: `{at}.agent_on`: `{name}` is not one of the method's `tasks` ({})",
            m.tasks.join(", ")
        )));
    }
    if let Some(tune) = &m.tune {
        let named = tune
            .tune_on
            .iter()
            .map(|n| ("tune_on", n))
            .chain(tune.tune_separately.iter().map(|n| ("tune_separately", n)));
        for (field, name) in named {
            if !m.tasks.contains(name) {
                return Err(InputError(format!(
                    "invalid config: `{at}.tune.{field}`: `{name}` is not one of the method's \
                     `tasks` ({})",
                    m.tasks.join(", ")
                )));
            }
        }
    }
    Ok(())
}

/// A method's (`at`) agent on each task fits the task as the method changes it.
fn check_agents(
    at: &str,
    m: &MethodSection,
    task_set: &Hyperparams,
    tasks: &[PlannedTask],
    agents: &[Box<dyn AgentConfig>],
) -> Result<(), InputError> {
    for (ti, t) in tasks.iter().enumerate() {
        // A task it does not run on needs nothing of its agent.
        if !m.tasks.is_empty() && !m.tasks.contains(&t.name) {
            continue;
        }
        let on = format!("{at} on task[{ti}] ({})", t.name);
        let task = task_with(t.env.as_ref(), task_set).map_err(|e| e.under(&on))?;
        if m.agent_on.contains_key(&t.name) {
            // Its own agent there, named by its settings' key.
            let key = format!("{at}.agent_on.\"{}\"", t.name);
            let env = task
                .build(0)
                .map_err(|e| ConfigError::new(&on, e.to_string()))?;
            agents[ti]
                .validate_for(env.spec())
                .map_err(|e| e.under(&key))?;
        } else {
            check_agent_for_task(task.as_ref(), agents[ti].as_ref()).map_err(|e| e.under(&on))?;
        }
    }
    Ok(())
}

/// The labels of the paper's methods (the rows of its Tables 5–8): what `paper_row` may name.
fn paper_rows() -> Result<Vec<String>, InputError> {
    let paper = crate::paper::sehgal2022()
        .map_err(|e| InputError(format!("the paper's data cannot be read: {e}")))?;
    Ok(crate::paper::PaperMethod::ALL
        .into_iter()
        .map(|m| paper.method(m).label.clone())
        .collect())
}

/// `paper_row` must name one of the paper's rows.
fn check_paper_row(key: &str, row: &str) -> Result<(), InputError> {
    let rows = paper_rows()?;
    if rows.iter().any(|r| r == row) {
        return Ok(());
    }
    Err(ConfigError::new(
        key,
        format!(
            "`{row}` is not a row of the paper's tables (its rows: {})",
            rows.join(", ")
        ),
    )
    .into())
}

/// A method's agent on each task: its `agent` with the task's `agent_on` settings applied,
/// each checked (task name, keys, values).
fn plan_agents(
    mi: usize,
    m: &MethodSection,
    tasks: &[PlannedTask],
) -> Result<Vec<Box<dyn AgentConfig>>, InputError> {
    let mut agents = tasks
        .iter()
        .map(|_| clone_plugin(&m.agent))
        .collect::<Result<Vec<_>, _>>()?;
    for (name, settings) in &m.agent_on {
        let at = format!("method[{mi}].agent_on.\"{name}\"");
        let ti = task_index(tasks, name, &at)?;
        // The manifest records one `workers` per method: its budgets' epochs and the
        // report's per-worker units are counted by it.
        if settings.get("workers").is_some() {
            return Err(ConfigError::new(
                format!("{at}.workers"),
                "is the method's on every task; set it in its `agent`",
            )
            .into());
        }
        let agent = settings
            .apply(&m.agent)
            .map_err(|e| setting_error(&at, settings, e))?;
        agent.validate().map_err(|e| e.under(&at))?;
        agents[ti] = agent;
    }
    Ok(agents)
}

/// A key path that cannot be set, named under `at`.
fn setting_error(at: &str, settings: &Hyperparams, e: HyperparamError) -> InputError {
    match e {
        HyperparamError::UnknownKey { key, known } => ConfigError::new(
            format!("{at}.{key}"),
            format!("unknown key (known here: {known})"),
        ),
        HyperparamError::Invalid { key, message } if settings.get(&key).is_some() => {
            ConfigError::new(format!("{at}.{key}"), message)
        }
        HyperparamError::Invalid { key, message } => {
            ConfigError::new(at, format!("`{key}`: {message}"))
        }
    }
    .into()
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
    agents: &[Box<dyn AgentConfig>],
) -> Result<TunePlan, InputError> {
    let at = format!("method[{mi}].tune");
    let mut entry = tune_entry(&at, tune, tasks)?;
    // The tasks it tunes on, as the manifest says (`StudyManifest::tuned_tasks`); every tune
    // has the experiment's `tune_seed`, so the methods tuned on a task share its seeds.
    let runs_on = |t: usize| m.tasks.is_empty() || m.tasks.contains(&tasks[t].name);
    let targets = (0..tasks.len()).filter(|&t| entry.tunes_on(&tasks[t].name) && runs_on(t));
    let mut keys = Vec::new();
    let mut units = Vec::new();
    let mut seeds = Vec::new();
    // The method's own parts first, so that an error names them where the user wrote them
    // (`method[1].tune.optimizer.population`), not inside the tune file built from them.
    tune.optimizer
        .validate()
        .map_err(|e| e.under(&format!("{at}.optimizer")))?;
    let (method_space, _) = tune
        .space
        .resolve()
        .map_err(|e| e.under(&format!("{at}.space")))?;
    for ti in targets {
        let task = &tasks[ti];
        let (file, built) = build_tune_on(
            x,
            &at,
            tune,
            agents[ti].as_ref(),
            task_set,
            task,
            &method_space,
        )?;
        for s in built.tuner.evaluation_seeds() {
            seeds.push((s, format!("a tuning seed of {}", m.name)));
        }
        let (space, _) = file.tune.space.resolve().map_err(|e| e.under(&at))?;
        keys = space.params.iter().map(|p| p.key.clone()).collect();
        let max_candidates = built.tuner.max_candidates();
        check_reevaluate_top(&at, m, tune, max_candidates)?;
        units.push(TuneUnit {
            of: TuneOf::Method(mi),
            task: ti,
            max_candidates,
            file,
        });
    }
    let reevaluate_seeds = reevaluation_seeds(x, tune);
    if tune.reevaluate_top > 0 {
        for &s in &reevaluate_seeds {
            seeds.push((s, format!("a re-evaluation seed of {}", m.name)));
        }
    }
    entry.keys = keys;
    Ok(TunePlan {
        entry,
        settings: PlannedTuneSettings {
            reevaluate_top: tune.reevaluate_top,
            reevaluate_seeds,
        },
        units,
        seeds,
    })
}

/// The manifest's entry of a method's tune (`at`), its searched keys left empty; its
/// `tune_on`, `tune_separately` and `reevaluate_seeds` checked.
fn tune_entry(at: &str, tune: &MethodTune, tasks: &[PlannedTask]) -> Result<TuneEntry, InputError> {
    let tune_on = match &tune.tune_on {
        Some(name) => Some(task_index(tasks, name, &format!("{at}.tune_on"))?),
        None => None,
    };
    let separately = plan_separately(at, tune, tune_on, tasks)?;
    ConfigError::count(
        &format!("{at}.reevaluate_seeds"),
        tune.reevaluate_seeds as u64,
        1_000,
    )?;
    Ok(TuneEntry {
        optimizer: type_of(&tune.optimizer),
        tune_on: tune_on.map(|t| tasks[t].name.clone()),
        separately,
        max_epochs: tune.max_epochs,
        reevaluate_top: tune.reevaluate_top,
        keys: Vec::new(),
    })
}

/// A method's tune (`at`) on `task` as a tune file, checked against the method's own space
/// and built; an error names the method's `tune` and the task.
fn build_tune_on(
    x: &ExperimentSection,
    at: &str,
    tune: &MethodTune,
    agent: &dyn AgentConfig,
    task_set: &Hyperparams,
    task: &PlannedTask,
    method_space: &SearchSpace,
) -> Result<(TuneFile, BuiltTune), InputError> {
    let on = |e: InputError| InputError(format!("{e} (in `{at}` on task {})", task.name));
    let file = tune_unit(x, tune, agent, task_set, task).map_err(on)?;
    file.objective
        .validate(method_space)
        .map_err(|e| e.under(at))?;
    let built = file.build().map_err(on)?;
    Ok((file, built))
}

/// `reevaluate_top` may not exceed the candidates the tune asks (`max`, where its optimizer
/// says).
fn check_reevaluate_top(
    at: &str,
    m: &MethodSection,
    tune: &MethodTune,
    max: Option<u64>,
) -> Result<(), InputError> {
    match max {
        Some(max) if tune.reevaluate_top as u64 > max => Err(ConfigError::new(
            format!("{at}.reevaluate_top"),
            format!(
                "must be at most the {max} candidates the tune asks, got {} (method {:?})",
                tune.reevaluate_top, m.name
            ),
        )
        .into()),
        _ => Ok(()),
    }
}

/// The fresh seeds a method's re-evaluations train on, from the experiment's `tune_seed`.
fn reevaluation_seeds(x: &ExperimentSection, tune: &MethodTune) -> Vec<u64> {
    (0..tune.reevaluate_seeds as u64)
        .map(|i| derive_seed(x.tune_seed, "reevaluation", i) >> 1)
        .collect()
}

/// `tune_separately`: tasks other than the `tune_on` one, each once, only with `tune_on`;
/// their names in the order given.
fn plan_separately(
    at: &str,
    tune: &MethodTune,
    tune_on: Option<usize>,
    tasks: &[PlannedTask],
) -> Result<Vec<String>, InputError> {
    let key = format!("{at}.tune_separately");
    if tune.tune_separately.is_empty() {
        return Ok(Vec::new());
    }
    let Some(on) = tune_on else {
        return Err(ConfigError::new(
            &key,
            "needs `tune_on`: without it every task is tuned on itself already",
        )
        .into());
    };
    let mut seen = Vec::new();
    for (k, name) in tune.tune_separately.iter().enumerate() {
        let ti = task_index(tasks, name, &format!("{key}[{k}]"))?;
        if ti == on {
            return Err(ConfigError::new(
                format!("{key}[{k}]"),
                format!("`{name}` is the `tune_on` task, tuned on itself already"),
            )
            .into());
        }
        if seen.contains(&ti) {
            return Err(ConfigError::new(
                format!("{key}[{k}]"),
                format!("`{name}` is listed twice"),
            )
            .into());
        }
        seen.push(ti);
    }
    Ok(tune.tune_separately.clone())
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
    s.agent
        .validate()
        .map_err(|e| e.under(&format!("{at}.agent")))?;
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
            initial: Vec::new(),
            keep_top: 1,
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

/// The tune file of a method (its `tune`, its `agent` on `task`) on `task`.
fn tune_unit(
    x: &ExperimentSection,
    tune: &MethodTune,
    agent: &dyn AgentConfig,
    task_set: &Hyperparams,
    task: &PlannedTask,
) -> Result<TuneFile, InputError> {
    let fitness: Box<dyn Fitness> = match &tune.fitness {
        Some(f) => clone_plugin(f)?,
        None => Box::new(GradedEpochs {}),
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
            initial: initial_sets(tune, agent)?,
            // The choice takes the tune's best, or re-runs its top `reevaluate_top`: those
            // must be exact, so pruning keeps them.
            keep_top: tune.reevaluate_top.max(1),
            threads: None,
            executor: executor_of(x)?,
        },
        objective: Box::new(TrainObjectiveConfig {
            task: task_with(task.env.as_ref(), task_set).map_err(InputError::from)?,
            agent: serde_json::to_value(agent)
                .and_then(serde_json::from_value)
                .map_err(|e| InputError(format!("config cannot be copied: {e}")))?,
            n_test_episodes: x.n_test_episodes,
        }),
    })
}

/// The sets a method's tune starts from: the agent's values of the searched keys (unless
/// `start_from_defaults = false`), then `start_from`.
fn initial_sets(
    tune: &MethodTune,
    agent: &dyn AgentConfig,
) -> Result<Vec<Hyperparams>, InputError> {
    let mut sets = Vec::new();
    if tune.start_from_defaults {
        let (space, _) = tune.space.resolve().map_err(|e| e.under("tune.space"))?;
        let agent_json = serde_json::to_value(agent)
            .map_err(|e| InputError(format!("the agent cannot be recorded: {e}")))?;
        sets.push(values_at(&agent_json, space.params.iter().map(|p| &p.key)));
    }
    sets.extend(tune.start_from.iter().cloned());
    Ok(sets)
}

/// The largest env-step budget a method may set (the paper's largest is 1,000,000).
const MAX_ENV_STEPS: u64 = 10_000_000_000;
/// The largest epoch cap a budget may come to (as `experiment.max_epochs`).
const MAX_BUDGET_EPOCHS: u64 = 100_000;

/// The cap of a method's final runs on each task: the experiment's `max_epochs`, or with an
/// env-step budget (`max_env_steps`, or the task's entry in `max_env_steps_per_task`)
/// `ceil(budget / steps_per_epoch)` epochs, where an epoch is the task's epoch episodes × its
/// episode length × the agent's workers in env steps. That is exactly the trainer's epoch
/// for PPO and A2C (whenever `n_envs` divides it; otherwise each epoch rounds up to whole
/// steps of every env) and for DDPG's `steps` schedule; the `cycles` schedule runs whole
/// cycles, so with `n_cycles` set, or episodes per cycle not dividing the epoch's, it differs.
fn plan_caps(
    x: &ExperimentSection,
    mi: usize,
    m: &MethodSection,
    task_set: &Hyperparams,
    tasks: &[PlannedTask],
) -> Result<Vec<FinalCap>, InputError> {
    let at = format!("method[{mi}]");
    let mut budgets: Vec<Option<(u64, String)>> = vec![None; tasks.len()];
    if let Some(budget) = m.max_env_steps {
        let key = format!("{at}.max_env_steps");
        ConfigError::count(&key, budget, MAX_ENV_STEPS)?;
        budgets.fill(Some((budget, key)));
    }
    for (name, &budget) in &m.max_env_steps_per_task {
        let key = format!("{at}.max_env_steps_per_task.\"{name}\"");
        let ti = task_index(tasks, name, &key)?;
        ConfigError::count(&key, budget, MAX_ENV_STEPS)?;
        budgets[ti] = Some((budget, key));
    }
    let mut caps = Vec::new();
    for (t, budget) in tasks.iter().zip(budgets) {
        let Some((budget, key)) = budget else {
            caps.push(FinalCap {
                max_epochs: x.max_epochs,
                max_env_steps: None,
                steps_per_epoch: None,
            });
            continue;
        };
        let env = task_with(t.env.as_ref(), task_set)
            .and_then(|task| {
                task.build(0)
                    .map_err(|e| ConfigError::new("task", e.to_string()))
            })
            .map_err(|e| e.under(&format!("{at} on task {}", t.name)))?;
        let spec = env.spec();
        let steps =
            (spec.epoch_episodes * spec.max_episode_steps * m.agent.workers().max(1)) as u64;
        if steps == 0 {
            return Err(ConfigError::new(
                &key,
                format!("task {} has epochs of no env steps", t.name),
            )
            .into());
        }
        let epochs = budget.div_ceil(steps);
        if epochs > MAX_BUDGET_EPOCHS {
            return Err(ConfigError::new(
                &key,
                format!(
                    "{budget} env steps are {epochs} epochs of {steps} steps on {}; at most \
                     {MAX_BUDGET_EPOCHS} epochs",
                    t.name
                ),
            )
            .into());
        }
        caps.push(FinalCap {
            max_epochs: epochs as u32,
            max_env_steps: Some(budget),
            steps_per_epoch: Some(steps),
        });
    }
    Ok(caps)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::input::parse_toml;

    const STUDY: &str = r#"
[experiment]
name = "caps"
seeds = 1
max_epochs = 7

[[task]]
env = { type = "point_reach" }

[[task]]
env = { type = "aubo_reach_random" }

[[method]]
name = "tuned"
agent = { type = "ddpg_her", workers = 2 }
tune = { optimizer = { type = "random_search", evaluations = 2 }, space = [{ key = "gamma", low = 0.9, high = 0.99 }], max_epochs = 4, tune_on = "point_reach" }
max_env_steps = 2_500

[[method]]
name = "one task"
agent = { type = "a2c" }
max_env_steps_per_task = { aubo_reach_random = 4_000 }
"#;

    #[test]
    fn a_budget_caps_the_final_runs_in_whole_epochs_and_leaves_the_tune_alone() {
        let plan = StudyPlan::build(&parse_toml(STUDY, "caps.toml").unwrap()).unwrap();
        let m = &plan.manifest;
        let cap = |method: usize, task: usize| {
            let c = &m.methods[method].final_caps[task];
            (c.max_epochs, c.max_env_steps, c.steps_per_epoch)
        };
        // Two workers: 20 × 50 × 2 = 2,000 steps an epoch on point_reach, 20 × 200 × 2 on
        // aubo_reach_random; 2,500 steps round up to whole epochs.
        assert_eq!(cap(0, 0), (2, Some(2_500), Some(2_000)));
        assert_eq!(cap(0, 1), (1, Some(2_500), Some(8_000)));
        assert_eq!(cap(1, 0), (7, None, None), "no budget here: max_epochs");
        assert_eq!(cap(1, 1), (1, Some(4_000), Some(4_000)));
        assert_eq!(m.final_max_epochs(0, 0), 2);
        assert_eq!(m.final_max_epochs(1, 0), 7);
        assert_eq!(
            plan.tunes[0].file.tune.max_epochs, 4,
            "the tune keeps its cap"
        );
        assert_eq!(m.methods[0].tune.as_ref().unwrap().max_epochs, 4);
        assert_eq!(
            plan.trainer.n_test_episodes, 20,
            "OpenAI baselines' 10 rollouts of 2 episodes per worker"
        );
    }

    #[test]
    fn a_task_tuned_separately_is_tuned_on_its_own_agent_there() {
        let text = STUDY.replace(
            "tune_on = \"point_reach\" }",
            "tune_on = \"point_reach\", tune_separately = [\"aubo_reach_random\"] }\n\
                 agent_on = { aubo_reach_random = { polyak = 0.9 } }",
        );
        assert_ne!(text, STUDY);
        let plan = StudyPlan::build(&parse_toml(&text, "caps.toml").unwrap()).unwrap();
        let units: Vec<(TuneOf, usize)> = plan.tunes.iter().map(|u| (u.of, u.task)).collect();
        assert_eq!(units, [(TuneOf::Method(0), 0), (TuneOf::Method(0), 1)]);
        let agent = |unit: usize| {
            let objective = serde_json::to_value(&plan.tunes[unit].file.objective).unwrap();
            objective["agent"]["polyak"].as_f64()
        };
        assert_eq!(agent(0), Some(0.95));
        assert_eq!(agent(1), Some(0.9));
        let polyak = |task: usize| {
            serde_json::to_value(&plan.methods[0].agents[task]).unwrap()["polyak"].as_f64()
        };
        assert_eq!((polyak(0), polyak(1)), (Some(0.95), Some(0.9)));
        assert_eq!(plan.manifest.tune_task(0, 1), Some(1));
        assert_eq!(plan.manifest.tune_task(0, 0), Some(0));
        let seeds = |unit: usize| plan.tunes[unit].file.tune.seed;
        assert_eq!(seeds(0), seeds(1), "one tune seed: shared evaluation seeds");
    }
}
