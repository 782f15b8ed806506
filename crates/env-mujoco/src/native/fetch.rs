//! The Gymnasium-Robotics v4 Fetch tasks on MuJoCo's C library, written in Rust: the same
//! model files (from the installed `gymnasium_robotics` package), the same setup, reset,
//! action and observation, the same random draws (NumPy's generator), so a seed and a
//! sequence of actions give what the Python envs give — without the interpreter in the step.

use std::path::{Path, PathBuf};
use std::sync::{Arc, OnceLock};

use gadrl_core::{check_action, Env, EnvError, EnvSpec, Obs, RewardKind, Step};
use gadrl_tasks::{FetchKind, GoalRule};

use super::layout;
use super::{Data, Library, Model, NativeError, NumpyRandom};

/// Physics steps per env step.
const N_SUBSTEPS: usize = 20;
/// Steps before Gymnasium's time limit truncates an episode.
const MAX_STEPS: usize = 50;

/// What tells one Fetch task from another (the Python env's constructor arguments).
struct Params {
    file: &'static str,
    initial_qpos: &'static [(&'static str, &'static [f64])],
    has_object: bool,
    block_gripper: bool,
    gripper_extra_height: f64,
    target_in_the_air: bool,
    target_offset: [f64; 3],
    obj_range: f64,
    target_range: f64,
}

const ARM: [(&str, &[f64]); 3] = [
    ("robot0:slide0", &[0.405]),
    ("robot0:slide1", &[0.48]),
    ("robot0:slide2", &[0.0]),
];

fn params(kind: FetchKind) -> Params {
    const OBJECT: &[f64] = &[1.25, 0.53, 0.4, 1.0, 0.0, 0.0, 0.0];
    const REACH: [(&str, &[f64]); 3] = [
        ("robot0:slide0", &[0.4049]),
        ("robot0:slide1", &[0.48]),
        ("robot0:slide2", &[0.0]),
    ];
    const WITH_OBJECT: [(&str, &[f64]); 4] = [ARM[0], ARM[1], ARM[2], ("object0:joint", OBJECT)];
    const SLIDE: [(&str, &[f64]); 4] = [
        ("robot0:slide0", &[0.05]),
        ("robot0:slide1", &[0.48]),
        ("robot0:slide2", &[0.0]),
        ("object0:joint", &[1.7, 1.1, 0.41, 1.0, 0.0, 0.0, 0.0]),
    ];
    match kind {
        FetchKind::Reach => Params {
            file: "reach.xml",
            initial_qpos: &REACH,
            has_object: false,
            block_gripper: true,
            gripper_extra_height: 0.2,
            target_in_the_air: true,
            target_offset: [0.0; 3],
            obj_range: 0.15,
            target_range: 0.15,
        },
        FetchKind::Push => Params {
            file: "push.xml",
            initial_qpos: &WITH_OBJECT,
            has_object: true,
            block_gripper: true,
            gripper_extra_height: 0.0,
            target_in_the_air: false,
            target_offset: [0.0; 3],
            obj_range: 0.15,
            target_range: 0.15,
        },
        FetchKind::Slide => Params {
            file: "slide.xml",
            initial_qpos: &SLIDE,
            has_object: true,
            block_gripper: true,
            gripper_extra_height: -0.02,
            target_in_the_air: false,
            target_offset: [0.4, 0.0, 0.0],
            obj_range: 0.1,
            target_range: 0.3,
        },
        FetchKind::PickAndPlace => Params {
            file: "pick_and_place.xml",
            initial_qpos: &WITH_OBJECT,
            has_object: true,
            block_gripper: false,
            gripper_extra_height: 0.2,
            target_in_the_air: true,
            target_offset: [0.0; 3],
            obj_range: 0.15,
            target_range: 0.15,
        },
    }
}

