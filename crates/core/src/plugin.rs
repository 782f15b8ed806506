//! Plugins describing themselves: each crate lists its plugins next to their types
//! (`pub fn plugins() -> Vec<PluginDescription>`), and the facade's registry only gathers
//! the lists (for `gadrl list`, and so the binary links every plugin crate).

use serde::Serialize;

use crate::{AgentConfig, EnvConfig, ExecutorConfig, Fitness, ObjectiveConfig, OptimizerConfig};

/// Which trait a plugin implements.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum PluginKind {
    /// A task ([`EnvConfig`]): `task = { type = ... }`.
    Task,
    /// An agent ([`AgentConfig`]): `agent = { type = ... }`.
    Agent,
    /// An optimizer ([`OptimizerConfig`]): `optimizer = { type = ... }`.
    Optimizer,
    /// A fitness ([`Fitness`]): `fitness = { type = ... }`.
    Fitness,
    /// An objective ([`ObjectiveConfig`]): `[objective] type = ...`.
    Objective,
    /// An executor ([`ExecutorConfig`]): `executor = { type = ... }`.
    Executor,
}

impl PluginKind {
    /// All kinds, in listing order.
    pub const ALL: [PluginKind; 6] = [
        PluginKind::Task,
        PluginKind::Agent,
        PluginKind::Optimizer,
        PluginKind::Fitness,
        PluginKind::Objective,
        PluginKind::Executor,
    ];

    /// The kind's name as printed.
    pub fn name(self) -> &'static str {
        match self {
            PluginKind::Task => "task",
            PluginKind::Agent => "agent",
            PluginKind::Optimizer => "optimizer",
            PluginKind::Fitness => "fitness",
            PluginKind::Objective => "objective",
            PluginKind::Executor => "executor",
        }
    }
}

/// A plugin's config with its defaults, which shows its type name and fields.
#[derive(Debug)]
pub enum PluginExample {
    /// A task config.
    Task(Box<dyn EnvConfig>),
    /// An agent config.
    Agent(Box<dyn AgentConfig>),
    /// An optimizer config.
    Optimizer(Box<dyn OptimizerConfig>),
    /// A fitness.
    Fitness(Box<dyn Fitness>),
    /// An objective config.
    Objective(Box<dyn ObjectiveConfig>),
    /// An executor config.
    Executor(Box<dyn ExecutorConfig>),
}

impl PluginExample {
    /// Which trait it implements.
    pub fn kind(&self) -> PluginKind {
        match self {
            PluginExample::Task(_) => PluginKind::Task,
            PluginExample::Agent(_) => PluginKind::Agent,
            PluginExample::Optimizer(_) => PluginKind::Optimizer,
            PluginExample::Fitness(_) => PluginKind::Fitness,
            PluginExample::Objective(_) => PluginKind::Objective,
            PluginExample::Executor(_) => PluginKind::Executor,
        }
    }

    /// The config as JSON, its `type` included.
    pub fn to_json(&self) -> Result<serde_json::Value, serde_json::Error> {
        match self {
            PluginExample::Task(c) => serde_json::to_value(c),
            PluginExample::Agent(c) => serde_json::to_value(c),
            PluginExample::Optimizer(c) => serde_json::to_value(c),
            PluginExample::Fitness(c) => serde_json::to_value(c),
            PluginExample::Objective(c) => serde_json::to_value(c),
            PluginExample::Executor(c) => serde_json::to_value(c),
        }
    }
}

/// What a crate says of one of its plugins.
#[derive(Debug)]
pub struct PluginDescription {
    /// One line on what it is.
    pub summary: &'static str,
    /// Its config with the default values.
    pub example: PluginExample,
    /// Fields a config must give (listed as required, not with the example's value).
    pub required: Vec<&'static str>,
    /// What a field's `null` default means (`("max_u", "the task's action bound")`), said
    /// next to the type it describes.
    pub nulls: Vec<(&'static str, &'static str)>,
}

impl PluginDescription {
    /// A plugin described by `summary` and its default config.
    pub fn new(summary: &'static str, example: PluginExample) -> Self {
        Self {
            summary,
            example,
            required: Vec::new(),
            nulls: Vec::new(),
        }
    }

    /// A task.
    pub fn task(summary: &'static str, config: impl EnvConfig + 'static) -> Self {
        Self::new(summary, PluginExample::Task(Box::new(config)))
    }

    /// An agent.
    pub fn agent(summary: &'static str, config: impl AgentConfig + 'static) -> Self {
        Self::new(summary, PluginExample::Agent(Box::new(config)))
    }

    /// An optimizer.
    pub fn optimizer(summary: &'static str, config: impl OptimizerConfig + 'static) -> Self {
        Self::new(summary, PluginExample::Optimizer(Box::new(config)))
    }

    /// A fitness.
    pub fn fitness(summary: &'static str, fitness: impl Fitness + 'static) -> Self {
        Self::new(summary, PluginExample::Fitness(Box::new(fitness)))
    }

    /// An objective.
    pub fn objective(summary: &'static str, config: impl ObjectiveConfig + 'static) -> Self {
        Self::new(summary, PluginExample::Objective(Box::new(config)))
    }

    /// An executor.
    pub fn executor(summary: &'static str, config: impl ExecutorConfig + 'static) -> Self {
        Self::new(summary, PluginExample::Executor(Box::new(config)))
    }

    /// The same with `fields` marked required.
    pub fn requiring(mut self, fields: &[&'static str]) -> Self {
        self.required = fields.to_vec();
        self
    }

    /// The same with what the `null` defaults of `fields` mean: `(field, meaning)`.
    pub fn null_means(mut self, fields: &[(&'static str, &'static str)]) -> Self {
        self.nulls = fields.to_vec();
        self
    }
}

/// This crate's plugins: the fitnesses and the local executor (the `train` objective, whose
/// example needs a task and an agent, is described by the facade that has both).
pub fn plugins() -> Vec<PluginDescription> {
    vec![
        PluginDescription::fitness(
            "1 / epochs to the target; never reached = 1 / (max_epochs + 1)",
            crate::InverseEpochs {},
        ),
        PluginDescription::fitness(
            "1 / epochs to the target; never reached = its best test success / (max_epochs + 1), \
             below every reaching run and ordered by how close it came",
            crate::GradedEpochs {},
        ),
        PluginDescription::fitness(
            "mean test success over all epochs (area under the curve)",
            crate::MeanSuccess {},
        ),
        PluginDescription::executor(
            "evaluations in this process, on a thread per core (the default)",
            crate::LocalExecutorConfig {},
        ),
    ]
}
