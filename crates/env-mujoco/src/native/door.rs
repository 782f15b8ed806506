//! The door model on the native library: what `src/python/door.py` does on the Python bridge
//! (reset to a state, step 20 × 0.002 s, report), so the two bridges step the same.

use std::sync::Arc;

use gadrl_core::EnvError;

use super::mjcf::{backend, named, SUBSTEPS};
use super::{Data, Library, Model};
use crate::door::DoorReport;

/// The door model: a mocap-driven gripper and a hinged door.
pub struct NativeDoor {
    data: Data,
    grip: usize,
    target: usize,
    door: usize,
    hinge: usize,
    free: usize,
    gripper: usize,
    goal: [f64; 3],
}

impl NativeDoor {
    /// The door of the MJCF `xml`.
    pub fn new(library: &'static Library, xml: &str) -> Result<Self, EnvError> {
        let model = Arc::new(Model::from_xml_text(library, xml).map_err(backend)?);
        let hinge = named(model.joint("hinge"), "joint", "hinge")?;
        let free = named(model.joint("gripper"), "joint", "gripper")?;
        Ok(Self {
            grip: named(model.site("grip"), "site", "grip")?,
            target: named(model.site("target"), "site", "target")?,
            door: named(model.body("door"), "body", "door")?,
            hinge: model.jnt_qposadr()[hinge] as usize,
            free: model.jnt_qposadr()[free] as usize,
            gripper: named(model.body("gripper"), "body", "gripper")?,
            data: Data::new(model).map_err(backend)?,
            goal: [0.0; 3],
        })
    }

    /// The hinge angle, radians.
    pub fn hinge(&self) -> f64 {
        self.data.qpos()[self.hinge]
    }

    fn site(&self, site: usize) -> [f64; 3] {
        let p = &self.data.site_xpos()[3 * site..3 * site + 3];
        [p[0], p[1], p[2]]
    }

    /// Starts with the hinge at `hinge` and the gripper at `grip`.
    pub fn reset(&mut self, hinge: f64, grip: &[f64; 3]) -> Result<DoorReport, EnvError> {
        self.data.reset().map_err(backend)?;
        self.data.qpos_mut()[self.hinge] = hinge;
        let free = self.free;
        self.data.qpos_mut()[free..free + 3].copy_from_slice(grip);
        self.data.mocap_pos_mut()[..3].copy_from_slice(grip);
        self.data.forward().map_err(backend)?;
        self.goal = self.site(self.target);
        self.report()
    }

    /// One env step: the mocap re-based on the gripper and moved 0.05 m per unit action.
    pub fn step(&mut self, action: &[f64]) -> Result<DoorReport, EnvError> {
        let g = 3 * self.gripper;
        let base: [f64; 3] = [
            self.data.xpos()[g],
            self.data.xpos()[g + 1],
            self.data.xpos()[g + 2],
        ];
        for (k, b) in base.iter().enumerate() {
            let a = action.get(k).copied().unwrap_or(0.0).clamp(-1.0, 1.0);
            self.data.mocap_pos_mut()[k] = b + 0.05 * a;
        }
        for _ in 0..SUBSTEPS {
            self.data.step().map_err(backend)?;
        }
        self.report()
    }

    fn report(&self) -> Result<DoorReport, EnvError> {
        let dt = 0.002 * SUBSTEPS as f64;
        let grip = self.site(self.grip);
        let target = self.site(self.target);
        let gv = self.data.site_velocity(self.grip, false).map_err(backend)?;
        let tv = self
            .data
            .site_velocity(self.target, false)
            .map_err(backend)?;
        let grip_velp = [gv[3], gv[4], gv[5]];
        let (target_velr, target_velp) = ([tv[0], tv[1], tv[2]], [tv[3], tv[4], tv[5]]);
        let q = &self.data.xquat()[4 * self.door..4 * self.door + 4];
        let (w, x, y, z) = (q[0], q[1], q[2], q[3]);
        let euler = [
            (2.0 * (w * x + y * z)).atan2(1.0 - 2.0 * (x * x + y * y)),
            (2.0 * (w * y - z * x)).clamp(-1.0, 1.0).asin(),
            (2.0 * (w * z + x * y)).atan2(1.0 - 2.0 * (y * y + z * z)),
        ];
        let mut observation = Vec::with_capacity(21);
        observation.extend(grip);
        observation.extend(target);
        observation.extend((0..3).map(|k| target[k] - grip[k]));
        observation.extend(euler);
        observation.extend((0..3).map(|k| (target_velp[k] - grip_velp[k]) * dt));
        observation.extend(target_velr.iter().map(|v| v * dt));
        observation.extend(grip_velp.iter().map(|v| v * dt));
        Ok(DoorReport {
            observation,
            target: self.goal,
            hinge: self.data.qpos()[self.hinge],
        })
    }
}