/// The directory of gymnasium-robotics' Fetch models, for the interpreter `python` (looked up
/// once per process: every env of a run shares it).
pub fn fetch_assets(python: &str) -> Result<PathBuf, NativeError> {
    static ASSETS: OnceLock<Result<PathBuf, NativeError>> = OnceLock::new();
    ASSETS
        .get_or_init(|| {
            super::library::package_dir(python, "gymnasium_robotics")
                .map(|d| d.join("envs").join("assets").join("fetch"))
        })
        .clone()
}

/// Indices into the model the env reads every step.
struct Ids {
    grip: usize,
    object: Option<usize>,
    /// The object's free joint's first `qpos` index.
    object_qpos: Option<usize>,
    /// `(qpos, qvel)` index of the two finger joints, right then left (the last two robot
    /// joints, as the Python env's `robot_get_obs` takes them).
    fingers: [(usize, usize); 2],
    /// Each weld's `(mocap, body)`: the mocap re-based on the body before every action.
    welds: Vec<(usize, usize)>,
    /// Each finger actuator's `qpos` index when its control is relative to the joint (a biased
    /// actuator), `None` when the control is the action itself.
    relative_ctrl: Vec<Option<usize>>,
}

/// Each weld constraint's `(mocap, body)`, the mocap being whichever side has one.
fn welds_of(model: &Model) -> Vec<(usize, usize)> {
    let mocapid = model.body_mocapid();
    let (obj1, obj2) = (model.eq_obj1id(), model.eq_obj2id());
    (0..model.neq())
        .filter(|&k| model.eq_type()[k] == layout::EQ_WELD)
        .filter_map(|k| {
            let (a, b) = (obj1[k] as usize, obj2[k] as usize);
            match (mocapid[a], mocapid[b]) {
                (m, _) if m >= 0 => Some((m as usize, b)),
                (_, m) if m >= 0 => Some((m as usize, a)),
                _ => None,
            }
        })
        .collect()
}

/// A Fetch task stepped natively.
pub struct NativeFetchEnv {
    kind: FetchKind,
    params: Params,
    spec: EnvSpec,
    rule: GoalRule,
    data: Data,
    ids: Ids,
    initial_time: f64,
    initial_qpos: Vec<f64>,
    initial_qvel: Vec<f64>,
    initial_gripper_xpos: [f64; 3],
    height_offset: f64,
    rng: NumpyRandom,
    goal: [f64; 3],
    steps: usize,
    running: bool,
}

/// [`NativeFetchEnv::observation_f64`]: the observation, the achieved and the desired goal.
pub type ObservationF64 = (Vec<f64>, [f64; 3], [f64; 3]);

fn model_err(e: NativeError) -> EnvError {
    EnvError::Backend(e.to_string())
}

fn missing(what: &str, name: &str) -> EnvError {
    EnvError::Backend(format!("the Fetch model has no {what} `{name}`"))
}

/// The model, its mocap welds reset as `reset_mocap_welds` does (each weld's relative pose
/// the identity).
fn load_model(library: &'static Library, file: &Path) -> Result<Model, EnvError> {
    let mut model = Model::from_xml(library, file).map_err(model_err)?;
    let welds: Vec<usize> = (0..model.neq())
        .filter(|&i| model.eq_type()[i] == layout::EQ_WELD)
        .collect();
    let eq_data = model.eq_data_mut();
    for i in welds {
        eq_data[i * layout::NEQDATA..i * layout::NEQDATA + 7]
            .copy_from_slice(&[0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 1.0]);
    }
    Ok(model)
}

