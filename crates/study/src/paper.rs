//! The paper's numbers as data: Tables 4–8 of Sehgal, Ward, La and Louis (arXiv:2204.03656),
//! shipped as `data/sehgal2022.toml` and embedded here.
//!
//! [`sehgal2022`] parses the embedded file into a [`PaperData`]: the paper's hyperparameter
//! sets (Table 4, [`PaperData::hyperparameters`]), its four measures per method and task
//! (Tables 5–8, [`PaperData::value`]), the six tasks with our task types for each
//! ([`PaperData::paper_task_of`]), and per method how its row's episodes, steps and epochs
//! were counted — so that one of our runs can be stated in the same units. Every cell is the
//! paper's statistic: the mean over 10 runs, a run that never reached the target entered at
//! the cap ([`Statistic`]).
//!
//! The file also lists what does not add up in the paper's tables
//! ([`PaperData::inconsistencies`]); [`PaperData::cross_checks`] recomputes the relations the
//! rows' counting implies (episodes per epoch, steps per episode, …), and this module's tests
//! require its failures to be exactly the listed ones.
//!
//! ```
//! use gadrl_study::paper::{sehgal2022, PaperMethod, PaperTable, PaperTask};
//! let paper = sehgal2022().unwrap();
//! let push = paper.value(PaperTable::Episodes, PaperMethod::DdpgHer, PaperTask::FetchPush);
//! assert_eq!(push, 2_760.0);
//! assert_eq!(paper.paper_task_of("aubo_reach_random"), Some(PaperTask::AuboReach));
//! ```

use serde::Deserialize;

mod claims;
mod setup;

pub use claims::{Claim, ClaimKind};
pub use setup::{Backend, MethodSetup, Setup, TaskSetup, TuneSetup};

/// Where the data file lies in the repository.
pub const PAPER_DATA_PATH: &str = "data/sehgal2022.toml";

/// The data file's text, embedded at build time.
pub const PAPER_DATA_TOML: &str = include_str!("../../../data/sehgal2022.toml");

/// The `schema_version` this module reads.
pub const SCHEMA_VERSION: u32 = 1;

/// How far (in the checked cell's unit) a cell may lie from what a cross-check expects and
/// still pass: half a unit, what rounding a cell or each run's count to an integer can move
/// a mean of runs.
pub const CHECK_TOLERANCE: f64 = 0.5;

/// Why the paper data could not be read.
#[derive(Debug, thiserror::Error)]
pub enum PaperDataError {
    /// The text is not TOML of the expected shape (a missing, unknown or mistyped field).
    #[error("paper data: {0}")]
    Parse(#[from] toml::de::Error),
    /// The file is of another schema version.
    #[error("paper data: schema_version {found}, this build reads {expected}")]
    SchemaVersion {
        /// The file's version.
        found: u32,
        /// The version this module reads ([`SCHEMA_VERSION`]).
        expected: u32,
    },
    /// The file parses but a value is out of its range.
    #[error("paper data: {0}")]
    Invalid(String),
}

/// One of the paper's six tasks: the columns of Tables 5–8, in the paper's order.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord, Deserialize)]
pub enum PaperTask {
    /// FetchPickAndPlace-v1.
    FetchPickAndPlace,
    /// FetchPush-v1.
    FetchPush,
    /// FetchReach-v1.
    FetchReach,
    /// FetchSlide-v1.
    FetchSlide,
    /// The authors' DoorOpening.
    DoorOpening,
    /// The authors' AuboReach (random start and goal).
    AuboReach,
}

impl PaperTask {
    /// The six, in the paper's column order.
    pub const ALL: [PaperTask; 6] = [
        PaperTask::FetchPickAndPlace,
        PaperTask::FetchPush,
        PaperTask::FetchReach,
        PaperTask::FetchSlide,
        PaperTask::DoorOpening,
        PaperTask::AuboReach,
    ];

    /// Its key in the data file.
    pub fn key(self) -> &'static str {
        match self {
            PaperTask::FetchPickAndPlace => "FetchPickAndPlace",
            PaperTask::FetchPush => "FetchPush",
            PaperTask::FetchReach => "FetchReach",
            PaperTask::FetchSlide => "FetchSlide",
            PaperTask::DoorOpening => "DoorOpening",
            PaperTask::AuboReach => "AuboReach",
        }
    }
}

/// One of the paper's five methods: the rows of Tables 5–8, in the paper's order.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum PaperMethod {
    /// DDPG+HER with its default hyperparameters.
    DdpgHer,
    /// DDPG+HER with the GA's hyperparameters.
    GaDdpgHer,
    /// Stable-Baselines3's PPO.
    Ppo,
    /// Stable-Baselines3's A2C.
    A2c,
    /// Stable-Baselines3's DDPG (no HER).
    Ddpg,
}

impl PaperMethod {
    /// The five, in the paper's row order.
    pub const ALL: [PaperMethod; 5] = [
        PaperMethod::DdpgHer,
        PaperMethod::GaDdpgHer,
        PaperMethod::Ppo,
        PaperMethod::A2c,
        PaperMethod::Ddpg,
    ];

    /// Its key in the data file.
    pub fn key(self) -> &'static str {
        match self {
            PaperMethod::DdpgHer => "ddpg_her",
            PaperMethod::GaDdpgHer => "ga_ddpg_her",
            PaperMethod::Ppo => "ppo",
            PaperMethod::A2c => "a2c",
            PaperMethod::Ddpg => "ddpg",
        }
    }
}

