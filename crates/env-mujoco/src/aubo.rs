//! `mujoco.aubo_reach_dynamic`: the Aubo i5's four driven joints as an MJCF model of this
//! repository (`models/aubo_i5.xml`) on either bridge ([`NativeAubo`], the default, or
//! `src/python/aubo.py` with the `mujoco` package: `PythonAubo`, feature `python`); start,
//! goal, servo targets, reward and success from the shared spec
//! (`gadrl_tasks::aubo_reach_dynamic`), sampled from the Rust episode RNG. The observation adds
//! the joint velocities to the family's `[q, q − goal]`.

use gadrl_core::{Env, EnvError, EnvSpec, Obs, RewardKind, Step};
use gadrl_tasks::aubo::JOINTS;
use gadrl_tasks::aubo_reach_dynamic as spec;
use gadrl_tasks::GoalTask;

use crate::native::{Library, NativeAubo};
#[cfg(feature = "python")]
use crate::python::PythonAubo;
use crate::Bridge;

/// The arm model.
pub const AUBO_XML: &str = include_str!("../models/aubo_i5.xml");

/// The joint names of the model, in the spec's order (`aubo.py` names them too).
const JOINT_NAMES: [&str; JOINTS] = ["shoulder", "upper_arm", "forearm", "wrist1"];

/// Where the arm is simulated.
enum AuboSim {
    Native(NativeAubo),
    #[cfg(feature = "python")]
    Python(PythonAubo),
}

/// Each of `v`'s first [`JOINTS`] values as f32.
fn f32s(v: &[f64]) -> [f32; JOINTS] {
    std::array::from_fn(|k| v.get(k).copied().unwrap_or(0.0) as f32)
}

/// The joint angles and velocities a simulation reports.
type JointState = (Vec<f64>, Vec<f64>);

impl AuboSim {
    /// Starts at joint angles `q`, the servos holding them.
    fn reset(&mut self, q: &[f64]) -> Result<JointState, EnvError> {
        match self {
            AuboSim::Native(sim) => sim.reset(q),
            #[cfg(feature = "python")]
            AuboSim::Python(sim) => sim.reset(q),
        }
    }

    /// One env step towards the servo targets `target`.
    fn step(&mut self, target: &[f64]) -> Result<JointState, EnvError> {
        match self {
            AuboSim::Native(sim) => sim.step(target),
            #[cfg(feature = "python")]
            AuboSim::Python(sim) => sim.step(target),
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

impl AuboDynamicEnv {
    /// The task on the config's default bridge (native: MuJoCo's C library, found through
    /// the interpreter `python`'s packages), its episode RNG seeded with `seed`.
    pub fn new(reward: RewardKind, python: &str, seed: u64) -> Result<Self, EnvError> {
        Self::on(Bridge::default(), reward, python, seed)
    }

    /// The task on `bridge` (the native library, or the interpreter `python`).
    pub fn on(
        bridge: Bridge,
        reward: RewardKind,
        python: &str,
        seed: u64,
    ) -> Result<Self, EnvError> {
        let sim = match bridge {
            Bridge::Native => AuboSim::Native(NativeAubo::new(
                Library::for_env(python)?,
                AUBO_XML,
                &JOINT_NAMES,
            )?),
            #[cfg(feature = "python")]
            Bridge::Python => AuboSim::Python(PythonAubo::new(python, AUBO_XML)?),
            #[cfg(not(feature = "python"))]
            Bridge::Python => return Err(crate::bridge::python_missing().into()),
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

    /// The bridge its steps run on.
    pub fn bridge(&self) -> Bridge {
        match self.sim {
            AuboSim::Native(_) => Bridge::Native,
            #[cfg(feature = "python")]
            AuboSim::Python(_) => Bridge::Python,
        }
    }

    /// Keeps the joint angles and velocities the simulation reported.
    fn keep(&mut self, (q, qvel): JointState) {
        self.q = f32s(&q);
        self.qvel = f32s(&qvel);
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
        let state = self.sim.reset(&start.map(f64::from))?;
        self.keep(state);
        self.goal = goal;
        Ok(spec::observation(&self.q, &self.qvel, &self.goal))
    }

    fn step(&mut self, action: &[f32]) -> Result<Step, EnvError> {
        let action = self.task.clipped(action)?;
        let targets = spec::servo_targets(&self.q, &action);
        let state = self.sim.step(&targets.map(f64::from))?;
        self.keep(state);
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
    ),
    "`mujoco.aubo_reach_dynamic`: reach a random joint goal with the servo-driven Aubo i5 arm (reward dense by default)."
);