impl Ids {
    /// The sites, joints and actuators the env reads, by name.
    fn find(model: &Model, params: &Params) -> Result<Self, EnvError> {
        let site = |n: &str| model.site(n).ok_or_else(|| missing("site", n));
        let joint = |n: &str| model.joint(n).ok_or_else(|| missing("joint", n));
        let finger = |n: &str| -> Result<(usize, usize), EnvError> {
            let j = joint(n)?;
            Ok((
                model.jnt_qposadr()[j] as usize,
                model.jnt_dofadr()[j] as usize,
            ))
        };
        Ok(Ids {
            grip: site("robot0:grip")?,
            object: if params.has_object {
                Some(site("object0")?)
            } else {
                None
            },
            object_qpos: if params.has_object {
                let j = joint("object0:joint")?;
                Some(model.jnt_qposadr()[j] as usize)
            } else {
                None
            },
            fingers: [
                finger("robot0:r_gripper_finger_joint")?,
                finger("robot0:l_gripper_finger_joint")?,
            ],
            welds: welds_of(model),
            relative_ctrl: (0..model.nu().min(2))
                .map(|i| {
                    (model.actuator_biastype()[i] != 0).then(|| {
                        let joint = model.actuator_trnid()[2 * i] as usize;
                        model.jnt_qposadr()[joint] as usize
                    })
                })
                .collect(),
        })
    }
}

/// `_env_setup`: the initial joints, the welds (forward), the gripper moved into place by its
/// mocap body and let settle.
fn env_setup(data: &mut Data, model: &Model, ids: &Ids, params: &Params) -> Result<(), EnvError> {
    let mocap_body = model
        .body("robot0:mocap")
        .ok_or_else(|| missing("body", "robot0:mocap"))?;
    let mocap = usize::try_from(model.body_mocapid()[mocap_body])
        .map_err(|_| EnvError::Backend("robot0:mocap is not a mocap body".into()))?;
    for (name, value) in params.initial_qpos {
        let j = model.joint(name).ok_or_else(|| missing("joint", name))?;
        let adr = model.jnt_qposadr()[j] as usize;
        data.qpos_mut()[adr..adr + value.len()].copy_from_slice(value);
    }
    data.forward().map_err(model_err)?;
    data.forward().map_err(model_err)?;
    let grip = site_pos(data, ids.grip);
    let target = [
        -0.498 + grip[0],
        0.005 + grip[1],
        -0.431 + params.gripper_extra_height + grip[2],
    ];
    data.mocap_pos_mut()[3 * mocap..3 * mocap + 3].copy_from_slice(&target);
    data.mocap_quat_mut()[4 * mocap..4 * mocap + 4].copy_from_slice(&[1.0, 0.0, 1.0, 0.0]);
    for _ in 0..10 * N_SUBSTEPS {
        data.step().map_err(model_err)?;
    }
    Ok(())
}

impl NativeFetchEnv {
    /// Loads `kind`'s model from `assets` and sets it up as the Python env's constructor does.
    pub fn new(
        library: &'static Library,
        assets: &Path,
        kind: FetchKind,
        reward: RewardKind,
        name: &str,
    ) -> Result<Self, EnvError> {
        let params = params(kind);
        let model = Arc::new(load_model(library, &assets.join(params.file))?);
        let ids = Ids::find(&model, &params)?;
        let mut data = Data::new(model.clone()).map_err(model_err)?;
        env_setup(&mut data, &model, &ids, &params)?;
        let initial_gripper_xpos = site_pos(&data, ids.grip);
        let height_offset = ids.object.map_or(0.0, |o| site_pos(&data, o)[2]);
        Ok(Self {
            kind,
            spec: kind.spec(name.to_string()),
            rule: kind.goal_rule(reward),
            initial_time: data.time(),
            initial_qpos: data.qpos().to_vec(),
            initial_qvel: data.qvel().to_vec(),
            data,
            ids,
            params,
            initial_gripper_xpos,
            height_offset,
            rng: NumpyRandom::new(0),
            goal: [0.0; 3],
            steps: 0,
            running: false,
        })
    }

    /// The env step's duration: substeps × the physics timestep.
    fn dt(&self) -> f64 {
        N_SUBSTEPS as f64 * self.data.model().timestep()
    }