/// One of Tables 5–8.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum PaperTable {
    /// Table 5 (`table:averageepisodes`): episodes to the target.
    Episodes,
    /// Table 6 (`table:averagerunningtime`): running time to the target, seconds.
    RunningTime,
    /// Table 7 (`table:averagesteps`): steps to the target.
    Steps,
    /// Table 8 (`table:averageepochs`): epochs to the target.
    Epochs,
}

impl PaperTable {
    /// The four, in the paper's order.
    pub const ALL: [PaperTable; 4] = [
        PaperTable::Episodes,
        PaperTable::RunningTime,
        PaperTable::Steps,
        PaperTable::Epochs,
    ];

    /// Its key in the data file.
    pub fn key(self) -> &'static str {
        match self {
            PaperTable::Episodes => "episodes",
            PaperTable::RunningTime => "running_time",
            PaperTable::Steps => "steps",
            PaperTable::Epochs => "epochs",
        }
    }
}

/// One of Table 4's columns: a set of DDPG+HER hyperparameters.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum HyperparameterSetId {
    /// DDPG+HER's defaults (OpenAI baselines).
    DdpgHerDefault,
    /// The GA's set for every environment but the Aubo-i5's.
    GaAllExceptAubo,
    /// The GA's set for AuboReach with fixed start and goal.
    GaAuboFixed,
    /// The GA's set for AuboReach with random start and goal.
    GaAuboRandom,
}

impl HyperparameterSetId {
    /// The four, in Table 4's column order.
    pub const ALL: [HyperparameterSetId; 4] = [
        HyperparameterSetId::DdpgHerDefault,
        HyperparameterSetId::GaAllExceptAubo,
        HyperparameterSetId::GaAuboFixed,
        HyperparameterSetId::GaAuboRandom,
    ];
}

/// What a table's cells count.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Unit {
    /// Episodes, as the row's method counted them ([`MethodInfo::episodes`]).
    Episodes,
    /// Seconds of running time.
    Seconds,
    /// Environment steps, as the row's method counted them ([`MethodInfo::steps`]).
    Steps,
    /// Epochs, as the row's method counted them ([`MethodInfo::epochs`]).
    Epochs,
}

/// A value per paper task (a table row, or a per-task fact of one method).
#[derive(Debug, Clone, Default, PartialEq, Deserialize)]
#[serde(deny_unknown_fields, rename_all = "PascalCase")]
pub struct ByTask<T> {
    /// FetchPickAndPlace's.
    pub fetch_pick_and_place: T,
    /// FetchPush's.
    pub fetch_push: T,
    /// FetchReach's.
    pub fetch_reach: T,
    /// FetchSlide's.
    pub fetch_slide: T,
    /// DoorOpening's.
    pub door_opening: T,
    /// AuboReach's.
    pub aubo_reach: T,
}

impl<T> ByTask<T> {
    /// The value of `task`.
    pub fn get(&self, task: PaperTask) -> &T {
        match task {
            PaperTask::FetchPickAndPlace => &self.fetch_pick_and_place,
            PaperTask::FetchPush => &self.fetch_push,
            PaperTask::FetchReach => &self.fetch_reach,
            PaperTask::FetchSlide => &self.fetch_slide,
            PaperTask::DoorOpening => &self.door_opening,
            PaperTask::AuboReach => &self.aubo_reach,
        }
    }
}

/// A value per paper method (a table's rows, or the methods' descriptions).
#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ByMethod<T> {
    /// DDPG+HER's.
    pub ddpg_her: T,
    /// GA+DDPG+HER's.
    pub ga_ddpg_her: T,
    /// PPO's.
    pub ppo: T,
    /// A2C's.
    pub a2c: T,
    /// DDPG's.
    pub ddpg: T,
}

impl<T> ByMethod<T> {
    /// The value of `method`.
    pub fn get(&self, method: PaperMethod) -> &T {
        match method {
            PaperMethod::DdpgHer => &self.ddpg_her,
            PaperMethod::GaDdpgHer => &self.ga_ddpg_her,
            PaperMethod::Ppo => &self.ppo,
            PaperMethod::A2c => &self.a2c,
            PaperMethod::Ddpg => &self.ddpg,
        }
    }
}

/// The whole data file.
#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PaperData {
    /// The file's schema version ([`SCHEMA_VERSION`]).
    pub schema_version: u32,
    /// The paper and the authors' data.
    pub source: Source,
    /// The statistic every cell of Tables 5–8 is.
    pub statistic: Statistic,
    /// The six tasks.
    pub tasks: ByTask<TaskInfo>,
    /// Table 4's four hyperparameter sets.
    pub hyperparameters: HyperparameterSets,
    /// The five methods and how each counted its row.
    pub methods: ByMethod<MethodInfo>,
    /// Tables 5–8.
    pub tables: Tables,
    /// What does not add up in the tables, found against their own numbers, the authors'
    /// per-run data or the paper's text.
    pub inconsistencies: Vec<Inconsistency>,
    /// The paper's setup: per row its networks, workers and test episodes, the GA's
    /// settings, per task its physics and stop rule.
    pub setup: Setup,
    /// The findings the paper's text states, each with what it compares.
    pub claims: Vec<Claim>,
}

/// The paper, and where the per-run values behind its tables are.
#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Source {
    /// Its title.
    pub title: String,
    /// Its authors, in order.
    pub authors: Vec<String>,
    /// Its year.
    pub year: u32,
    /// Its arXiv identifier.
    pub arxiv: String,
    /// Where to read it.
    pub url: String,
    /// The citation in one line.
    pub citation: String,
    /// The authors' repository and file with the per-run values behind Tables 5–8.
    pub authors_data: String,
}

