//! `rapier.door_reach` (the paper's DoorOpening) and `rapier.door_open`: the MuJoCo backend's
//! door tasks on rapier — spec, resets, goals, reward and success from `gadrl_tasks::door`,
//! physics from [`DoorScene`].

use gadrl_core::{Env, EnvError, EnvSpec, Obs, RewardKind, Step};
use gadrl_tasks::door::{self as spec, DoorStart, DoorTask, ACTION_DIM, HINGE_RANGE, OBS_DIM};
use gadrl_tasks::GoalTask;

use crate::door_scene::{DoorScene, DoorState, DT};

/// A door task on rapier.
pub struct RapierDoorEnv {
    task: DoorTask,
    /// Spec, goal rule, reset RNG, step count and truncation at T.
    goal_task: GoalTask,
    scene: DoorScene,
    /// Where episodes start.
    start: DoorStart,
    /// The target point fixed at reset.
    goal: [f32; 3],
    /// The clipped action, reused.
    action: [f32; ACTION_DIM],
}

impl RapierDoorEnv {
    /// The door task `task` with reward `reward`, its reset RNG seeded with `seed`, episodes
    /// starting far from the door; call [`Env::reset`] before stepping.
    pub fn new(task: DoorTask, reward: RewardKind, seed: u64) -> Self {
        let spec = task.spec(format!("rapier.{}", task.name()));
        let scene = DoorScene::new();
        let goal = scene.target_point();
        Self {
            task,
            goal_task: GoalTask::new(spec, task.rule(reward), seed),
            scene,
            start: DoorStart::Far,
            goal,
            action: [0.0; ACTION_DIM],
        }
    }

    /// The same env with episodes starting at `start`.
    pub fn with_start(self, start: DoorStart) -> Self {
        Self { start, ..self }
    }

    /// The hinge angle in radians.
    pub fn hinge_angle(&self) -> f32 {
        self.scene.hinge()
    }

    /// The world, for drawing and tests.
    pub fn scene(&self) -> &DoorScene {
        &self.scene
    }

    /// The target point fixed at reset.
    pub fn goal(&self) -> [f32; 3] {
        self.goal
    }

    /// Starts an episode at `state` in a fresh world (so an episode does not depend on the
    /// ones before it); the goal is the target point there.
    pub fn start(&mut self, state: &DoorState) -> Obs {
        self.scene = DoorScene::new();
        self.scene.start(state);
        self.goal = self.scene.target_point();
        let mut obs = Obs::default();
        self.observe_into(&mut obs);
        obs
    }

    /// The observation with this task's goals into `out`, reusing its buffers.
    fn observe_into(&self, out: &mut Obs) {
        self.scene.observation_into(&mut out.observation);
        out.achieved_goal.clear();
        out.desired_goal.clear();
        match self.task {
            DoorTask::Reach => {
                out.achieved_goal.extend_from_slice(&out.observation[..3]);
                out.desired_goal.extend_from_slice(&self.goal);
            }
            DoorTask::Open => {
                out.achieved_goal.push(self.scene.hinge());
                out.desired_goal.push(spec::OPEN_ANGLE);
            }
        }
    }

    /// The state a recorded observation shows: the end effector at `obs[0..3]` moving at
    /// `obs[18..21]`/dt, the hinge at minus the door's euler z (`obs[11]`, the door turns
    /// about −z) turning at minus `obs[17]`/dt.
    fn recorded_state(&self, obs: &Obs) -> Result<DoorState, EnvError> {
        let o = &obs.observation;
        if o.len() != OBS_DIM {
            return Err(EnvError::Unsupported(format!(
                "{}: a recorded reset needs {OBS_DIM} observation values, got {}",
                self.goal_task.spec.name,
                o.len()
            )));
        }
        let hinge = -o[11];
        if !(HINGE_RANGE.0 - 1e-3..=HINGE_RANGE.1 + 1e-3).contains(&hinge) {
            return Err(EnvError::Unsupported(format!(
                "{}: a recorded hinge angle of {hinge} rad is outside the hinge's range",
                self.goal_task.spec.name
            )));
        }
        Ok(DoorState {
            grip: [o[0], o[1], o[2]],
            grip_vel: [o[18] / DT, o[19] / DT, o[20] / DT],
            hinge,
            hinge_vel: -o[17] / DT,
        })
    }
}

impl Env for RapierDoorEnv {
    fn spec(&self) -> &EnvSpec {
        &self.goal_task.spec
    }

    fn reset(&mut self, seed: Option<u64>) -> Result<Obs, EnvError> {
        let start = spec::sample_start(self.goal_task.begin(seed), self.start);
        Ok(self.start(&DoorState {
            grip: start.grip,
            grip_vel: [0.0; 3],
            hinge: start.hinge,
            hinge_vel: 0.0,
        }))
    }

    fn reset_to(&mut self, recorded: &Obs) -> Result<Obs, EnvError> {
        let state = self.recorded_state(recorded)?;
        self.goal_task.begin(None);
        Ok(self.start(&state))
    }

    fn step(&mut self, action: &[f32]) -> Result<Step, EnvError> {
        let mut out = Step::default();
        self.step_into(action, &mut out)?;
        Ok(out)
    }

    fn step_into(&mut self, action: &[f32], out: &mut Step) -> Result<(), EnvError> {
        self.goal_task.clip_into(action, &mut self.action)?;
        self.scene.step(&self.action);
        self.observe_into(&mut out.obs);
        self.goal_task.finish_into(out);
        Ok(())
    }

    fn compute_reward(&self, achieved: &[f32], desired: &[f32]) -> f32 {
        self.goal_task.reward(achieved, desired)
    }

    fn scene(&self) -> Option<gadrl_core::Scene> {
        Some(gadrl_core::Scene {
            bodies: self.scene.physics().scene_bodies(),
            // The point by the handle (door_reach's goal; door_open's is the hinge angle).
            goal: (self.task == DoorTask::Reach).then_some(self.goal),
        })
    }
}

rapier_task!(
    RapierDoorReachConfig,
    "rapier.door_reach",
    RewardKind::Sparse,
    |c: &RapierDoorReachConfig, seed| Ok(RapierDoorEnv::new(DoorTask::Reach, c.reward, seed)),
    "`rapier.door_reach`: reach the target point near the door handle, on rapier (reward \
     sparse by default)."
);
rapier_task!(
    RapierDoorOpenConfig,
    "rapier.door_open",
    RewardKind::Sparse,
    |c: &RapierDoorOpenConfig, seed| Ok(
        RapierDoorEnv::new(DoorTask::Open, c.reward, seed).with_start(c.start)
    ),
    "`rapier.door_open`: push the door open to at least 0.35 rad, on rapier (reward sparse by \
     default).",
    "Where the gripper starts: `far` (default, about 0.3 m from the door: a random policy \
     never touches it) or `near` (7 cm in front of the handle, where exploration opens it)."
    start: DoorStart = DoorStart::Far
);
