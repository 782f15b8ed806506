//! A MuJoCo model and its simulation state, owned and stepped from Rust.

use std::ffi::{c_char, CString};
use std::path::Path;
use std::sync::Arc;

use super::handlers::guarded;
use super::layout;
use super::library::{Library, ModelData, NativeError};

const _: () = assert!(
    layout::MJTNUM_SIZE == 8,
    "MuJoCo must be built with doubles"
);

/// A loaded model (`mjModel`).
pub struct Model {
    library: &'static Library,
    raw: *mut std::ffi::c_void,
}

// SAFETY: an mjModel is read-only once loaded; MuJoCo's functions take it as `const`.
unsafe impl Send for Model {}
// SAFETY: as above: nothing writes a model after loading.
unsafe impl Sync for Model {}

impl Model {
    /// Loads the MJCF file at `path`.
    pub fn from_xml(library: &'static Library, path: &Path) -> Result<Self, NativeError> {
        let shown = path.display().to_string();
        let c_path =
            CString::new(path.as_os_str().as_encoded_bytes()).map_err(|_| NativeError::Model {
                path: shown.clone(),
                message: "the path holds a NUL byte".into(),
            })?;
        let mut error = vec![0 as c_char; 1000];
        // The loader catches its own errors (it returns null with the message); guarded all
        // the same, so that none can end the process.
        let raw = guarded("mj_loadXML", || {
            // SAFETY: a NUL-terminated path, no VFS, an error buffer of the length given.
            unsafe {
                (library.load_xml)(
                    c_path.as_ptr(),
                    std::ptr::null(),
                    error.as_mut_ptr(),
                    error.len() as i32,
                )
            }
        })?;
        if raw.is_null() {
            // SAFETY: MuJoCo wrote a NUL-terminated message into the buffer.
            let message = unsafe { std::ffi::CStr::from_ptr(error.as_ptr()) }
                .to_string_lossy()
                .into_owned();
            return Err(NativeError::Model {
                path: shown,
                message,
            });
        }
        Ok(Self { library, raw })
    }

    /// Loads an MJCF model given as text (through a temporary file, removed after).
    pub fn from_xml_text(library: &'static Library, xml: &str) -> Result<Self, NativeError> {
        use std::sync::atomic::{AtomicU64, Ordering};
        static NEXT: AtomicU64 = AtomicU64::new(0);
        let path = std::env::temp_dir().join(format!(
            "gadrl-model-{}-{}.xml",
            std::process::id(),
            NEXT.fetch_add(1, Ordering::Relaxed)
        ));
        let written = std::fs::OpenOptions::new()
            .write(true)
            .create_new(true)
            .open(&path)
            .and_then(|mut f| std::io::Write::write_all(&mut f, xml.as_bytes()));
        if let Err(e) = written {
            return Err(NativeError::Model {
                path: path.display().to_string(),
                message: format!("cannot write the model to a temporary file: {e}"),
            });
        }
        let model = Self::from_xml(library, &path);
        let _ = std::fs::remove_file(&path);
        model
    }

    fn ints(&self, offset: usize, len: usize) -> &[i32] {
        // SAFETY: `offset` is that of an int* field of mjModel whose array holds `len` values
        // for this model (layout.rs, mjmodel.h's sizes).
        unsafe {
            let ptr = *(self.raw.cast::<u8>().add(offset).cast::<*const i32>());
            std::slice::from_raw_parts(ptr, len)
        }
    }

    fn int(&self, offset: usize) -> usize {
        // SAFETY: `offset` is the offset of an int field of mjModel (layout.rs).
        let v = unsafe { *(self.raw.cast::<u8>().add(offset).cast::<i32>()) };
        v.max(0) as usize
    }

    /// Position coordinates (`nq`).
    pub fn nq(&self) -> usize {
        self.int(layout::MODEL_NQ)
    }