/// The statistic of Tables 5–8.
#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Statistic {
    /// Runs per cell.
    pub runs: u32,
    /// What a cell is, in a sentence: the mean over the runs, never-reached runs at the cap.
    pub description: String,
    /// The paper's own sentence on never-reached runs.
    pub quote: String,
}

/// One paper task.
#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct TaskInfo {
    /// The tables' column header.
    pub label: String,
    /// The environment the paper ran.
    pub paper_env: String,
    /// Our task types for it (`type = ...`), the closest first.
    pub ours: Vec<String>,
    /// The paper environment's episode length T.
    pub episode_steps: u32,
    /// What a reader of the column must know, if anything.
    #[serde(default)]
    pub note: Option<String>,
}

/// Table 4's four columns.
#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct HyperparameterSets {
    /// DDPG+HER's defaults.
    pub ddpg_her_default: HyperparameterSet,
    /// The GA's set for every environment but the Aubo-i5's.
    pub ga_all_except_aubo: HyperparameterSet,
    /// The GA's set for AuboReach with fixed start and goal.
    pub ga_aubo_fixed: HyperparameterSet,
    /// The GA's set for AuboReach with random start and goal.
    pub ga_aubo_random: HyperparameterSet,
}

impl HyperparameterSets {
    /// The set `id`.
    pub fn get(&self, id: HyperparameterSetId) -> &HyperparameterSet {
        match id {
            HyperparameterSetId::DdpgHerDefault => &self.ddpg_her_default,
            HyperparameterSetId::GaAllExceptAubo => &self.ga_all_except_aubo,
            HyperparameterSetId::GaAuboFixed => &self.ga_aubo_fixed,
            HyperparameterSetId::GaAuboRandom => &self.ga_aubo_random,
        }
    }
}

/// One column of Table 4: DDPG+HER's six tuned hyperparameters.
#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct HyperparameterSet {
    /// Table 4's column header.
    pub column: String,
    /// Which runs used it.
    pub applies_to: String,
    /// The discount γ.
    pub gamma: f64,
    /// The target networks' Polyak coefficient (the paper's τ).
    pub polyak: f64,
    /// The actor's learning rate α_actor.
    pub actor_lr: f64,
    /// The critic's learning rate α_critic.
    pub critic_lr: f64,
    /// The probability of a uniformly random action (the paper's ε).
    pub random_eps: f64,
    /// The Gaussian action noise's scale (the paper's η).
    pub noise_eps: f64,
}

/// One paper method and how its row of Tables 5–8 was counted.
#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct MethodInfo {
    /// The tables' row header.
    pub label: String,
    /// What ran.
    pub implementation: String,
    /// What the row's episodes count.
    pub episodes: String,
    /// What the row's steps count.
    pub steps: String,
    /// What the row's epochs count.
    pub epochs: String,
    /// When a run counted as having reached the target, where the authors' code says.
    #[serde(default)]
    pub target: Option<String>,
    /// Per task: a run that reached the target in its k-th epoch (k from 1) shows
    /// `k − 1 + epoch_base` in Table 8 (0 or 1).
    pub epoch_base: ByTask<u8>,
    /// Per task, the hyperparameter set the row ran with (DDPG+HER's rows only).
    #[serde(default)]
    pub hyperparameters: Option<ByTask<HyperparameterSetId>>,
    /// What one of the row's epochs is.
    pub counting: Counting,
    /// Per task, where the tables show it, the budget a never-reaching run was entered at.
    #[serde(default)]
    pub cap: ByTask<Option<Cap>>,
}

/// What one epoch of a method is, in the units of its row; `k` below is the epoch count
/// `epochs + 1 − epoch_base`.
#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(tag = "kind", rename_all = "snake_case", deny_unknown_fields)]
pub enum Counting {
    /// An epoch is `epoch_episodes` environment episodes: episodes = epoch_episodes × k and
    /// steps = T × episodes.
    EpochsOfEpisodes {
        /// Training episodes per epoch, per task.
        epoch_episodes: ByTask<f64>,
    },
    /// Stable-Baselines3's PPO: an epoch is one rollout; episodes = updates_per_rollout ×
    /// epochs (SB3's `n_updates`), steps = rollout_steps × k.
    Sb3Ppo {
        /// Steps per rollout (`n_steps`).
        rollout_steps: f64,
        /// Gradient epochs per rollout (`n_epochs`).
        updates_per_rollout: f64,
    },
    /// Stable-Baselines3's A2C: an update is `update_steps` steps; episodes = steps /
    /// update_steps − 1 (SB3's `n_updates` as logged), an epoch is `updates_per_epoch`
    /// updates.
    Sb3A2c {
        /// Steps per update (`n_steps`).
        update_steps: f64,
        /// Updates per epoch (the log interval).
        updates_per_epoch: f64,
    },
}

/// A run's budget in a row's units: the cell value of a run that never reached the target.
#[derive(Debug, Clone, Copy, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Cap {
    /// Episodes (Table 5's unit for the row).
    pub episodes: f64,
    /// Steps (Table 7's).
    pub steps: f64,
    /// Epochs (Table 8's).
    pub epochs: f64,
    /// How many of the cell's runs sit at the cap (from the authors' per-run data).
    pub runs_at_cap: u32,
}

/// Tables 5–8.
#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Tables {
    /// Table 5.
    pub episodes: Table,
    /// Table 6.
    pub running_time: Table,
    /// Table 7.
    pub steps: Table,
    /// Table 8.
    pub epochs: Table,
}

