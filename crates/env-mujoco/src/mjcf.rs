//! Tasks on this repository's MJCF models: a Python simulator object, one per env, built from
//! the model's XML by a small module of this crate (`MjModel.from_xml_string`, stepped with
//! `mj_step`). Each call returns a dict the task reads with [`read_vec`] and [`read_f32`].

use std::ffi::{CStr, CString};

use gadrl_core::EnvError;
use pyo3::call::PyCallArgs;
use pyo3::prelude::*;
use pyo3::types::PyModule;

use crate::convert::{backend, read_array};
use crate::python::ensure_ready;

/// The Python side of one MJCF task.
pub(crate) struct MjcfSim {
    sim: Py<PyAny>,
}

/// Where a simulator class comes from: its module's source and name, and the class.
pub(crate) struct SimSource {
    /// The module's source text.
    pub code: &'static str,
    /// The file name Python reports in tracebacks.
    pub file: &'static CStr,
    /// The module name.
    pub module: &'static CStr,
    /// The class, constructed with the model's XML.
    pub class: &'static str,
}

impl MjcfSim {
    /// `source.class(xml)` in the interpreter `python`.
    pub(crate) fn new(python: &str, source: &SimSource, xml: &str) -> Result<Self, EnvError> {
        ensure_ready(python).map_err(EnvError::Backend)?;
        let sim = Python::attach(|py| -> PyResult<Py<PyAny>> {
            let code = CString::new(source.code)
                .map_err(|e| pyo3::exceptions::PyValueError::new_err(e.to_string()))?;
            let module = PyModule::from_code(py, &code, source.file, source.module)?;
            Ok(module.getattr(source.class)?.call1((xml,))?.unbind())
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

/// `v` as the float64s Python works in.
pub(crate) fn to_f64(v: &[f32]) -> Vec<f64> {
    v.iter().map(|&x| f64::from(x)).collect()
}

/// `dict[key]`, a float64 array of `n` values, as f32s.
pub(crate) fn read_vec(dict: &Bound<'_, PyAny>, key: &str, n: usize) -> Result<Vec<f32>, EnvError> {
    let item = dict
        .get_item(key)
        .map_err(|e| backend(format!("the simulator returned no `{key}`: {e}")))?;
    let mut out = Vec::with_capacity(n);
    read_array(&item, n, key, &mut out)?;
    Ok(out)
}

/// `dict[key]`, a float, as f32.
pub(crate) fn read_f32(dict: &Bound<'_, PyAny>, key: &str) -> Result<f32, EnvError> {
    let v: f64 = dict
        .get_item(key)
        .and_then(|v| v.extract())
        .map_err(|e| backend(format!("the simulator returned no float `{key}`: {e}")))?;
    Ok(v as f32)
}