    /// Degrees of freedom (`nv`).
    pub fn nv(&self) -> usize {
        self.int(layout::MODEL_NV)
    }

    /// Actuators (`nu`).
    pub fn nu(&self) -> usize {
        self.int(layout::MODEL_NU)
    }

    /// Bodies (`nbody`).
    pub fn nbody(&self) -> usize {
        self.int(layout::MODEL_NBODY)
    }

    /// Mocap bodies (`nmocap`).
    pub fn nmocap(&self) -> usize {
        self.int(layout::MODEL_NMOCAP)
    }

    /// Sites (`nsite`).
    pub fn nsite(&self) -> usize {
        self.int(layout::MODEL_NSITE)
    }

    /// Joints (`njnt`).
    pub fn njnt(&self) -> usize {
        self.int(layout::MODEL_NJNT)
    }

    /// Equality constraints (`neq`).
    pub fn neq(&self) -> usize {
        self.int(layout::MODEL_NEQ)
    }

    /// Actuator activations (`na`).
    pub fn na(&self) -> usize {
        self.int(layout::MODEL_NA)
    }

    /// Each body's mocap index, −1 for none (`body_mocapid`, nbody).
    pub fn body_mocapid(&self) -> &[i32] {
        self.ints(layout::MODEL_BODY_MOCAPID, self.nbody())
    }

    /// Each joint's type (`jnt_type`, njnt).
    pub fn jnt_type(&self) -> &[i32] {
        self.ints(layout::MODEL_JNT_TYPE, self.njnt())
    }

    /// Each joint's first index in `qpos` (`jnt_qposadr`, njnt).
    pub fn jnt_qposadr(&self) -> &[i32] {
        self.ints(layout::MODEL_JNT_QPOSADR, self.njnt())
    }

    /// Each joint's first index in `qvel` (`jnt_dofadr`, njnt).
    pub fn jnt_dofadr(&self) -> &[i32] {
        self.ints(layout::MODEL_JNT_DOFADR, self.njnt())
    }

    /// Each equality constraint's type (`eq_type`, neq).
    pub fn eq_type(&self) -> &[i32] {
        self.ints(layout::MODEL_EQ_TYPE, self.neq())
    }

    /// Each equality constraint's first object (`eq_obj1id`, neq).
    pub fn eq_obj1id(&self) -> &[i32] {
        self.ints(layout::MODEL_EQ_OBJ1ID, self.neq())
    }

    /// Each equality constraint's second object (`eq_obj2id`, neq).
    pub fn eq_obj2id(&self) -> &[i32] {
        self.ints(layout::MODEL_EQ_OBJ2ID, self.neq())
    }

    /// The equality constraints' numeric data, to set before the model is shared
    /// (`eq_data`, neq × `NEQDATA`).
    pub fn eq_data_mut(&mut self) -> &mut [f64] {
        let len = self.neq() * layout::NEQDATA;
        // SAFETY: the mjtNum* `eq_data` of neq × mjNEQDATA values; `&mut self` is the only
        // view of the model.
        unsafe {
            let ptr = *(self
                .raw
                .cast::<u8>()
                .add(layout::MODEL_EQ_DATA)
                .cast::<*mut f64>());
            std::slice::from_raw_parts_mut(ptr, len)
        }
    }

    /// Each actuator's bias type (`actuator_biastype`, nu).
    pub fn actuator_biastype(&self) -> &[i32] {
        self.ints(layout::MODEL_ACTUATOR_BIASTYPE, self.nu())
    }

    /// Each actuator's transmission targets (`actuator_trnid`, nu × 2).
    pub fn actuator_trnid(&self) -> &[i32] {
        self.ints(layout::MODEL_ACTUATOR_TRNID, 2 * self.nu())
    }

    /// The index of the actuator named `name`.
    pub fn actuator(&self, name: &str) -> Option<usize> {
        self.id(layout::OBJ_ACTUATOR, name)
    }