    /// `_reset_sim` and `_sample_goal`, drawing from the env's generator.
    fn reset_sim(&mut self) -> Result<(), EnvError> {
        self.data.reset().map_err(model_err)?;
        self.data.set_time(self.initial_time);
        self.data.qpos_mut().copy_from_slice(&self.initial_qpos);
        self.data.qvel_mut().copy_from_slice(&self.initial_qvel);
        if let Some(adr) = self.ids.object_qpos {
            let g = self.initial_gripper_xpos;
            let r = self.params.obj_range;
            let mut xy = [g[0], g[1]];
            while (xy[0] - g[0]).hypot(xy[1] - g[1]) < 0.1 {
                xy = [
                    g[0] + self.rng.uniform(-r, r),
                    g[1] + self.rng.uniform(-r, r),
                ];
            }
            self.data.qpos_mut()[adr..adr + 2].copy_from_slice(&xy);
        }
        self.data.forward().map_err(model_err)?;
        let g = self.initial_gripper_xpos;
        let r = self.params.target_range;
        let mut goal = [0.0; 3];
        for (k, v) in goal.iter_mut().enumerate() {
            *v = g[k] + self.rng.uniform(-r, r);
        }
        if self.params.has_object {
            for (v, o) in goal.iter_mut().zip(self.params.target_offset) {
                *v += o;
            }
            goal[2] = self.height_offset;
            if self.params.target_in_the_air && self.rng.random() < 0.5 {
                goal[2] += self.rng.uniform(0.0, 0.45);
            }
        }
        self.goal = goal;
        Ok(())
    }

    /// `_set_action`, `ctrl_set_action` and `mocap_set_action` for one (clipped) action.
    fn apply_action(&mut self, action: &[f64; 4]) {
        let grip = if self.params.block_gripper {
            [0.0, 0.0]
        } else {
            [action[3], action[3]]
        };
        for (i, relative) in self.ids.relative_ctrl.iter().enumerate() {
            let ctrl = match relative {
                None => grip[i],
                Some(q) => self.data.qpos()[*q] + grip[i],
            };
            self.data.ctrl_mut()[i] = ctrl;
        }
        // reset_mocap2body_xpos: each welded mocap on its body, then moved by the action.
        for &(mocap, body) in &self.ids.welds {
            let pos: [f64; 3] = self.data.xpos()[3 * body..3 * body + 3]
                .try_into()
                .unwrap_or_default();
            let quat: [f64; 4] = self.data.xquat()[4 * body..4 * body + 4]
                .try_into()
                .unwrap_or_default();
            self.data.mocap_pos_mut()[3 * mocap..3 * mocap + 3].copy_from_slice(&pos);
            self.data.mocap_quat_mut()[4 * mocap..4 * mocap + 4].copy_from_slice(&quat);
        }
        let rot = [1.0, 0.0, 1.0, 0.0];
        let nmocap = self.data.model().nmocap();
        for m in 0..nmocap {
            for (k, a) in action.iter().take(3).enumerate() {
                self.data.mocap_pos_mut()[3 * m + k] += a * 0.05;
            }
            for (k, r) in rot.iter().enumerate() {
                self.data.mocap_quat_mut()[4 * m + k] += r;
            }
        }
    }

