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

/// `aubo_reach_dynamic` on MuJoCo.
pub struct AuboDynamicEnv {
    task: GoalTask,
    sim: MjcfSim,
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
    /// The task in the interpreter `python`, its episode RNG seeded with `seed`.
    pub fn new(reward: RewardKind, python: &str, seed: u64) -> Result<Self, EnvError> {
        Ok(Self {
            task: GoalTask::new(
                spec::spec(format!("mujoco.{}", spec::NAME)),
                spec::rule(reward),
                seed,
            ),
            sim: MjcfSim::new(python, &AUBO_SIM, AUBO_XML)?,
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
        (self.q, self.qvel) = self.sim.call("reset", (to_f64(&start),), joints)?;
        self.goal = goal;
        Ok(spec::observation(&self.q, &self.qvel, &self.goal))
    }

    fn step(&mut self, action: &[f32]) -> Result<Step, EnvError> {
        let action = self.task.clipped(action)?;
        let targets = spec::servo_targets(&self.q, &action);
        (self.q, self.qvel) = self.sim.call("step", (to_f64(&targets),), joints)?;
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
    |reward, python: &str, _| AuboDynamicEnv::new(reward, python, 0)
        .map(|e| Box::new(e) as Box<dyn gadrl_core::Env>),
    "`mujoco.aubo_reach_dynamic`: reach a random joint goal with the servo-driven Aubo i5 arm (reward dense by default)."
);

/// Through the interpreter only: nothing more to check.
impl crate::config::BridgeCheck for MujocoAuboReachDynamicConfig {}