    /// The index of the joint named `name`.
    pub fn joint(&self, name: &str) -> Option<usize> {
        self.id(layout::OBJ_JOINT, name)
    }

    /// The physics timestep (`opt.timestep`), in seconds.
    pub fn timestep(&self) -> f64 {
        // SAFETY: the offset of the mjtNum `opt.timestep` (layout.rs).
        unsafe {
            *(self
                .raw
                .cast::<u8>()
                .add(layout::MODEL_OPT_TIMESTEP)
                .cast::<f64>())
        }
    }

    fn id(&self, kind: i32, name: &str) -> Option<usize> {
        let name = CString::new(name).ok()?;
        // MuJoCo raises an error only for an object type it does not know (never one of
        // layout's): no such object, then.
        let id = guarded("mj_name2id", || {
            // SAFETY: a loaded model and a NUL-terminated name.
            unsafe { (self.library.name2id)(self.raw, kind, name.as_ptr()) }
        })
        .ok()?;
        (id >= 0).then_some(id as usize)
    }

    /// The index of the body named `name`.
    pub fn body(&self, name: &str) -> Option<usize> {
        self.id(layout::OBJ_BODY, name)
    }

    /// The index of the site named `name`.
    pub fn site(&self, name: &str) -> Option<usize> {
        self.id(layout::OBJ_SITE, name)
    }
}

impl Drop for Model {
    fn drop(&mut self) {
        // Deleting raises no MuJoCo error; were one raised, the model would only leak.
        let _ = guarded("mj_deleteModel", || {
            // SAFETY: made by mj_loadXML, deleted once; every Data of it holds an Arc of it.
            unsafe { (self.library.delete_model)(self.raw) }
        });
    }
}

/// A simulation state of a [`Model`] (`mjData`).
///
/// A MuJoCo error in [`Data::step`] or [`Data::forward`] (its stack overflowing, say) is
/// returned, and leaves the state inconsistent: they refuse to run again
/// ([`NativeError::NeedsReset`]) until [`Data::reset`] succeeds.
pub struct Data {
    model: Arc<Model>,
    raw: *mut std::ffi::c_void,
    /// The call whose MuJoCo error left the state inconsistent, until a reset.
    failed: Option<&'static str>,
}

// SAFETY: an mjData is only touched through `&mut self` (or read through `&self`), and
// MuJoCo keeps no thread-local state of it.
unsafe impl Send for Data {}

impl Data {
    /// A fresh state of `model` (its reference configuration), or MuJoCo's error (an
    /// allocation that failed, sizes too large).
    pub fn new(model: Arc<Model>) -> Result<Self, NativeError> {
        let raw = guarded("mj_makeData", || {
            // SAFETY: a loaded model.
            unsafe { (model.library.make_data)(model.raw) }
        })?;
        if raw.is_null() {
            // MuJoCo returns null, after a warning, for sizes whose buffer overflows.
            return Err(NativeError::Mujoco {
                call: "mj_makeData",
                message: "no data made: the model's sizes are too large (see MuJoCo's warning)"
                    .into(),
            });
        }
        Ok(Self {
            model,
            raw,
            failed: None,
        })
    }

    /// Refuses a site index past the model's sites, and a state left inconsistent.
    fn check_site(&self, site: usize) -> Result<(), NativeError> {
        if let Some(call) = self.failed {
            return Err(NativeError::NeedsReset { call });
        }
        let count = self.model.nsite();
        if site >= count {
            return Err(NativeError::Index {
                kind: "site",
                index: site,
                count,
            });
        }
        Ok(())
    }

    /// Runs `call` (`mj_step`, `mj_forward`) on this state, unless an earlier error left it
    /// inconsistent; an error now leaves it so.
    fn run(&mut self, name: &'static str, call: ModelData) -> Result<(), NativeError> {
        if let Some(call) = self.failed {
            return Err(NativeError::NeedsReset { call });
        }
        let (model, data) = (self.model.raw, self.raw);
        // SAFETY: this data belongs to this model, and `&mut self` is its only view.
        let result = guarded(name, || unsafe { call(model, data) });
        if result.is_err() {
            self.failed = Some(name);
        }
        result
    }

