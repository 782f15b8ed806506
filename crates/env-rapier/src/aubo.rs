//! `rapier.aubo_reach_dynamic`: the servo-driven Aubo i5 reaching a random joint goal on
//! rapier — start, goal, servo targets, observation, reward and success from
//! `gadrl_tasks::aubo_reach_dynamic`, the arm from [`AuboScene`].

use gadrl_core::{Env, EnvError, EnvSpec, Obs, RewardKind, Step};
use gadrl_tasks::aubo::{self, JOINTS};
use gadrl_tasks::aubo_reach_dynamic::{self as spec, DT, OBS_DIM};
use gadrl_tasks::GoalTask;

use crate::aubo_scene::AuboScene;

/// `aubo_reach_dynamic` on rapier.
pub struct RapierAuboReachDynamicEnv {
    /// Spec, goal rule, reset RNG, step count and truncation at T.
    task: GoalTask,
    scene: AuboScene,
    q: [f32; JOINTS],
    qvel: [f32; JOINTS],
    goal: [f32; JOINTS],
    /// The clipped action, reused.
    action: [f32; JOINTS],
}

impl RapierAuboReachDynamicEnv {
    /// The task with reward `reward`, its episode RNG seeded with `seed`; call [`Env::reset`]
    /// before stepping.
    pub fn new(reward: RewardKind, seed: u64) -> Self {
        Self {
            task: GoalTask::new(
                spec::spec(format!("rapier.{}", spec::NAME)),
                spec::rule(reward),
                seed,
            ),
            scene: AuboScene::new(),
            q: [0.0; JOINTS],
            qvel: [0.0; JOINTS],
            goal: [0.0; JOINTS],
            action: [0.0; JOINTS],
        }
    }

    /// The joint velocities (rad/s) after the last reset or step.
    pub fn joint_velocities(&self) -> [f32; JOINTS] {
        self.qvel
    }

    /// The current goal.
    pub fn goal(&self) -> [f32; JOINTS] {
        self.goal
    }

    /// The arm, for drawing and tests.
    pub fn scene(&self) -> &AuboScene {
        &self.scene
    }

    /// Starts an episode in a fresh world (so an episode does not depend on the ones before
    /// it) at angles `q` and velocities `qvel` with goal `goal`.
    pub fn start(&mut self, q: [f32; JOINTS], qvel: [f32; JOINTS], goal: [f32; JOINTS]) -> Obs {
        self.scene = AuboScene::new();
        self.scene.set_state(&q, &qvel);
        (self.q, self.qvel) = self.scene.joints();
        self.goal = goal;
        let mut obs = Obs::default();
        self.observe_into(&mut obs);
        obs
    }

    /// `[q, q − goal, q̇·dt]` into `out`, reusing its buffers.
    fn observe_into(&self, out: &mut Obs) {
        aubo::observation_into(&self.q, &self.goal, out);
        out.observation.extend(self.qvel.iter().map(|v| v * DT));
    }
}

impl Env for RapierAuboReachDynamicEnv {
    fn spec(&self) -> &EnvSpec {
        &self.task.spec
    }

    fn reset(&mut self, seed: Option<u64>) -> Result<Obs, EnvError> {
        let (start, goal) = spec::sample_episode(self.task.begin(seed));
        Ok(self.start(start, [0.0; JOINTS], goal))
    }

    /// Starts from a recorded observation: q from `obs[0..4]`, the goal q − `obs[4..8]`, the
    /// velocities `obs[8..12]`/dt.
    fn reset_to(&mut self, recorded: &Obs) -> Result<Obs, EnvError> {
        let o = &recorded.observation;
        if o.len() != OBS_DIM {
            return Err(EnvError::Unsupported(format!(
                "{}: a recorded reset needs {OBS_DIM} observation values, got {}",
                self.task.spec.name,
                o.len()
            )));
        }
        let q: [f32; JOINTS] = std::array::from_fn(|k| o[k]);
        let goal = std::array::from_fn(|k| q[k] - o[JOINTS + k]);
        let qvel = std::array::from_fn(|k| o[2 * JOINTS + k] / DT);
        self.task.begin(None);
        Ok(self.start(q, qvel, goal))
    }

    fn step(&mut self, action: &[f32]) -> Result<Step, EnvError> {
        let mut out = Step::default();
        self.step_into(action, &mut out)?;
        Ok(out)
    }

    fn step_into(&mut self, action: &[f32], out: &mut Step) -> Result<(), EnvError> {
        self.task.clip_into(action, &mut self.action)?;
        let targets = spec::servo_targets(&self.q, &self.action);
        self.scene.step(&targets);
        (self.q, self.qvel) = self.scene.joints();
        self.observe_into(&mut out.obs);
        self.task.finish_into(out);
        Ok(())
    }

    fn compute_reward(&self, achieved: &[f32], desired: &[f32]) -> f32 {
        self.task.reward(achieved, desired)
    }

    fn scene(&self) -> Option<gadrl_core::Scene> {
        // The goal is in joint space: no point to mark.
        Some(gadrl_core::Scene {
            bodies: self.scene.physics().scene_bodies(),
            goal: None,
        })
    }
}

rapier_task!(
    RapierAuboReachDynamicConfig,
    "rapier.aubo_reach_dynamic",
    spec::DEFAULT_REWARD,
    |c: &RapierAuboReachDynamicConfig, seed| Ok(RapierAuboReachDynamicEnv::new(c.reward, seed)),
    "`rapier.aubo_reach_dynamic`: reach a random joint goal with the servo-driven Aubo i5 arm, \
     on rapier (reward dense by default)."
);
