//! `gadrl._gadrl`: the Rust half of gadrl's Python package. The package (`python/gadrl/`)
//! wraps these types in Gymnasium's and NumPy's; this module only moves numbers across:
//! observations leave as `bytearray`s of float64 (NumPy views them without a copy), actions
//! arrive as the bytes of float32 arrays, and structured values cross as JSON.

use pyo3::prelude::*;

mod bytes;
mod cli;
mod env;
mod errors;
mod optimizer;
mod task;
mod vec_env;

#[pymodule]
fn _gadrl(m: &Bound<'_, PyModule>) -> PyResult<()> {
    let py = m.py();
    m.add("__version__", gadrl_core::VERSION)?;
    m.add("GadrlError", py.get_type::<errors::GadrlError>())?;
    m.add("ConfigError", py.get_type::<errors::ConfigError>())?;
    m.add("ResetNeeded", py.get_type::<errors::ResetNeeded>())?;
    m.add_class::<env::Env>()?;
    m.add_class::<vec_env::VecEnv>()?;
    m.add_class::<optimizer::Optimizer>()?;
    m.add_function(wrap_pyfunction!(task::tasks, m)?)?;
    m.add_function(wrap_pyfunction!(task::expert_action, m)?)?;
    m.add_function(wrap_pyfunction!(optimizer::epoch_bound, m)?)?;
    m.add_function(wrap_pyfunction!(cli::run_cli, m)?)?;
    Ok(())
}
