//! The door model simulated by `door.py` with the `mujoco` package in the embedded Python.

use gadrl_core::EnvError;
use gadrl_tasks::door::OBS_DIM;
use pyo3::prelude::*;

use super::convert::backend;
use super::mjcf::{read_f64, read_vec, MjcfSim};
use crate::door::DoorReport;

/// The door model in the embedded Python: a mocap-driven gripper and a hinged door.
pub struct PythonDoor {
    sim: MjcfSim,
}

/// What `door.py` returns after a reset or step.
fn report(out: &Bound<'_, PyAny>) -> Result<DoorReport, EnvError> {
    let observation = read_vec(out, "observation", OBS_DIM)?;
    let target = read_vec(out, "target", 3)?;
    Ok(DoorReport {
        observation,
        target: [target[0], target[1], target[2]],
        hinge: read_f64(out, "hinge")?,
    })
}

impl PythonDoor {
    /// The door of the MJCF `xml`, in the interpreter `python`.
    pub fn new(python: &str, xml: &str) -> Result<Self, EnvError> {
        Ok(Self {
            sim: MjcfSim::new(python, "door", include_str!("door.py"), "Door", xml)?,
        })
    }

    /// The hinge angle, radians.
    pub fn hinge(&self) -> Result<f64, EnvError> {
        self.sim
            .call("hinge_angle", (), |v| v.extract::<f64>().map_err(backend))
    }

    /// Starts with the hinge at `hinge` and the gripper at `grip`.
    pub fn reset(&mut self, hinge: f64, grip: &[f64; 3]) -> Result<DoorReport, EnvError> {
        self.sim.call("reset", (hinge, grip.to_vec()), report)
    }

    /// One env step: the gripper moved 0.05 m per unit action.
    pub fn step(&mut self, action: &[f64]) -> Result<DoorReport, EnvError> {
        self.sim.call("step", (action.to_vec(),), report)
    }
}