impl Tables {
    /// The table `table`.
    pub fn get(&self, table: PaperTable) -> &Table {
        match table {
            PaperTable::Episodes => &self.episodes,
            PaperTable::RunningTime => &self.running_time,
            PaperTable::Steps => &self.steps,
            PaperTable::Epochs => &self.epochs,
        }
    }
}

/// One of Tables 5–8.
#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Table {
    /// The paper's table number.
    pub number: u32,
    /// Its `\label` in the paper's LaTeX.
    pub latex_label: String,
    /// Its caption.
    pub caption: String,
    /// What its cells count.
    pub unit: Unit,
    /// Its cells: per method, per task.
    pub values: ByMethod<ByTask<f64>>,
}

/// Where an [`Inconsistency`] was found.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum InconsistencyKind {
    /// A cell breaks a relation its row's counting implies ([`PaperData::cross_checks`]).
    CrossCheck,
    /// Against the per-run values in the authors' spreadsheet.
    AuthorsData,
    /// The paper's text against its tables.
    Text,
}

/// A relation between one row's cells that its counting implies; [`Counting`] gives each.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Check {
    /// episodes = epoch_episodes × k.
    EpisodesPerEpoch,
    /// steps = T × episodes.
    StepsPerEpisode,
    /// PPO: episodes = updates_per_rollout × epochs.
    PpoUpdates,
    /// PPO: steps = rollout_steps × k.
    PpoRolloutSteps,
    /// A2C: episodes = steps / update_steps − 1.
    A2cUpdates,
    /// A2C: k = steps / (update_steps × updates_per_epoch).
    A2cEpochSteps,
}

/// Something in the paper's tables that does not add up.
#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Inconsistency {
    /// Against what it was found.
    pub kind: InconsistencyKind,
    /// For a cross-check: which relation fails.
    #[serde(default)]
    pub check: Option<Check>,
    /// The table, where it concerns one.
    #[serde(default)]
    pub table: Option<PaperTable>,
    /// The method, where it concerns one.
    #[serde(default)]
    pub method: Option<PaperMethod>,
    /// The task, where it concerns one.
    #[serde(default)]
    pub task: Option<PaperTask>,
    /// What is wrong and, where known, why.
    pub note: String,
    /// The cell's consistent value, where the note establishes it (the authors' per-run
    /// data, or the row's counting): what a comparison may use instead of the printed one.
    #[serde(default)]
    pub corrected: Option<f64>,
}

/// One cross-check of one (method, task): a cell against what the other cells of its row
/// and the row's counting imply.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CrossCheck {
    /// The relation.
    pub check: Check,
    /// The row.
    pub method: PaperMethod,
    /// The column.
    pub task: PaperTask,
    /// The table of the cell checked.
    pub table: PaperTable,
    /// The cell.
    pub value: f64,
    /// What the relation gives for it.
    pub expected: f64,
}

impl CrossCheck {
    /// Whether the cell is within [`CHECK_TOLERANCE`] of what the relation gives.
    pub fn holds(&self) -> bool {
        (self.value - self.expected).abs() <= CHECK_TOLERANCE
    }
}

/// Parses the embedded data file ([`PAPER_DATA_TOML`], `data/sehgal2022.toml`).
pub fn sehgal2022() -> Result<PaperData, PaperDataError> {
    parse(PAPER_DATA_TOML)
}

/// Parses `text` in the data file's format and checks its values' ranges.
pub fn parse(text: &str) -> Result<PaperData, PaperDataError> {
    let data: PaperData = toml::from_str(text)?;
    data.validate()?;
    Ok(data)
}

impl PaperData {
    /// The cell of `table` for `method` on `task`.
    pub fn value(&self, table: PaperTable, method: PaperMethod, task: PaperTask) -> f64 {
        *self.tables.get(table).values.get(method).get(task)
    }

    /// The table `table`.
    pub fn table(&self, table: PaperTable) -> &Table {
        self.tables.get(table)
    }

    /// What the paper says of `task`, and our task types for it.
    pub fn task(&self, task: PaperTask) -> &TaskInfo {
        self.tasks.get(task)
    }

    /// How `method`'s row was counted.
    pub fn method(&self, method: PaperMethod) -> &MethodInfo {
        self.methods.get(method)
    }

    /// Table 4's column `id`.
    pub fn hyperparameters(&self, id: HyperparameterSetId) -> &HyperparameterSet {
        self.hyperparameters.get(id)
    }

    /// The hyperparameter set `method` ran `task` with: `None` for PPO, A2C and DDPG, which
    /// ran Stable-Baselines3's defaults.
    pub fn hyperparameters_of(
        &self,
        method: PaperMethod,
        task: PaperTask,
    ) -> Option<&HyperparameterSet> {
        let ids = self.method(method).hyperparameters.as_ref()?;
        Some(self.hyperparameters(*ids.get(task)))
    }

    /// The inconsistency that doubts the cell (`table`, `method`, `task`), if any: a
    /// cross-check or authors'-data entry naming that table, method and task (a "text" entry
    /// is about the paper's prose, not the cell).
    pub fn inconsistency_of(
        &self,
        table: PaperTable,
        method: PaperMethod,
        task: PaperTask,
    ) -> Option<&Inconsistency> {
        self.inconsistencies.iter().find(|x| {
            x.kind != InconsistencyKind::Text
                && x.table == Some(table)
                && x.method == Some(method)
                && x.task == Some(task)
        })
    }

    /// How many of the paper's runs of `method` on `task` never reached the target and sit at
    /// the cap (0 where the data file lists no cap).
    pub fn runs_at_cap(&self, method: PaperMethod, task: PaperTask) -> u32 {
        self.method(method)
            .cap
            .get(task)
            .map_or(0, |c| c.runs_at_cap)
    }

