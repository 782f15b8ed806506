//! The paper's setup (`[setup]` of the data file): per row its networks, workers and test
//! episodes, the GA's settings, and per task its physics and stop rule, each with where it
//! comes from — what the report's "Setup against the paper" sets beside a study's recorded
//! config.

use gadrl_core::StopRule;
use serde::Deserialize;

use super::{invalid, ByMethod, ByTask, PaperData, PaperDataError, PaperMethod, PaperTask};

/// `[setup]`: the paper's setup, with its sources.
#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Setup {
    /// Where the stop rules of [`Setup::tasks`] come from.
    pub stop_source: String,
    /// Where the physics of [`Setup::tasks`] comes from.
    pub backend_source: String,
    /// Per row: its agent's networks, workers and test episodes.
    pub methods: ByMethod<MethodSetup>,
    /// The GA's settings (GA+DDPG+HER's tune).
    pub tune: TuneSetup,
    /// Per task: its physics and its stop rule.
    pub tasks: ByTask<TaskSetup>,
}

/// One row's agent as the paper ran it.
#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct MethodSetup {
    /// Our agent type that stands for the row's agent, for a method of ours that names no
    /// row (a tuned DDPG+HER of ours is set beside DDPG+HER's networks and workers).
    pub agent_type: String,
    /// The hidden layers of its networks (actor and critic, or policy and value).
    pub hidden: Vec<u32>,
    /// Where [`MethodSetup::hidden`] comes from.
    pub networks_source: String,
    /// Parallel workers of one run, where [`MethodSetup::workers_on`] says nothing else.
    pub workers: u32,
    /// The tasks whose runs had another number of workers.
    #[serde(default)]
    pub workers_on: ByTask<Option<u32>>,
    /// Where the workers come from.
    pub workers_source: String,
    /// Greedy test episodes per worker and epoch; `None`: no test (judged on training
    /// success).
    #[serde(default)]
    pub test_episodes: Option<u32>,
    /// Where [`MethodSetup::test_episodes`] comes from.
    pub test_source: String,
}

impl MethodSetup {
    /// The workers of its runs on `task`.
    pub fn workers_on(&self, task: PaperTask) -> u32 {
        self.workers_on.get(task).unwrap_or(self.workers)
    }
}

/// The GA's settings.
#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct TuneSetup {
    /// Our optimizer type for it (`ga`).
    pub optimizer: String,
    /// Its population.
    pub population: u32,
    /// Its generations.
    pub generations: u32,
    /// Its evaluations per tune.
    pub evaluations: u32,
    /// Where the population, generations and evaluations come from.
    pub source: String,
    /// The keys it searched (our key names).
    pub keys: Vec<String>,
    /// Where [`TuneSetup::keys`] comes from.
    pub keys_source: String,
    /// Whose sets were used where, in a few words.
    pub tuned_on: String,
    /// Where [`TuneSetup::tuned_on`] comes from.
    pub tuned_on_source: String,
}

/// One task as the paper ran it.
#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct TaskSetup {
    /// Its physics.
    pub backend: Backend,
    /// When a run reached the target.
    pub stop: StopRule,
    /// What a reader must know of the two, if anything.
    #[serde(default)]
    pub note: Option<String>,
}

/// A task's physics.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Backend {
    /// MuJoCo (the paper's Fetch tasks and door; our `mujoco.*` tasks).
    Mujoco,
    /// rapier (our `rapier.*` tasks).
    Rapier,
    /// No physics: the task moves its state by the action itself (the paper's AuboReach-v5,
    /// our task types without a backend prefix).
    PhysicsFree,
}

impl Backend {
    /// The physics of one of our task types, from its prefix: `mujoco.` and `rapier.`,
    /// else none.
    pub fn of_task_type(task_type: &str) -> Backend {
        if task_type.starts_with("mujoco.") {
            Backend::Mujoco
        } else if task_type.starts_with("rapier.") {
            Backend::Rapier
        } else {
            Backend::PhysicsFree
        }
    }

    /// Its name in a report.
    pub fn label(self) -> &'static str {
        match self {
            Backend::Mujoco => "MuJoCo",
            Backend::Rapier => "rapier",
            Backend::PhysicsFree => "physics-free",
        }
    }
}

impl PaperData {
    /// How the paper ran `method`'s agent.
    pub fn method_setup(&self, method: PaperMethod) -> &MethodSetup {
        self.setup.methods.get(method)
    }

    /// How the paper ran `task`.
    pub fn task_setup(&self, task: PaperTask) -> &TaskSetup {
        self.setup.tasks.get(task)
    }

