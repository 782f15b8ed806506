//! `rapier.fetch_reach`, `rapier.fetch_push`, `rapier.fetch_slide`,
//! `rapier.fetch_pick_and_place`: the Gymnasium-Robotics v4 Fetch tasks on rapier — layouts,
//! sampling, observations, reward and success from `gadrl_tasks`, physics from
//! [`FetchScene`].

use gadrl_core::{Env, EnvError, EnvSpec, Obs, RewardKind, Step};
use gadrl_tasks::fetch::ACTION_DIM;
use gadrl_tasks::{FetchKind, GoalTask};

use crate::fetch_scene::{FetchScene, FetchStart};

/// A Fetch task on rapier.
pub struct RapierFetchEnv {
    kind: FetchKind,
    /// Spec, goal rule, reset RNG, step count and truncation at T.
    task: GoalTask,
    scene: FetchScene,
    goal: [f32; 3],
    /// The clipped action, reused.
    action: [f32; ACTION_DIM],
}

impl RapierFetchEnv {
    /// The task `kind` with reward `reward`, its reset RNG seeded with `seed`; call
    /// [`Env::reset`] before stepping.
    pub fn new(kind: FetchKind, reward: RewardKind, seed: u64) -> Self {
        let spec = kind.spec(format!("rapier.{}", kind.name()));
        Self {
            kind,
            task: GoalTask::new(spec, kind.goal_rule(reward), seed),
            scene: FetchScene::new(kind),
            goal: kind.layout().initial_grip,
            action: [0.0; ACTION_DIM],
        }
    }

    /// The world, for drawing and tests.
    pub fn scene(&self) -> &FetchScene {
        &self.scene
    }

    /// The current goal.
    pub fn goal(&self) -> [f32; 3] {
        self.goal
    }

    /// Starts an episode at `start` (gripper, fingers, object pose, goal); the reset RNG's
    /// stream goes on.
    pub fn start(&mut self, start: &FetchStart) -> Obs {
        self.task.begin(None);
        self.place(start)
    }

    fn place(&mut self, start: &FetchStart) -> Obs {
        self.scene.start(start);
        self.goal = start.goal;
        self.observe()
    }

    fn observe(&self) -> Obs {
        let mut obs = Obs::default();
        self.kind
            .observation_into(&self.scene.state(), &self.goal, &mut obs);
        obs
    }

    /// The start a recorded observation shows (the object at rest: gymnasium's resets place
    /// it so).
    fn recorded_start(&self, obs: &Obs) -> Result<FetchStart, EnvError> {
        let state = self
            .kind
            .state_of(&obs.observation)
            .filter(|_| obs.desired_goal.len() == 3)
            .ok_or_else(|| {
                EnvError::Unsupported(format!(
                    "{}: a recorded reset needs {} observation values and a 3-wide goal, got {} and {}",
                    self.task.spec.name,
                    self.kind.obs_dim(),
                    obs.observation.len(),
                    obs.desired_goal.len()
                ))
            })?;
        let g = &obs.desired_goal;
        Ok(FetchStart {
            grip: state.grip_pos,
            grip_vel: state.grip_velp,
            fingers: state.fingers,
            object: state.object.map(|o| (o.pos, o.euler)),
            goal: [g[0], g[1], g[2]],
        })
    }
}

impl Env for RapierFetchEnv {
    fn spec(&self) -> &EnvSpec {
        &self.task.spec
    }

    fn reset(&mut self, seed: Option<u64>) -> Result<Obs, EnvError> {
        let layout = self.kind.layout();
        let rng = self.task.begin(seed);
        // Gymnasium's order: the object's start, then the goal.
        let object = layout
            .sample_object_xy(rng)
            .zip(layout.object_height)
            .map(|([x, y], z)| ([x, y, z], [0.0; 3]));
        let goal = layout.sample_goal(rng);
        Ok(self.place(&FetchStart {
            grip: layout.initial_grip,
            grip_vel: [0.0; 3],
            fingers: [0.0; 2],
            object,
            goal,
        }))
    }

    fn reset_to(&mut self, recorded: &Obs) -> Result<Obs, EnvError> {
        let start = self.recorded_start(recorded)?;
        Ok(self.start(&start))
    }

    fn step(&mut self, action: &[f32]) -> Result<Step, EnvError> {
        let mut out = Step::default();
        self.step_into(action, &mut out)?;
        Ok(out)
    }

    fn step_into(&mut self, action: &[f32], out: &mut Step) -> Result<(), EnvError> {
        self.task.clip_into(action, &mut self.action)?;
        self.scene.step(&self.action);
        self.kind
            .observation_into(&self.scene.state(), &self.goal, &mut out.obs);
        self.task.finish_into(out);
        Ok(())
    }

    fn compute_reward(&self, achieved: &[f32], desired: &[f32]) -> f32 {
        self.task.reward(achieved, desired)
    }

    fn scene(&self) -> Option<gadrl_core::Scene> {
        Some(gadrl_core::Scene {
            bodies: self.scene.physics().scene_bodies(),
            goal: Some(self.goal),
        })
    }
}

rapier_task!(
    RapierFetchReachConfig,
    "rapier.fetch_reach",
    RewardKind::Sparse,
    |c: &RapierFetchReachConfig, seed| Ok(RapierFetchEnv::new(FetchKind::Reach, c.reward, seed)),
    "`rapier.fetch_reach`: FetchReach-v4 on rapier (reward sparse by default)."
);
rapier_task!(
    RapierFetchPushConfig,
    "rapier.fetch_push",
    RewardKind::Sparse,
    |c: &RapierFetchPushConfig, seed| Ok(RapierFetchEnv::new(FetchKind::Push, c.reward, seed)),
    "`rapier.fetch_push`: FetchPush-v4 on rapier (reward sparse by default)."
);
rapier_task!(
    RapierFetchSlideConfig,
    "rapier.fetch_slide",
    RewardKind::Sparse,
    |c: &RapierFetchSlideConfig, seed| Ok(RapierFetchEnv::new(FetchKind::Slide, c.reward, seed)),
    "`rapier.fetch_slide`: FetchSlide-v4 on rapier (reward sparse by default)."
);
rapier_task!(
    RapierFetchPickAndPlaceConfig,
    "rapier.fetch_pick_and_place",
    RewardKind::Sparse,
    |c: &RapierFetchPickAndPlaceConfig, seed| Ok(RapierFetchEnv::new(
        FetchKind::PickAndPlace,
        c.reward,
        seed
    )),
    "`rapier.fetch_pick_and_place`: FetchPickAndPlace-v4 on rapier (reward sparse by default)."
);