    /// The paper task one of our task types (`rapier.fetch_push`, `aubo_reach_random`, …)
    /// stands for, if any.
    pub fn paper_task_of(&self, our_task: &str) -> Option<PaperTask> {
        PaperTask::ALL
            .into_iter()
            .find(|&t| self.task(t).ours.iter().any(|o| o == our_task))
    }

    /// Table 8's cell for `method` on `task` as an epoch count from 1 (`epochs + 1 −
    /// epoch_base`): what our 1-based epochs compare with.
    pub fn epoch_count(&self, method: PaperMethod, task: PaperTask) -> f64 {
        self.value(PaperTable::Epochs, method, task) + 1.0
            - f64::from(*self.method(method).epoch_base.get(task))
    }

    /// Every cross-check of every (method, task), in row then column order: two per cell
    /// pair, the relations of the row's [`Counting`].
    pub fn cross_checks(&self) -> Vec<CrossCheck> {
        let mut out = Vec::new();
        for method in PaperMethod::ALL {
            let info = self.method(method);
            for task in PaperTask::ALL {
                let episodes = self.value(PaperTable::Episodes, method, task);
                let steps = self.value(PaperTable::Steps, method, task);
                let epochs = self.value(PaperTable::Epochs, method, task);
                let k = self.epoch_count(method, task);
                let mut push = |check, table, value, expected| {
                    out.push(CrossCheck {
                        check,
                        method,
                        task,
                        table,
                        value,
                        expected,
                    })
                };
                match &info.counting {
                    Counting::EpochsOfEpisodes { epoch_episodes } => {
                        push(
                            Check::EpisodesPerEpoch,
                            PaperTable::Episodes,
                            episodes,
                            epoch_episodes.get(task) * k,
                        );
                        push(
                            Check::StepsPerEpisode,
                            PaperTable::Steps,
                            steps,
                            f64::from(self.task(task).episode_steps) * episodes,
                        );
                    }
                    Counting::Sb3Ppo {
                        rollout_steps,
                        updates_per_rollout,
                    } => {
                        push(
                            Check::PpoUpdates,
                            PaperTable::Episodes,
                            episodes,
                            updates_per_rollout * epochs,
                        );
                        push(
                            Check::PpoRolloutSteps,
                            PaperTable::Steps,
                            steps,
                            rollout_steps * k,
                        );
                    }
                    Counting::Sb3A2c {
                        update_steps,
                        updates_per_epoch,
                    } => {
                        push(
                            Check::A2cUpdates,
                            PaperTable::Episodes,
                            episodes,
                            steps / update_steps - 1.0,
                        );
                        let base = f64::from(*info.epoch_base.get(task));
                        push(
                            Check::A2cEpochSteps,
                            PaperTable::Epochs,
                            epochs,
                            steps / (update_steps * updates_per_epoch) - 1.0 + base,
                        );
                    }
                }
            }
        }
        out
    }

    /// The cross-checks that fail.
    pub fn violations(&self) -> Vec<CrossCheck> {
        self.cross_checks()
            .into_iter()
            .filter(|c| !c.holds())
            .collect()
    }

    fn validate(&self) -> Result<(), PaperDataError> {
        if self.schema_version != SCHEMA_VERSION {
            return Err(PaperDataError::SchemaVersion {
                found: self.schema_version,
                expected: SCHEMA_VERSION,
            });
        }
        if self.statistic.runs == 0 {
            return Err(PaperDataError::Invalid("statistic.runs is 0".into()));
        }
        self.validate_tasks()?;
        self.validate_cells()?;
        self.validate_methods()?;
        self.validate_inconsistencies()?;
        self.validate_setup()?;
        self.validate_claims()
    }

    /// Each task names ours and its episode length.
    fn validate_tasks(&self) -> Result<(), PaperDataError> {
        for task in PaperTask::ALL {
            let info = self.task(task);
            if info.ours.is_empty() {
                return invalid(format!("tasks.{}.ours is empty", task.key()));
            }
            if info.episode_steps == 0 {
                return invalid(format!("tasks.{}.episode_steps is 0", task.key()));
            }
        }
        Ok(())
    }

    /// Every table cell is a finite value ≥ 0.
    fn validate_cells(&self) -> Result<(), PaperDataError> {
        for table in PaperTable::ALL {
            for method in PaperMethod::ALL {
                for task in PaperTask::ALL {
                    let v = self.value(table, method, task);
                    if !(v.is_finite() && v >= 0.0) {
                        return invalid(format!(
                            "tables.{}.values.{}.{} is {v}: not a finite value ≥ 0",
                            table.key(),
                            method.key(),
                            task.key()
                        ));
                    }
                }
            }
        }
        Ok(())
    }

    /// Each method's epoch base is 0 or 1 and its counting's sizes are positive.
    fn validate_methods(&self) -> Result<(), PaperDataError> {
        for method in PaperMethod::ALL {
            let info = self.method(method);
            for task in PaperTask::ALL {
                let base = *info.epoch_base.get(task);
                if base > 1 {
                    return invalid(format!(
                        "methods.{}.epoch_base.{} is {base}: 0 or 1",
                        method.key(),
                        task.key()
                    ));
                }
            }
            let positive = match &info.counting {
                Counting::EpochsOfEpisodes { epoch_episodes } => {
                    PaperTask::ALL.iter().all(|&t| *epoch_episodes.get(t) > 0.0)
                }
                Counting::Sb3Ppo {
                    rollout_steps,
                    updates_per_rollout,
                } => *rollout_steps > 0.0 && *updates_per_rollout > 0.0,
                Counting::Sb3A2c {
                    update_steps,
                    updates_per_epoch,
                } => *update_steps > 0.0 && *updates_per_epoch > 0.0,
            };
            if !positive {
                return invalid(format!(
                    "methods.{}.counting: every size must be > 0",
                    method.key()
                ));
            }
        }
        Ok(())
    }

