//! The one plugin registry: every typetag plugin of every crate, with its defaults.
//!
//! typetag registrations live in the crate that defines each type; listing them here also
//! makes the binary reference every plugin crate, so the linker keeps their registrations.

use gadrl_core::{AgentConfig, EnvConfig, Fitness, ObjectiveConfig, OptimizerConfig};
use serde::Serialize;
use serde_json::Value;

/// The trait a plugin implements.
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
}

impl PluginKind {
    /// All kinds, in listing order.
    pub const ALL: [PluginKind; 5] = [
        PluginKind::Task,
        PluginKind::Agent,
        PluginKind::Optimizer,
        PluginKind::Fitness,
        PluginKind::Objective,
    ];

    /// The kind's name as printed.
    pub fn name(self) -> &'static str {
        match self {
            PluginKind::Task => "task",
            PluginKind::Agent => "agent",
            PluginKind::Optimizer => "optimizer",
            PluginKind::Fitness => "fitness",
            PluginKind::Objective => "objective",
        }
    }
}

/// One registered plugin.
#[derive(Debug, Clone, Serialize)]
pub struct PluginInfo {
    /// Which trait.
    pub kind: PluginKind,
    /// Its `type = "..."` name.
    pub name: String,
    /// One line on what it is.
    pub summary: &'static str,
    /// Its fields with their default values.
    pub defaults: serde_json::Map<String, Value>,
}

fn info<T: Serialize + ?Sized>(kind: PluginKind, summary: &'static str, plugin: &T) -> PluginInfo {
    let mut defaults = match serde_json::to_value(plugin) {
        Ok(Value::Object(map)) => map,
        _ => serde_json::Map::new(),
    };
    let name = match defaults.shift_remove("type") {
        Some(Value::String(s)) => s,
        _ => "?".to_string(),
    };
    PluginInfo {
        kind,
        name,
        summary,
        defaults,
    }
}

fn task(summary: &'static str, c: Box<dyn EnvConfig>) -> PluginInfo {
    info(PluginKind::Task, summary, &c)
}
fn agent(summary: &'static str, c: Box<dyn AgentConfig>) -> PluginInfo {
    info(PluginKind::Agent, summary, &c)
}
fn optimizer(summary: &'static str, c: Box<dyn OptimizerConfig>) -> PluginInfo {
    info(PluginKind::Optimizer, summary, &c)
}
fn fitness(summary: &'static str, c: Box<dyn Fitness>) -> PluginInfo {
    info(PluginKind::Fitness, summary, &c)
}
fn objective(summary: &'static str, c: Box<dyn ObjectiveConfig>) -> PluginInfo {
    info(PluginKind::Objective, summary, &c)
}

/// The MuJoCo backend's tasks, when the build has the `mujoco` feature.
#[cfg(feature = "mujoco")]
fn mujoco_tasks() -> Vec<PluginInfo> {
    use gadrl_env_mujoco as mj;
    vec![
        task(
            "FetchReach-v4 in MuJoCo (Python bridge)",
            Box::new(mj::MujocoFetchReachConfig::default()),
        ),
        task(
            "FetchPush-v4 in MuJoCo (Python bridge)",
            Box::new(mj::MujocoFetchPushConfig::default()),
        ),
        task(
            "FetchSlide-v4 in MuJoCo (Python bridge)",
            Box::new(mj::MujocoFetchSlideConfig::default()),
        ),
        task(
            "FetchPickAndPlace-v4 in MuJoCo (Python bridge)",
            Box::new(mj::MujocoFetchPickAndPlaceConfig::default()),
        ),
        task(
            "the paper's DoorOpening: reach the point by the handle (MJCF model, mujoco package)",
            Box::new(mj::MujocoDoorReachConfig::default()),
        ),
        task(
            "push the door open to at least 0.35 rad (MJCF model, mujoco package)",
            Box::new(mj::MujocoDoorOpenConfig::default()),
        ),
        task(
            "AuboReach on a servo-driven Aubo i5 arm: motion takes time (MJCF model, mujoco package)",
            Box::new(mj::MujocoAuboReachDynamicConfig::default()),
        ),
    ]
}

#[cfg(not(feature = "mujoco"))]
fn mujoco_tasks() -> Vec<PluginInfo> {
    Vec::new()
}

/// Every plugin this build registers, grouped by kind.
pub fn plugins() -> Vec<PluginInfo> {
    let mut all = builtin_plugins();
    all.extend(mujoco_tasks());
    all
}

fn builtin_plugins() -> Vec<PluginInfo> {
    use gadrl_tasks as tasks;
    vec![
        task(
            "a point in 3-D moved by 0.05·action toward a goal (physics-free; tests, examples)",
            Box::new(tasks::PointReachConfig::default()),
        ),
        task(
            "the paper's fixed AuboReach: 4 joints, the action is the new joint state",
            Box::new(tasks::AuboReachConfig::default()),
        ),
        task(
            "AuboReach with random start and goal, q += 0.05·a, T 200, dense (physics-free)",
            Box::new(tasks::AuboReachRandomConfig::default()),
        ),
        agent(
            "DDPG + HER (future, k 4), the baselines preset the paper tuned",
            Box::new(gadrl_ddpg_her::DdpgHerConfig::default()),
        ),
        agent(
            "DDPG without HER (the baselines preset, her.strategy none)",
            Box::new(gadrl_ddpg_her::PlainDdpgConfig::default()),
        ),
        optimizer(
            "the paper's GA: rank selection, uniform crossover, flip mutation, exact pruning",
            Box::new(gadrl_ga::GaConfig::default()),
        ),
        optimizer(
            "uniformly random genomes under the tune's encoding",
            Box::new(gadrl_ga::RandomSearchConfig::default()),
        ),
        optimizer(
            "a sweep over one or two parameters",
            Box::new(gadrl_ga::GridConfig::default()),
        ),
        fitness(
            "1 / epochs to the target; never reached = 1 / (max_epochs + 1)",
            Box::new(gadrl_core::InverseEpochs {}),
        ),
        fitness(
            "mean test success over all epochs (area under the curve)",
            Box::new(gadrl_core::MeanSuccess {}),
        ),
        objective(
            "train an agent on a task with the candidate's hyperparameters (the paper's GA)",
            Box::new(gadrl_core::TrainObjectiveConfig {
                task: Box::new(gadrl_tasks::PointReachConfig::default()),
                agent: Box::new(gadrl_ddpg_her::DdpgHerConfig::default()),
                n_test_episodes: 20,
            }),
        ),
        objective(
            "minus the distance of the decoded point to a target (optimizer tests)",
            Box::new(gadrl_ga::SphereConfig::default()),
        ),
        objective(
            "a deterministic model of epochs-to-target as a function of the hyperparameters",
            Box::new(gadrl_ga::SyntheticEpochsConfig::default()),
        ),
    ]
}

/// Prints the registry as `gadrl list` shows it.
pub fn render() -> String {
    let mut out = String::new();
    for kind in PluginKind::ALL {
        out.push_str(&format!("[{}]\n", kind.name()));
        for p in plugins().iter().filter(|p| p.kind == kind) {
            out.push_str(&format!("  {:<18} {}\n", p.name, p.summary));
            for (k, v) in &p.defaults {
                out.push_str(&format!("      {k} = {}\n", render_value(v)));
            }
        }
        out.push('\n');
    }
    out
}

fn render_value(v: &Value) -> String {
    let text = v.to_string();
    if text.chars().count() > 100 {
        format!("{}…", text.chars().take(97).collect::<String>())
    } else {
        text
    }
}