    /// The model it simulates.
    pub fn model(&self) -> &Model {
        &self.model
    }

    /// The translational and rotational Jacobians of site `site` (`mj_jacSite`), each 3 × nv
    /// row-major; [`NativeError::Index`] for a site past the model's.
    pub fn jac_site(&self, site: usize) -> Result<(Vec<f64>, Vec<f64>), NativeError> {
        self.check_site(site)?;
        let nv = self.model.nv();
        let mut jacp = vec![0.0; 3 * nv];
        let mut jacr = vec![0.0; 3 * nv];
        guarded("mj_jacSite", || {
            // SAFETY: buffers of 3 × nv, a site index of this model (checked above, so it
            // fits an i32 as nsite does).
            unsafe {
                (self.model.library.jac_site)(
                    self.model.raw,
                    self.raw,
                    jacp.as_mut_ptr(),
                    jacr.as_mut_ptr(),
                    site as i32,
                )
            }
        })?;
        Ok((jacp, jacr))
    }

    /// The 6-D velocity (rotational, then translational) of a site (`mj_objectVelocity` with
    /// `mjOBJ_SITE`), in the world frame (`local` false) or the site's;
    /// [`NativeError::Index`] for a site past the model's.
    pub fn site_velocity(&self, site: usize, local: bool) -> Result<[f64; 6], NativeError> {
        self.check_site(site)?;
        let mut v = [0.0; 6];
        guarded("mj_objectVelocity", || {
            // SAFETY: a result buffer of 6, a site index of this model (checked above).
            unsafe {
                (self.model.library.object_velocity)(
                    self.model.raw,
                    self.raw,
                    layout::OBJ_SITE,
                    site as i32,
                    v.as_mut_ptr(),
                    i32::from(local),
                )
            }
        })?;
        Ok(v)
    }

    /// Simulated time, to set.
    pub fn set_time(&mut self, time: f64) {
        // SAFETY: the offset of the mjtNum `time` (layout.rs); `&mut self` is the only view.
        unsafe { *(self.raw.cast::<u8>().add(layout::DATA_TIME).cast::<f64>()) = time }
    }

    /// One physics step (`mj_step`), or MuJoCo's error (after which the state needs a
    /// [`Data::reset`]).
    pub fn step(&mut self) -> Result<(), NativeError> {
        self.run("mj_step", self.model.library.step)
    }

    /// Recomputes the derived quantities (positions of bodies and sites) without stepping
    /// (`mj_forward`), or MuJoCo's error (after which the state needs a [`Data::reset`]).
    pub fn forward(&mut self) -> Result<(), NativeError> {
        self.run("mj_forward", self.model.library.forward)
    }

    /// Back to the reference configuration (`mj_resetData`, which also clears what an
    /// earlier MuJoCo error left behind).
    pub fn reset(&mut self) -> Result<(), NativeError> {
        let (model, data) = (self.model.raw, self.raw);
        let reset = self.model.library.reset_data;
        // SAFETY: this data belongs to this model, and `&mut self` is its only view.
        let result = guarded("mj_resetData", || unsafe { reset(model, data) });
        self.failed = result.as_ref().err().map(|_| "mj_resetData");
        result
    }

    /// Simulated time, in seconds.
    pub fn time(&self) -> f64 {
        // SAFETY: the offset of the mjtNum `time` (layout.rs).
        unsafe { *(self.raw.cast::<u8>().add(layout::DATA_TIME).cast::<f64>()) }
    }