    /// A cross-check inconsistency names its check, method and task; no other kind names a
    /// check.
    fn validate_inconsistencies(&self) -> Result<(), PaperDataError> {
        for (i, x) in self.inconsistencies.iter().enumerate() {
            let cross = x.kind == InconsistencyKind::CrossCheck;
            let complete = x.check.is_some() && x.method.is_some() && x.task.is_some();
            if cross && !complete {
                return invalid(format!(
                    "inconsistencies[{i}]: a cross_check names its check, method and task"
                ));
            }
            if cross && x.table.is_none() {
                return invalid(format!(
                    "inconsistencies[{i}]: a cross_check names the table of the cell it doubts"
                ));
            }
            if !cross && x.check.is_some() {
                return invalid(format!(
                    "inconsistencies[{i}]: only a cross_check names a check"
                ));
            }
        }
        Ok(())
    }
}

/// The data file is read but does not hold what it must.
fn invalid(what: String) -> Result<(), PaperDataError> {
    Err(PaperDataError::Invalid(what))
}

#[cfg(test)]
mod tests {
    use std::collections::BTreeSet;

    use gadrl_core::EnvConfig;

    use super::*;

    fn paper() -> PaperData {
        match sehgal2022() {
            Ok(p) => p,
            Err(e) => panic!("{e}"),
        }
    }

    #[test]
    fn the_file_parses() {
        let p = paper();
        assert_eq!(p.schema_version, SCHEMA_VERSION);
        assert_eq!(p.source.arxiv, "2204.03656");
        assert_eq!(p.source.authors.len(), 4);
        assert_eq!(p.statistic.runs, 10);
        assert!(p.statistic.quote.starts_with("The maximum number used"));
        let numbers: Vec<u32> = PaperTable::ALL.map(|t| p.table(t).number).to_vec();
        assert_eq!(numbers, [5, 6, 7, 8]);
        assert_eq!(p.table(PaperTable::RunningTime).unit, Unit::Seconds);
        assert_eq!(p.table(PaperTable::Steps).latex_label, "table:averagesteps");
    }

    #[test]
    fn every_table_has_all_five_methods_by_six_tasks() {
        // The typed parse already needs every cell; count them in the raw TOML too, so no
        // cell can come from a default and none is extra.
        let raw: toml::Table = toml::from_str(PAPER_DATA_TOML).expect("TOML");
        let tables = raw["tables"].as_table().expect("[tables]");
        assert_eq!(tables.len(), 4);
        for table in PaperTable::ALL {
            let values = tables[table.key()]["values"].as_table().expect("values");
            let methods: BTreeSet<&str> = values.keys().map(String::as_str).collect();
            let want: BTreeSet<&str> = PaperMethod::ALL.iter().map(|m| m.key()).collect();
            assert_eq!(methods, want, "{}", table.key());
            for method in PaperMethod::ALL {
                let row = values[method.key()].as_table().expect("row");
                let tasks: BTreeSet<&str> = row.keys().map(String::as_str).collect();
                let want: BTreeSet<&str> = PaperTask::ALL.iter().map(|t| t.key()).collect();
                assert_eq!(tasks, want, "{}.{}", table.key(), method.key());
            }
        }
        let p = paper();
        let mut cells = 0;
        for table in PaperTable::ALL {
            for method in PaperMethod::ALL {
                for task in PaperTask::ALL {
                    assert!(p.value(table, method, task) > 0.0);
                    cells += 1;
                }
            }
        }
        assert_eq!(cells, 120);
    }

    #[test]
    fn cells_equal_the_paper() {
        use PaperMethod::*;
        use PaperTable::*;
        use PaperTask::*;
        let p = paper();
        let cells = [
            (Episodes, DdpgHer, FetchPush, 2_760.0),
            (Episodes, GaDdpgHer, FetchPickAndPlace, 2_270.0),
            (Episodes, A2c, AuboReach, 32_512.3),
            (Episodes, Ddpg, FetchReach, 423.0),
            (RunningTime, GaDdpgHer, FetchPush, 565.178),
            (RunningTime, DdpgHer, FetchPickAndPlace, 3_069.981),
            (RunningTime, Ppo, DoorOpening, 997.779),
            (RunningTime, Ddpg, FetchReach, 236.4),
            (Steps, A2c, AuboReach, 162_566.5),
            (Steps, Ppo, FetchReach, 324_961.0),
            (Steps, DdpgHer, AuboReach, 65_600.0),
            (Steps, Ddpg, DoorOpening, 35_300.0),
            (Epochs, Ppo, FetchReach, 171.1),
            (Epochs, DdpgHer, DoorOpening, 47.0),
            (Epochs, GaDdpgHer, AuboReach, 11.4),
            (Epochs, A2c, AuboReach, 325.2),
        ];
        for (table, method, task, want) in cells {
            assert_eq!(
                p.value(table, method, task),
                want,
                "{table:?} {method:?} {task:?}"
            );
        }
    }

