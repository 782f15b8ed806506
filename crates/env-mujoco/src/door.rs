//! `mujoco.door_reach` (the paper's DoorOpening) and `mujoco.door_open`: an MJCF model of
//! this repository (`models/door.xml`) on either bridge ([`NativeDoor`], the default, or
//! `src/python/door.py` with the `mujoco` package: `PythonDoor`, feature `python`); goals,
//! reward and success from the shared spec (`gadrl_tasks::door`).

use gadrl_core::{Env, EnvError, EnvSpec, Obs, RewardKind, Step};
use gadrl_tasks::door::{self as spec, DoorStart, DoorTask};
use gadrl_tasks::GoalTask;

use crate::native::{Library, NativeDoor};
#[cfg(feature = "python")]
use crate::python::PythonDoor;
use crate::Bridge;

/// The door model.
pub const DOOR_XML: &str = include_str!("../models/door.xml");

/// What a door simulation (either bridge) reports after a reset or step: the observation, the
/// target point fixed at reset, and the hinge angle.
pub struct DoorReport {
    /// The task's observation (float64).
    pub observation: Vec<f64>,
    /// The target point.
    pub target: [f64; 3],
    /// The hinge angle, radians.
    pub hinge: f64,
}

/// Where the door is simulated.
enum DoorSim {
    Native(NativeDoor),
    #[cfg(feature = "python")]
    Python(PythonDoor),
}

impl DoorSim {
    fn reset(&mut self, hinge: f64, grip: &[f64; 3]) -> Result<DoorReport, EnvError> {
        match self {
            DoorSim::Native(sim) => sim.reset(hinge, grip),
            #[cfg(feature = "python")]
            DoorSim::Python(sim) => sim.reset(hinge, grip),
        }
    }

    fn step(&mut self, action: &[f64]) -> Result<DoorReport, EnvError> {
        match self {
            DoorSim::Native(sim) => sim.step(action),
            #[cfg(feature = "python")]
            DoorSim::Python(sim) => sim.step(action),
        }
    }

    fn hinge(&self) -> Result<f64, EnvError> {
        match self {
            DoorSim::Native(sim) => Ok(sim.hinge()),
            #[cfg(feature = "python")]
            DoorSim::Python(sim) => sim.hinge(),
        }
    }
}

/// A door task on MuJoCo.
pub struct DoorEnv {
    task: DoorTask,
    /// Spec, goal rule, reset RNG, step count and truncation at T.
    goal_task: GoalTask,
    sim: DoorSim,
    /// Where episodes start.
    start: DoorStart,
}

impl DoorEnv {
    /// The door task `task` on the config's default bridge (native: MuJoCo's C library, found
    /// through the interpreter `python`'s packages), its reset RNG seeded with `seed`.
    pub fn new(
        task: DoorTask,
        reward: RewardKind,
        python: &str,
        seed: u64,
    ) -> Result<Self, EnvError> {
        Self::on(Bridge::default(), task, reward, python, seed)
    }

    /// The bridge its steps run on.
    pub fn bridge(&self) -> Bridge {
        match self.sim {
            DoorSim::Native(_) => Bridge::Native,
            #[cfg(feature = "python")]
            DoorSim::Python(_) => Bridge::Python,
        }
    }

    /// The door task `task` on `bridge` (the native library, or the interpreter `python`).
    pub fn on(
        bridge: Bridge,
        task: DoorTask,
        reward: RewardKind,
        python: &str,
        seed: u64,
    ) -> Result<Self, EnvError> {
        let spec = task.spec(format!("mujoco.{}", task.name()));
        let sim = match bridge {
            Bridge::Native => {
                DoorSim::Native(NativeDoor::new(Library::for_env(python)?, DOOR_XML)?)
            }
            #[cfg(feature = "python")]
            Bridge::Python => DoorSim::Python(PythonDoor::new(python, DOOR_XML)?),
            #[cfg(not(feature = "python"))]
            Bridge::Python => return Err(crate::bridge::python_missing().into()),
        };
        Ok(Self {
            task,
            goal_task: GoalTask::new(spec, task.rule(reward), seed),
            sim,
            start: DoorStart::Far,
        })
    }

    /// The task's observation from what the simulation reports.
    fn obs(&self, r: DoorReport) -> Obs {
        let observation = r.observation.iter().map(|&v| v as f32).collect();
        let t = r.target;
        self.task.obs(
            observation,
            [t[0] as f32, t[1] as f32, t[2] as f32],
            r.hinge as f32,
        )
    }

    /// The same env with episodes starting at `start`.
    pub fn with_start(self, start: DoorStart) -> Self {
        Self { start, ..self }
    }

    /// The hinge angle in radians.
    pub fn hinge_angle(&self) -> Result<f32, EnvError> {
        self.sim.hinge().map(|a| a as f32)
    }
}

impl Env for DoorEnv {
    fn spec(&self) -> &EnvSpec {
        &self.goal_task.spec
    }

    fn reset(&mut self, seed: Option<u64>) -> Result<Obs, EnvError> {
        let start = spec::sample_start(self.goal_task.begin(seed), self.start);
        let report = self
            .sim
            .reset(f64::from(start.hinge), &start.grip.map(f64::from))?;
        Ok(self.obs(report))
    }

    fn step(&mut self, action: &[f32]) -> Result<Step, EnvError> {
        let action = self.goal_task.clipped(action)?;
        let action: Vec<f64> = action.iter().map(|&x| f64::from(x)).collect();
        let report = self.sim.step(&action)?;
        Ok(self.goal_task.finish(self.obs(report)))
    }

    fn compute_reward(&self, achieved: &[f32], desired: &[f32]) -> f32 {
        self.goal_task.reward(achieved, desired)
    }
}

mujoco_task!(
    MujocoDoorReachConfig,
    "mujoco.door_reach",
    RewardKind::Sparse,
    |reward, python: &str, c: &MujocoDoorReachConfig| DoorEnv::on(
        c.bridge,
        DoorTask::Reach,
        reward,
        python,
        0
    ),
    "`mujoco.door_reach`: reach the target point near the door handle (reward sparse by default)."
);
mujoco_task!(
    MujocoDoorOpenConfig,
    "mujoco.door_open",
    RewardKind::Sparse,
    |reward, python: &str, c: &MujocoDoorOpenConfig| {
        DoorEnv::on(c.bridge, DoorTask::Open, reward, python, 0).map(|env| env.with_start(c.start))
    },
    "`mujoco.door_open`: push the door open to at least 0.35 rad (reward sparse by default).",
    "Where the gripper starts: `far` (default, about 0.3 m from the door: a random policy \
     never touches it) or `near` (7 cm in front of the handle, where exploration opens it)."
    start: DoorStart = DoorStart::Far
);
