//! The Aubo i5's driven joints on the native library: what `src/python/aubo.py` does on the
//! Python bridge (reset to a state, step 20 × 0.002 s, report), so the two bridges step the
//! same.

use std::sync::Arc;

use gadrl_core::EnvError;

use super::mjcf::{backend, named, SUBSTEPS};
use super::{Data, Library, Model};

/// The Aubo i5's four driven joints, servo-controlled.
pub struct NativeAubo {
    data: Data,
    qpos: Vec<usize>,
    qvel: Vec<usize>,
    act: Vec<usize>,
}

impl NativeAubo {
    /// The arm of the MJCF `xml`, its driven joints (and their actuators) named `joints`.
    pub fn new(library: &'static Library, xml: &str, joints: &[&str]) -> Result<Self, EnvError> {
        let model = Arc::new(Model::from_xml_text(library, xml).map_err(backend)?);
        let mut qpos = Vec::new();
        let mut qvel = Vec::new();
        let mut act = Vec::new();
        for name in joints {
            let j = named(model.joint(name), "joint", name)?;
            qpos.push(model.jnt_qposadr()[j] as usize);
            qvel.push(model.jnt_dofadr()[j] as usize);
            act.push(named(model.actuator(name), "actuator", name)?);
        }
        Ok(Self {
            data: Data::new(model).map_err(backend)?,
            qpos,
            qvel,
            act,
        })
    }

    /// Joint angles and velocities of the driven joints.
    pub fn state(&self) -> (Vec<f64>, Vec<f64>) {
        (
            self.qpos.iter().map(|&i| self.data.qpos()[i]).collect(),
            self.qvel.iter().map(|&i| self.data.qvel()[i]).collect(),
        )
    }

    /// Starts at joint angles `q`, the servos holding them.
    pub fn reset(&mut self, q: &[f64]) -> Result<(Vec<f64>, Vec<f64>), EnvError> {
        self.data.reset().map_err(backend)?;
        for (k, &v) in q.iter().enumerate() {
            let (p, a) = (self.qpos[k], self.act[k]);
            self.data.qpos_mut()[p] = v;
            self.data.ctrl_mut()[a] = v;
        }
        self.data.forward().map_err(backend)?;
        Ok(self.state())
    }

    /// One env step towards the servo targets `target`.
    pub fn step(&mut self, target: &[f64]) -> Result<(Vec<f64>, Vec<f64>), EnvError> {
        for (k, &v) in target.iter().enumerate() {
            let a = self.act[k];
            self.data.ctrl_mut()[a] = v;
        }
        for _ in 0..SUBSTEPS {
            self.data.step().map_err(backend)?;
        }
        Ok(self.state())
    }
}