    #[test]
    fn table_4_hyperparameters() {
        use HyperparameterSetId::*;
        let p = paper();
        let row = |id| {
            let h = p.hyperparameters(id);
            [
                h.gamma,
                h.polyak,
                h.actor_lr,
                h.critic_lr,
                h.random_eps,
                h.noise_eps,
            ]
        };
        assert_eq!(row(DdpgHerDefault), [0.98, 0.95, 0.001, 0.001, 0.3, 0.2]);
        assert_eq!(
            row(GaAllExceptAubo),
            [0.928, 0.484, 0.001, 0.001, 0.1, 0.597]
        );
        assert_eq!(row(GaAuboFixed), [0.949, 0.924, 0.001, 0.001, 0.584, 0.232]);
        assert_eq!(
            row(GaAuboRandom),
            [0.988, 0.924, 0.001, 0.001, 0.912, 0.748]
        );
        let of = |m, t| p.hyperparameters_of(m, t).map(|h| h.gamma);
        assert_eq!(of(PaperMethod::DdpgHer, PaperTask::AuboReach), Some(0.98));
        assert_eq!(
            of(PaperMethod::GaDdpgHer, PaperTask::FetchSlide),
            Some(0.928)
        );
        assert_eq!(
            of(PaperMethod::GaDdpgHer, PaperTask::AuboReach),
            Some(0.988)
        );
        assert_eq!(of(PaperMethod::Ppo, PaperTask::FetchReach), None);
    }

    #[test]
    fn cross_checks_fail_exactly_where_the_file_says() {
        let p = paper();
        let checks = p.cross_checks();
        assert_eq!(checks.len(), 5 * 6 * 2);
        let failing: BTreeSet<_> = p
            .violations()
            .iter()
            .map(|c| (c.method, c.task, c.check))
            .collect();
        let listed: BTreeSet<_> = p
            .inconsistencies
            .iter()
            .filter(|x| x.kind == InconsistencyKind::CrossCheck)
            .filter_map(|x| Some((x.method?, x.task?, x.check?)))
            .collect();
        assert_eq!(failing, listed);
        // The ones found: GA's PickAndPlace episodes, AuboReach's DDPG+HER steps, three
        // PPO step counts and DDPG's FetchPush epochs.
        assert_eq!(failing.len(), 8);
        use PaperMethod::*;
        use PaperTask::*;
        for (m, t, c) in [
            (GaDdpgHer, FetchPickAndPlace, Check::EpisodesPerEpoch),
            (DdpgHer, AuboReach, Check::StepsPerEpisode),
            (Ppo, FetchReach, Check::PpoRolloutSteps),
            (Ddpg, FetchPush, Check::EpisodesPerEpoch),
        ] {
            assert!(failing.contains(&(m, t, c)), "{m:?} {t:?} {c:?}");
        }
    }

    #[test]
    fn the_documented_relations_hold_in_the_papers_numbers() {
        use PaperMethod::*;
        use PaperTable::*;
        let p = paper();
        let v = |t, m, k| p.value(t, m, k);
        let fetch = [
            PaperTask::FetchPickAndPlace,
            PaperTask::FetchPush,
            PaperTask::FetchReach,
            PaperTask::FetchSlide,
        ];
        // DDPG+HER: steps = 50 × episodes on Fetch.
        for task in fetch {
            assert_eq!(v(Steps, DdpgHer, task), 50.0 * v(Episodes, DdpgHer, task));
        }
        // FetchPush: 100 episodes per epoch; FetchReach: 20.
        assert!(
            (v(Episodes, DdpgHer, PaperTask::FetchPush) / v(Epochs, DdpgHer, PaperTask::FetchPush)
                - 100.0)
                .abs()
                < 1e-9
        );
        assert_eq!(
            v(Episodes, DdpgHer, PaperTask::FetchReach) / v(Epochs, DdpgHer, PaperTask::FetchReach),
            20.0
        );
        for task in PaperTask::ALL {
            // PPO: episodes = 10 × epochs.
            assert!((v(Episodes, Ppo, task) - 10.0 * v(Epochs, Ppo, task)).abs() < 1e-6);
            // A2C: episodes = steps / 5 − 1 — the "steps / 5" of SB3's n_updates is off by
            // exactly one in every cell (the log row shows the updates before it).
            let a2c = v(Steps, A2c, task) / 5.0 - v(Episodes, A2c, task);
            assert!((a2c - 1.0).abs() < 1e-6, "{task:?}: {a2c}");
        }
    }

    #[test]
    fn door_epochs_count_from_zero_the_others_from_one() {
        use PaperMethod::*;
        use PaperTask::*;
        let p = paper();
        for m in [DdpgHer, GaDdpgHer] {
            assert_eq!(*p.method(m).epoch_base.get(DoorOpening), 0);
            for t in [
                FetchPickAndPlace,
                FetchPush,
                FetchReach,
                FetchSlide,
                AuboReach,
            ] {
                assert_eq!(*p.method(m).epoch_base.get(t), 1, "{m:?} {t:?}");
            }
        }
        assert_eq!(p.epoch_count(DdpgHer, DoorOpening), 48.0);
        assert_eq!(p.epoch_count(GaDdpgHer, DoorOpening), 9.0);
        assert_eq!(p.epoch_count(DdpgHer, FetchReach), 5.0);
        assert_eq!(p.epoch_count(DdpgHer, FetchPush), 27.6);
        // With the base, the door row has 20 episodes per epoch, as FetchReach.
        let per_epoch = |m, t| p.value(PaperTable::Episodes, m, t) / p.epoch_count(m, t);
        assert_eq!(per_epoch(DdpgHer, DoorOpening), 20.0);
        assert_eq!(per_epoch(GaDdpgHer, DoorOpening), 20.0);
        // Counted from 1 it would not be a whole number of episodes per epoch.
        let from_one = p.value(PaperTable::Episodes, DdpgHer, DoorOpening)
            / p.value(PaperTable::Epochs, DdpgHer, DoorOpening);
        assert!((from_one - 20.0).abs() > 0.4);
    }