    /// The observation in float64, as the Python env computes it: observation, achieved goal,
    /// desired goal.
    pub fn observation_f64(&self) -> Result<ObservationF64, EnvError> {
        let dt = self.dt();
        let qvel = self.data.qvel();
        let velocity = |jac: &[f64]| -> [f64; 3] {
            let nv = qvel.len();
            let mut v = [0.0; 3];
            for (r, out) in v.iter_mut().enumerate() {
                *out = jac[r * nv..(r + 1) * nv]
                    .iter()
                    .zip(qvel)
                    .map(|(a, b)| a * b)
                    .sum::<f64>()
                    * dt;
            }
            v
        };
        let grip_pos = site_pos(&self.data, self.ids.grip);
        let grip_velp = velocity(&self.data.jac_site(self.ids.grip).map_err(model_err)?.0);
        let [(qr, vr), (ql, vl)] = self.ids.fingers;
        let gripper_state = [self.data.qpos()[qr], self.data.qpos()[ql]];
        let gripper_vel = [qvel[vr] * dt, qvel[vl] * dt];
        let mut obs = Vec::with_capacity(25);
        obs.extend(grip_pos);
        let achieved = match self.ids.object {
            None => {
                obs.extend(gripper_state);
                grip_pos
            }
            Some(o) => {
                let pos = site_pos(&self.data, o);
                let xmat: [f64; 9] = self.data.site_xmat()[9 * o..9 * o + 9]
                    .try_into()
                    .unwrap_or_default();
                let (jacp, jacr) = self.data.jac_site(o).map_err(model_err)?;
                let mut velp = velocity(&jacp);
                let velr = velocity(&jacr);
                for k in 0..3 {
                    velp[k] -= grip_velp[k];
                }
                obs.extend(pos);
                obs.extend((0..3).map(|k| pos[k] - grip_pos[k]));
                obs.extend(gripper_state);
                obs.extend(mat2euler(&xmat));
                obs.extend(velp);
                obs.extend(velr);
                pos
            }
        };
        obs.extend(grip_velp);
        obs.extend(gripper_vel);
        Ok((obs, achieved, self.goal))
    }

    fn obs(&self) -> Result<Obs, EnvError> {
        let (observation, achieved, desired) = self.observation_f64()?;
        let f32s = |v: &[f64]| v.iter().map(|&x| x as f32).collect();
        Ok(Obs {
            observation: f32s(&observation),
            achieved_goal: f32s(&achieved),
            desired_goal: f32s(&desired),
        })
    }

    /// The task.
    pub fn kind(&self) -> FetchKind {
        self.kind
    }
}

fn site_pos(data: &Data, site: usize) -> [f64; 3] {
    let p = &data.site_xpos()[3 * site..3 * site + 3];
    [p[0], p[1], p[2]]
}

/// Gymnasium-Robotics' `rotations.mat2euler` of a row-major rotation matrix.
fn mat2euler(m: &[f64; 9]) -> [f64; 3] {
    let at = |r: usize, c: usize| m[3 * r + c];
    let cy = (at(2, 2) * at(2, 2) + at(1, 2) * at(1, 2)).sqrt();
    if cy > f64::EPSILON * 4.0 {
        [
            -at(1, 2).atan2(at(2, 2)),
            -(-at(0, 2)).atan2(cy),
            -at(0, 1).atan2(at(0, 0)),
        ]
    } else {
        [0.0, -(-at(0, 2)).atan2(cy), -(-at(1, 0)).atan2(at(1, 1))]
    }
}

impl Env for NativeFetchEnv {
    fn spec(&self) -> &EnvSpec {
        &self.spec
    }

    fn reset(&mut self, seed: Option<u64>) -> Result<Obs, EnvError> {
        if let Some(s) = seed {
            self.rng = NumpyRandom::new(s);
        }
        self.reset_sim()?;
        self.steps = 0;
        self.running = true;
        self.obs()
    }

    fn step(&mut self, action: &[f32]) -> Result<Step, EnvError> {
        check_action(&self.spec, action)?;
        if !self.running {
            return Err(EnvError::NotRunning);
        }
        let mut a = [0.0f64; 4];
        for (out, &v) in a.iter_mut().zip(action) {
            *out = f64::from(v).clamp(-1.0, 1.0);
        }
        self.apply_action(&a);
        for _ in 0..N_SUBSTEPS {
            self.data.step().map_err(model_err)?;
        }
        if self.params.block_gripper {
            let [(qr, _), (ql, _)] = self.ids.fingers;
            self.data.qpos_mut()[qr] = 0.0;
            self.data.qpos_mut()[ql] = 0.0;
            self.data.forward().map_err(model_err)?;
        }
        self.steps += 1;
        let truncated = self.steps >= MAX_STEPS;
        if truncated {
            self.running = false;
        }
        Ok(self.rule.step(self.obs()?, false, truncated))
    }

    fn compute_reward(&self, achieved: &[f32], desired: &[f32]) -> f32 {
        self.rule.reward(achieved, desired)
    }
}
