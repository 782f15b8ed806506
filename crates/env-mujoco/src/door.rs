//! `mujoco.door_reach` (the paper's DoorOpening) and `mujoco.door_open`: an MJCF model of
//! this repository (`models/door.xml`) stepped with the `mujoco` package by `src/door.py`;
//! goals, reward and success from the shared spec (`gadrl_tasks::door`).

use gadrl_core::{Env, EnvError, EnvSpec, Obs, RewardKind, Step};
use gadrl_tasks::door::{self as spec, DoorStart, DoorTask, OBS_DIM};
use gadrl_tasks::GoalTask;
use pyo3::prelude::*;

use crate::mjcf::{read_f32, read_vec, to_f64, MjcfSim, SimSource};

/// The door model.
pub const DOOR_XML: &str = include_str!("../models/door.xml");
const DOOR_SIM: SimSource = SimSource {
    code: include_str!("door.py"),
    file: c"door.py",
    module: c"gadrl_door",
    class: "Door",
};

/// Where the door is simulated.
enum DoorSim {
    Python(MjcfSim),
    Native(crate::native::NativeDoor),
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
        Self::on(crate::Bridge::default(), task, reward, python, seed)
    }

    /// The bridge its steps run on.
    pub fn bridge(&self) -> crate::Bridge {
        match self.sim {
            DoorSim::Python(_) => crate::Bridge::Python,
            DoorSim::Native(_) => crate::Bridge::Native,
        }
    }

    /// The door task `task` on `bridge` (the native library, or the interpreter `python`).
    pub fn on(
        bridge: crate::Bridge,
        task: DoorTask,
        reward: RewardKind,
        python: &str,
        seed: u64,
    ) -> Result<Self, EnvError> {
        let spec = task.spec(format!("mujoco.{}", task.name()));
        let sim = match bridge {
            crate::Bridge::Python => DoorSim::Python(MjcfSim::new(python, &DOOR_SIM, DOOR_XML)?),
            crate::Bridge::Native => {
                crate::python::ensure_ready(python).map_err(EnvError::Backend)?;
                let library = crate::native::Library::get(python)
                    .map_err(|e| EnvError::Backend(e.to_string()))?;
                DoorSim::Native(crate::native::NativeDoor::new(library, DOOR_XML)?)
            }
        };
        Ok(Self {
            task,
            goal_task: GoalTask::new(spec, task.rule(reward), seed),
            sim,
            start: DoorStart::Far,
        })
    }

    fn native_obs(&self, r: crate::native::DoorReport) -> Obs {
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
        match &self.sim {
            DoorSim::Python(sim) => sim.call("hinge_angle", (), |v| {
                v.extract::<f64>()
                    .map(|a| a as f32)
                    .map_err(crate::convert::backend)
            }),
            DoorSim::Native(sim) => Ok(sim.hinge() as f32),
        }
    }

    fn read(&self, out: &Bound<'_, PyAny>) -> Result<Obs, EnvError> {
        let observation = read_vec(out, "observation", OBS_DIM)?;
        let target = read_vec(out, "target", 3)?;
        let hinge = read_f32(out, "hinge")?;
        Ok(self
            .task
            .obs(observation, [target[0], target[1], target[2]], hinge))
    }
}

impl Env for DoorEnv {
    fn spec(&self) -> &EnvSpec {
        &self.goal_task.spec
    }

    fn reset(&mut self, seed: Option<u64>) -> Result<Obs, EnvError> {
        let start = spec::sample_start(self.goal_task.begin(seed), self.start);
        let grip: Vec<f64> = start.grip.iter().map(|&x| f64::from(x)).collect();
        if let DoorSim::Native(sim) = &mut self.sim {
            let report = sim.reset(f64::from(start.hinge), &[grip[0], grip[1], grip[2]])?;
            return Ok(self.native_obs(report));
        }
        match &self.sim {
            DoorSim::Python(sim) => sim.call("reset", (f64::from(start.hinge), grip), |out| {
                self.read(out)
            }),
            DoorSim::Native(_) => Err(EnvError::Backend("the native door was reset above".into())),
        }
    }

    fn step(&mut self, action: &[f32]) -> Result<Step, EnvError> {
        let action = self.goal_task.clipped(action)?;
        let obs = if let DoorSim::Native(sim) = &mut self.sim {
            let report = sim.step(&to_f64(&action))?;
            self.native_obs(report)
        } else {
            match &self.sim {
                DoorSim::Python(sim) => {
                    sim.call("step", (to_f64(&action),), |out| self.read(out))?
                }
                DoorSim::Native(_) => {
                    return Err(EnvError::Backend(
                        "the native door was stepped above".into(),
                    ))
                }
            }
        };
        Ok(self.goal_task.finish(obs))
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
    )
    .map(|e| Box::new(e) as Box<dyn gadrl_core::Env>),
    "`mujoco.door_reach`: reach the target point near the door handle (reward sparse by default)."
);
mujoco_task!(
    MujocoDoorOpenConfig,
    "mujoco.door_open",
    RewardKind::Sparse,
    |reward, python: &str, c: &MujocoDoorOpenConfig| {
        DoorEnv::on(c.bridge, DoorTask::Open, reward, python, 0)
            .map(|env| Box::new(env.with_start(c.start)) as Box<dyn gadrl_core::Env>)
    },
    "`mujoco.door_open`: push the door open to at least 0.35 rad (reward sparse by default).",
    "Where the gripper starts: `far` (default, about 0.3 m from the door: a random policy \
     never touches it) or `near` (7 cm in front of the handle, where exploration opens it)."
    start: DoorStart = DoorStart::Far
);