    #[test]
    fn cells_at_the_cap_equal_it() {
        let p = paper();
        let mut full = 0;
        for method in PaperMethod::ALL {
            for task in PaperTask::ALL {
                let Some(cap) = p.method(method).cap.get(task) else {
                    continue;
                };
                let cells = [
                    (PaperTable::Episodes, cap.episodes),
                    (PaperTable::Steps, cap.steps),
                    (PaperTable::Epochs, cap.epochs),
                ];
                assert!((1..=p.statistic.runs).contains(&cap.runs_at_cap));
                for (table, at_cap) in cells {
                    let v = p.value(table, method, task);
                    if cap.runs_at_cap == p.statistic.runs {
                        assert_eq!(v, at_cap, "{method:?} {task:?} {table:?}");
                    } else {
                        assert!(v < at_cap, "{method:?} {task:?} {table:?}");
                    }
                }
                full += usize::from(cap.runs_at_cap == p.statistic.runs);
            }
        }
        // Whole cells at the cap: DDPG+HER 1, GA 1, PPO 5, A2C 5, DDPG 4.
        assert_eq!(full, 16);
    }

    /// Our tasks for each paper task have its episode length and DDPG+HER's epoch of
    /// episodes: T 50 on Fetch and the door, 200 on AuboReach (the authors' AuboReach-v5).
    #[test]
    fn our_tasks_have_the_papers_episode_length_and_epoch() {
        let p = paper();
        let Counting::EpochsOfEpisodes { epoch_episodes } =
            &p.method(PaperMethod::DdpgHer).counting
        else {
            panic!("DDPG+HER counts epochs of episodes");
        };
        for task in PaperTask::ALL {
            for ours in &p.task(task).ours {
                if ours.starts_with("mujoco.") {
                    continue;
                }
                let config: Box<dyn EnvConfig> =
                    serde_json::from_value(serde_json::json!({ "type": ours }))
                        .unwrap_or_else(|e| panic!("{ours}: {e}"));
                let env = config.build(0).unwrap_or_else(|e| panic!("{ours}: {e}"));
                let spec = env.spec();
                assert_eq!(
                    spec.max_episode_steps as u32,
                    p.task(task).episode_steps,
                    "{ours}"
                );
                assert_eq!(
                    spec.epoch_episodes as f64,
                    *epoch_episodes.get(task),
                    "{ours}"
                );
            }
        }
    }

    #[test]
    fn bad_files_give_typed_errors() {
        let newer = PAPER_DATA_TOML.replacen("schema_version = 1", "schema_version = 2", 1);
        assert!(matches!(
            parse(&newer),
            Err(PaperDataError::SchemaVersion {
                found: 2,
                expected: 1
            })
        ));
        let unknown = PAPER_DATA_TOML.replacen("[statistic]\n", "[statistic]\nbold = true\n", 1);
        assert!(matches!(parse(&unknown), Err(PaperDataError::Parse(_))));
        let missing = PAPER_DATA_TOML.replacen("FetchPush = 2_760, ", "", 1);
        assert!(matches!(parse(&missing), Err(PaperDataError::Parse(_))));
        let base = PAPER_DATA_TOML.replacen("DoorOpening = 0,", "DoorOpening = 2,", 1);
        assert!(matches!(parse(&base), Err(PaperDataError::Invalid(_))));
        assert!(matches!(parse("not toml ["), Err(PaperDataError::Parse(_))));
        // A cross-check must name the table of the cell it doubts.
        let untabled = PAPER_DATA_TOML.replacen(
            "table = \"steps\"\ncorrected = 352_460.8\n",
            "corrected = 352_460.8\n",
            1,
        );
        assert_ne!(untabled, PAPER_DATA_TOML);
        assert!(matches!(parse(&untabled), Err(PaperDataError::Invalid(_))));
    }

    /// The cells a comparison must not take at face value: those the file doubts (by table,
    /// method and task; a note on the prose doubts no cell) and the caps.
    #[test]
    fn doubted_cells_and_caps_are_found_by_cell() {
        use PaperMethod::*;
        use PaperTable::*;
        use PaperTask::*;
        let p = paper();
        let ppo_reach = p.inconsistency_of(Steps, Ppo, FetchReach).unwrap();
        assert_eq!(ppo_reach.corrected, Some(352_460.8));
        assert!(p.inconsistency_of(Episodes, Ppo, FetchReach).is_none());
        assert!(p.inconsistency_of(Steps, Ppo, DoorOpening).is_some());
        assert_eq!(
            p.inconsistency_of(Episodes, GaDdpgHer, FetchPickAndPlace)
                .and_then(|x| x.corrected),
            Some(2_260.0)
        );
        // A2C FetchReach's times repeat A2C FetchPush's decimals run by run.
        assert!(p.inconsistency_of(RunningTime, A2c, FetchReach).is_some());
        assert!(p.inconsistency_of(RunningTime, A2c, FetchPush).is_none());
        // The text's 54.34 % is about the prose: the FetchPush episodes cell is not doubted.
        assert!(p.inconsistency_of(Episodes, GaDdpgHer, FetchPush).is_none());
        assert_eq!(p.runs_at_cap(Ppo, DoorOpening), 10);
        assert_eq!(p.runs_at_cap(Ppo, FetchReach), 1);
        assert_eq!(p.runs_at_cap(GaDdpgHer, FetchReach), 0);
    }
}