    fn array(&self, offset: usize, len: usize) -> &[f64] {
        // SAFETY: `offset` is that of an mjtNum* field of mjData whose array holds `len`
        // values for this model (layout.rs, mjdata.h's sizes).
        unsafe {
            let ptr = *(self.raw.cast::<u8>().add(offset).cast::<*const f64>());
            std::slice::from_raw_parts(ptr, len)
        }
    }

    fn array_mut(&mut self, offset: usize, len: usize) -> &mut [f64] {
        // SAFETY: as in `array`; `&mut self` makes it the only view.
        unsafe {
            let ptr = *(self.raw.cast::<u8>().add(offset).cast::<*mut f64>());
            std::slice::from_raw_parts_mut(ptr, len)
        }
    }

    /// Joint positions (`qpos`, nq).
    pub fn qpos(&self) -> &[f64] {
        self.array(layout::DATA_QPOS, self.model.nq())
    }

    /// Joint positions, to set.
    pub fn qpos_mut(&mut self) -> &mut [f64] {
        let n = self.model.nq();
        self.array_mut(layout::DATA_QPOS, n)
    }

    /// Joint velocities (`qvel`, nv).
    pub fn qvel(&self) -> &[f64] {
        self.array(layout::DATA_QVEL, self.model.nv())
    }

    /// Joint velocities, to set.
    pub fn qvel_mut(&mut self) -> &mut [f64] {
        let n = self.model.nv();
        self.array_mut(layout::DATA_QVEL, n)
    }

    /// Actuator controls (`ctrl`, nu).
    pub fn ctrl(&self) -> &[f64] {
        self.array(layout::DATA_CTRL, self.model.nu())
    }

    /// Actuator controls, to set.
    pub fn ctrl_mut(&mut self) -> &mut [f64] {
        let n = self.model.nu();
        self.array_mut(layout::DATA_CTRL, n)
    }

    /// Mocap body positions (`mocap_pos`, nmocap × 3).
    pub fn mocap_pos(&self) -> &[f64] {
        self.array(layout::DATA_MOCAP_POS, 3 * self.model.nmocap())
    }

    /// Mocap body positions, to set.
    pub fn mocap_pos_mut(&mut self) -> &mut [f64] {
        let n = 3 * self.model.nmocap();
        self.array_mut(layout::DATA_MOCAP_POS, n)
    }

    /// Mocap body orientations (`mocap_quat`, nmocap × 4).
    pub fn mocap_quat(&self) -> &[f64] {
        self.array(layout::DATA_MOCAP_QUAT, 4 * self.model.nmocap())
    }

    /// Mocap body orientations, to set.
    pub fn mocap_quat_mut(&mut self) -> &mut [f64] {
        let n = 4 * self.model.nmocap();
        self.array_mut(layout::DATA_MOCAP_QUAT, n)
    }

    /// Body frame positions (`xpos`, nbody × 3).
    pub fn xpos(&self) -> &[f64] {
        self.array(layout::DATA_XPOS, 3 * self.model.nbody())
    }

    /// Site positions (`site_xpos`, nsite × 3).
    pub fn site_xpos(&self) -> &[f64] {
        self.array(layout::DATA_SITE_XPOS, 3 * self.model.nsite())
    }

    /// Body frame orientations (`xquat`, nbody × 4).
    pub fn xquat(&self) -> &[f64] {
        self.array(layout::DATA_XQUAT, 4 * self.model.nbody())
    }

    /// Site orientations, row-major 3 × 3 each (`site_xmat`, nsite × 9).
    pub fn site_xmat(&self) -> &[f64] {
        self.array(layout::DATA_SITE_XMAT, 9 * self.model.nsite())
    }
}

impl Drop for Data {
    fn drop(&mut self) {
        let (delete, raw) = (self.model.library.delete_data, self.raw);
        // Deleting raises no MuJoCo error; were one raised, the state would only leak.
        // SAFETY: made by mj_makeData, deleted once.
        let _ = guarded("mj_deleteData", || unsafe { delete(raw) });
    }
}
