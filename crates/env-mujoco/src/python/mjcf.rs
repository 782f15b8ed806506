//! The Python side of the tasks on this repository's MJCF models: a simulator object, one per
//! env, built from the model's XML by a small module of this crate (`door.py`, `aubo.py`:
//! `MjModel.from_xml_string`, stepped with `mj_step`). Each call returns a dict read with
//! [`read_vec`] and [`read_f64`].

use std::ffi::CString;

use gadrl_core::EnvError;
use pyo3::call::PyCallArgs;
use pyo3::prelude::*;
use pyo3::types::PyModule;

use super::convert::{backend, read_f64s};
use super::ensure_ready;

/// The Python side of one MJCF task.
pub(crate) struct MjcfSim {
    sim: Py<PyAny>,
}

impl MjcfSim {
    /// `class(xml)` of this crate's module `{name}.py` (its source `code`, imported as
    /// `gadrl_{name}`) in the interpreter `python`.
    pub(crate) fn new(
        python: &str,
        name: &str,
        code: &str,
        class: &str,
        xml: &str,
    ) -> Result<Self, EnvError> {
        ensure_ready(python).map_err(EnvError::Backend)?;
        let sim = Python::attach(|py| -> PyResult<Py<PyAny>> {
            let c_string = |text: String| {
                CString::new(text)
                    .map_err(|e| pyo3::exceptions::PyValueError::new_err(e.to_string()))
            };
            let code = c_string(code.to_string())?;
            let file = c_string(format!("{name}.py"))?;
            let module = c_string(format!("gadrl_{name}"))?;
            let module = PyModule::from_code(py, &code, &file, &module)?;
            Ok(module.getattr(class)?.call1((xml,))?.unbind())
        })
        .map_err(backend)?;
        Ok(Self { sim })
    }

    /// Calls `method(*args)` on the simulator and hands what it returns to `read`; the GIL is
    /// held for the call only.
    pub(crate) fn call<T>(
        &self,
        method: &str,
        args: impl for<'py> PyCallArgs<'py>,
        read: impl FnOnce(&Bound<'_, PyAny>) -> Result<T, EnvError>,
    ) -> Result<T, EnvError> {
        Python::attach(|py| {
            let out = self
                .sim
                .bind(py)
                .call_method1(method, args)
                .map_err(backend)?;
            read(&out)
        })
    }
}

/// `dict[key]`, a float64 array of `n` values.
pub(crate) fn read_vec(dict: &Bound<'_, PyAny>, key: &str, n: usize) -> Result<Vec<f64>, EnvError> {
    let item = dict
        .get_item(key)
        .map_err(|e| backend(format!("the simulator returned no `{key}`: {e}")))?;
    read_f64s(&item, n, key)
}

/// `dict[key]`, a float.
pub(crate) fn read_f64(dict: &Bound<'_, PyAny>, key: &str) -> Result<f64, EnvError> {
    dict.get_item(key)
        .and_then(|v| v.extract())
        .map_err(|e| backend(format!("the simulator returned no float `{key}`: {e}")))
}