    /// The setup's networks, workers, GA and stop rules are in range.
    pub(super) fn validate_setup(&self) -> Result<(), PaperDataError> {
        for method in PaperMethod::ALL {
            let s = self.method_setup(method);
            let key = method.key();
            if s.hidden.is_empty() || s.hidden.contains(&0) {
                return invalid(format!(
                    "setup.methods.{key}.hidden: one or more layers, each > 0"
                ));
            }
            if s.agent_type.is_empty() {
                return invalid(format!("setup.methods.{key}.agent_type is empty"));
            }
            if PaperTask::ALL.iter().any(|&t| s.workers_on(t) == 0) {
                return invalid(format!("setup.methods.{key}: workers must be > 0"));
            }
            if s.test_episodes == Some(0) {
                return invalid(format!(
                    "setup.methods.{key}.test_episodes is 0: leave it out for no test"
                ));
            }
        }
        let t = &self.setup.tune;
        if t.population == 0 || t.generations == 0 || t.evaluations == 0 {
            return invalid(
                "setup.tune: population, generations and evaluations must be > 0".into(),
            );
        }
        if t.keys.is_empty() {
            return invalid("setup.tune.keys is empty".into());
        }
        for task in PaperTask::ALL {
            let (n, threshold) = match self.task_setup(task).stop {
                StopRule::FirstReach { threshold } => (1, threshold),
                StopRule::Consecutive { n, threshold } => (n, threshold),
            };
            if n == 0 || !(0.0..=1.0).contains(&threshold) {
                return invalid(format!(
                    "setup.tasks.{}.stop: n >= 1 and a threshold in [0, 1]",
                    task.key()
                ));
            }
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::super::{parse, sehgal2022, PAPER_DATA_TOML};
    use super::*;

    #[test]
    fn the_setup_is_the_papers() {
        let p = sehgal2022().unwrap();
        let her = p.method_setup(PaperMethod::DdpgHer);
        assert_eq!(her.hidden, [256, 256, 256]);
        assert_eq!(her.workers_on(PaperTask::FetchPush), 4);
        assert_eq!(her.workers_on(PaperTask::AuboReach), 1);
        assert_eq!(her.test_episodes, Some(20));
        assert_eq!(p.method_setup(PaperMethod::Ddpg).hidden, [400, 300]);
        assert_eq!(p.method_setup(PaperMethod::Ppo).test_episodes, None);
        assert_eq!(p.method_setup(PaperMethod::A2c).agent_type, "a2c");
        let t = &p.setup.tune;
        assert_eq!((t.population, t.generations, t.evaluations), (30, 30, 330));
        assert_eq!(t.keys, ["polyak", "gamma", "random_eps", "noise_eps"]);
        let door = p.task_setup(PaperTask::DoorOpening);
        assert_eq!(door.backend, Backend::Mujoco);
        assert_eq!(door.stop, StopRule::FirstReach { threshold: 0.85 });
        let aubo = p.task_setup(PaperTask::AuboReach);
        assert_eq!(aubo.backend, Backend::PhysicsFree);
        assert_eq!(
            aubo.stop,
            StopRule::Consecutive {
                n: 10,
                threshold: 1.0
            }
        );
        assert_eq!(Backend::of_task_type("rapier.fetch_push"), Backend::Rapier);
        assert_eq!(Backend::of_task_type("mujoco.door_reach"), Backend::Mujoco);
        assert_eq!(
            Backend::of_task_type("aubo_reach_random"),
            Backend::PhysicsFree
        );
    }

    #[test]
    fn bad_setups_give_typed_errors() {
        let bad = |from: &str, to: &str| {
            assert!(PAPER_DATA_TOML.contains(from), "{from}");
            parse(&PAPER_DATA_TOML.replacen(from, to, 1))
        };
        let hidden = bad("hidden = [400, 300]", "hidden = []");
        assert!(
            matches!(hidden, Err(PaperDataError::Invalid(_))),
            "{hidden:?}"
        );
        let workers = bad(
            "workers_on = { AuboReach = 1 }",
            "workers_on = { AuboReach = 0 }",
        );
        assert!(matches!(workers, Err(PaperDataError::Invalid(_))));
        let population = bad("population = 30", "population = 0");
        assert!(matches!(population, Err(PaperDataError::Invalid(_))));
        let stop = bad("n = 10, threshold = 1.0", "n = 10, threshold = 1.5");
        assert!(matches!(stop, Err(PaperDataError::Invalid(_))));
        let backend = bad("backend = \"physics_free\"", "backend = \"bullet\"");
        assert!(matches!(backend, Err(PaperDataError::Parse(_))));
        let unknown = bad("[setup.tune]\n", "[setup.tune]\nelites = 1\n");
        assert!(matches!(unknown, Err(PaperDataError::Parse(_))));
        let missing = bad("test_source = \"as DDPG+HER\"\n", "");
        assert!(matches!(missing, Err(PaperDataError::Parse(_))));
    }
}
