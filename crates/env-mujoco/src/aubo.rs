//! `mujoco.aubo_reach_dynamic`: the Aubo i5's four driven joints as an MJCF model of this
//! repository (`models/aubo_i5.xml`) stepped with the `mujoco` package by `src/aubo.py`;
//! start, goal, servo targets, reward and success from the shared spec
//! (`gadrl_tasks::aubo_reach_dynamic`), sampled from the Rust episode RNG. The observation
//! adds the joint velocities to the family's `[q, q − goal]`.

use gadrl_core::{Env, EnvError, EnvSpec, Obs, RewardKind, Step};
use gadrl_tasks::aubo::JOINTS;
use gadrl_tasks::aubo_reach_dynamic as spec;
use gadrl_tasks::GoalTask;
use pyo3::prelude::*;

use crate::mjcf::{read_vec, to_f64, MjcfSim, SimSource};

/// The arm model.
pub const AUBO_XML: &str = include_str!("../models/aubo_i5.xml");
const AUBO_SIM: SimSource = SimSource {
    code: include_str!("aubo.py"),
    file: c"aubo.py",
    module: c"gadrl_aubo",
    class: "Aubo",
};

/// Where the arm is simulated.
enum AuboSim {
    Python(MjcfSim),
    Native(crate::native::NativeAubo),
}

/// The joint names of the model, in the spec's order.
const JOINT_NAMES: [&str; JOINTS] = ["shoulder", "upper_arm", "forearm", "wrist1"];

/// Each of `v`'s first [`JOINTS`] values as f32.
fn f32s(v: &[f64]) -> [f32; JOINTS] {
    std::array::from_fn(|k| v.get(k).copied().unwrap_or(0.0) as f32)
}

impl AuboSim {
    fn call(
        &mut self,
        method: &str,
        values: &[f32],
    ) -> Result<([f32; JOINTS], [f32; JOINTS]), EnvError> {
        match self {
            AuboSim::Python(sim) => sim.call(method, (to_f64(values),), joints),
            AuboSim::Native(sim) => {
                let v: Vec<f64> = values.iter().map(|&x| f64::from(x)).collect();
                let (q, qvel) = if method == "reset" {
                    sim.reset(&v)?
                } else {
                    sim.step(&v)?
                };
                Ok((f32s(&q), f32s(&qvel)))
            }
        }
    }
}

/// `aubo_reach_dynamic` on MuJoCo.
pub struct AuboDynamicEnv {
    task: GoalTask,
    sim: AuboSim,
    q: [f32; JOINTS],
    qvel: [f32; JOINTS],
    goal: [f32; JOINTS],
}

/// The joint angles and velocities the simulator reports.
fn joints(out: &Bound<'_, PyAny>) -> Result<([f32; JOINTS], [f32; JOINTS]), EnvError> {
    let q = read_vec(out, "q", JOINTS)?;
    let qvel = read_vec(out, "qvel", JOINTS)?;
    Ok((
        std::array::from_fn(|k| q[k]),
        std::array::from_fn(|k| qvel[k]),
    ))
}

impl AuboDynamicEnv {
    /// The task on the config's default bridge (native: MuJoCo's C library, found through
    /// the interpreter `python`'s packages), its episode RNG seeded with `seed`.
    pub fn new(reward: RewardKind, python: &str, seed: u64) -> Result<Self, EnvError> {
        Self::on(crate::Bridge::default(), reward, python, seed)
    }

    /// The task on `bridge` (the native library, or the interpreter `python`).
    pub fn on(
        bridge: crate::Bridge,
        reward: RewardKind,
        python: &str,
        seed: u64,
    ) -> Result<Self, EnvError> {
        let sim = match bridge {
            crate::Bridge::Python => AuboSim::Python(MjcfSim::new(python, &AUBO_SIM, AUBO_XML)?),
            crate::Bridge::Native => {
                crate::python::ensure_ready(python).map_err(EnvError::Backend)?;
                let library = crate::native::Library::get(python)
                    .map_err(|e| EnvError::Backend(e.to_string()))?;
                AuboSim::Native(crate::native::NativeAubo::new(
                    library,
                    AUBO_XML,
                    &JOINT_NAMES,
                )?)
            }
        };
        Ok(Self {
            task: GoalTask::new(
                spec::spec(format!("mujoco.{}", spec::NAME)),
                spec::rule(reward),
                seed,
            ),
            sim,
            q: [0.0; JOINTS],
            qvel: [0.0; JOINTS],
            goal: [0.0; JOINTS],
        })
    }

    /// The joint velocities (rad/s) after the last reset or step.
    pub fn joint_velocities(&self) -> [f32; JOINTS] {
        self.qvel
    }
}

impl Env for AuboDynamicEnv {
    fn spec(&self) -> &EnvSpec {
        &self.task.spec
    }

    fn reset(&mut self, seed: Option<u64>) -> Result<Obs, EnvError> {
        let (start, goal) = spec::sample_episode(self.task.begin(seed));
        (self.q, self.qvel) = self.sim.call("reset", &start)?;
        self.goal = goal;
        Ok(spec::observation(&self.q, &self.qvel, &self.goal))
    }

    fn step(&mut self, action: &[f32]) -> Result<Step, EnvError> {
        let action = self.task.clipped(action)?;
        let targets = spec::servo_targets(&self.q, &action);
        (self.q, self.qvel) = self.sim.call("step", &targets)?;
        let obs = spec::observation(&self.q, &self.qvel, &self.goal);
        Ok(self.task.finish(obs))
    }

    fn compute_reward(&self, achieved: &[f32], desired: &[f32]) -> f32 {
        self.task.reward(achieved, desired)
    }
}

mujoco_task!(
    MujocoAuboReachDynamicConfig,
    "mujoco.aubo_reach_dynamic",
    spec::DEFAULT_REWARD,
    |reward, python: &str, c: &MujocoAuboReachDynamicConfig| AuboDynamicEnv::on(
        c.bridge, reward, python, 0
    )
    .map(|e| Box::new(e) as Box<dyn gadrl_core::Env>),
    "`mujoco.aubo_reach_dynamic`: reach a random joint goal with the servo-driven Aubo i5 arm (reward dense by default)."
);
