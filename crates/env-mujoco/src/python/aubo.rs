//! The Aubo i5's driven joints simulated by `aubo.py` with the `mujoco` package in the
//! embedded Python.

use gadrl_core::EnvError;
use gadrl_tasks::aubo::JOINTS;
use pyo3::prelude::*;

use super::mjcf::{read_vec, MjcfSim};

/// The Aubo i5's four driven joints in the embedded Python, servo-controlled.
pub struct PythonAubo {
    sim: MjcfSim,
}

/// The joint angles and velocities `aubo.py` reports.
fn state(out: &Bound<'_, PyAny>) -> Result<(Vec<f64>, Vec<f64>), EnvError> {
    Ok((read_vec(out, "q", JOINTS)?, read_vec(out, "qvel", JOINTS)?))
}

impl PythonAubo {
    /// The arm of the MJCF `xml` (its driven joints named in `aubo.py`), in the interpreter
    /// `python`.
    pub fn new(python: &str, xml: &str) -> Result<Self, EnvError> {
        Ok(Self {
            sim: MjcfSim::new(python, "aubo", include_str!("aubo.py"), "Aubo", xml)?,
        })
    }

    /// Starts at joint angles `q`, the servos holding them.
    pub fn reset(&mut self, q: &[f64]) -> Result<(Vec<f64>, Vec<f64>), EnvError> {
        self.sim.call("reset", (q.to_vec(),), state)
    }

    /// One env step towards the servo targets `target`.
    pub fn step(&mut self, target: &[f64]) -> Result<(Vec<f64>, Vec<f64>), EnvError> {
        self.sim.call("step", (target.to_vec(),), state)
    }
}
