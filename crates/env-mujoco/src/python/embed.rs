//! The embedded interpreter (pyo3): adopts the `sys.path` of the Python the user names (the
//! binary may have loaded another libpython than that interpreter's), imports the pinned
//! packages once, and turns every failure into one message that names the fix.

use std::sync::{Mutex, OnceLock};

use pyo3::prelude::*;

use super::interpreter::{check_versions, pass_on_import_output, run};

/// `sys.path` of `python`, by running it.
fn sys_path_of(python: &str) -> Result<Vec<String>, String> {
    let out = run(python, "import sys, json; print(json.dumps(sys.path))", &[])?;
    serde_json::from_slice(&out).map_err(|e| format!("`{python}` printed no sys.path: {e}"))
}

fn prepare(python: &str) -> Result<(), String> {
    let paths = sys_path_of(python)?;
    Python::attach(|py| -> Result<(), String> {
        let sys = py.import("sys").map_err(|e| e.to_string())?;
        let path = sys.getattr("path").map_err(|e| e.to_string())?;
        for p in paths.iter().rev() {
            let present: bool = path.contains(p).map_err(|e| e.to_string())?;
            if !present {
                path.call_method1("insert", (0, p))
                    .map_err(|e| e.to_string())?;
            }
        }
        // Import-time output is caught and passed on to stderr without gymnasium-robotics'
        // notice about tasks gadrl does not use.
        let captured = capture_output(py, || check_pins(py, python))?;
        pass_on_import_output(&captured);
        Ok(())
    })
}

/// Runs `f` with Python's `sys.stdout` and `sys.stderr` replaced by one buffer; returns what
/// was printed (or `f`'s error), both streams restored either way.
fn capture_output(
    py: Python<'_>,
    f: impl FnOnce() -> Result<(), String>,
) -> Result<String, String> {
    let err = |e: PyErr| e.to_string();
    let sys = py.import("sys").map_err(err)?;
    let buffer = py
        .import("io")
        .and_then(|io| io.call_method0("StringIO"))
        .map_err(err)?;
    let saved = (
        sys.getattr("stdout").map_err(err)?,
        sys.getattr("stderr").map_err(err)?,
    );
    sys.setattr("stdout", &buffer).map_err(err)?;
    sys.setattr("stderr", &buffer).map_err(err)?;
    let result = f();
    sys.setattr("stdout", saved.0).map_err(err)?;
    sys.setattr("stderr", saved.1).map_err(err)?;
    result?;
    buffer
        .call_method0("getvalue")
        .and_then(|v| v.extract())
        .map_err(err)
}

/// Imports the pinned packages, checks their versions and registers the robotics tasks.
fn check_pins(py: Python<'_>, python: &str) -> Result<(), String> {
    check_versions(python, |module| {
        let m = py.import(module).map_err(|e| e.to_string())?;
        Ok(m.getattr("__version__")
            .and_then(|v| v.extract())
            .unwrap_or_else(|_| "unknown".into()))
    })?;
    let gym = py.import("gymnasium").map_err(|e| e.to_string())?;
    let robotics = py.import("gymnasium_robotics").map_err(|e| e.to_string())?;
    gym.call_method1("register_envs", (robotics,))
        .map_err(|e| e.to_string())?;
    Ok(())
}

/// Makes the pinned packages importable in the embedded interpreter, once per process and
/// interpreter. The first interpreter named wins: one process has one embedded Python.
pub fn ensure_ready(python: &str) -> Result<(), String> {
    /// The interpreter first prepared, and how that went.
    type Prepared = Option<(String, Result<(), String>)>;
    static READY: OnceLock<Mutex<Prepared>> = OnceLock::new();
    let cell = READY.get_or_init(|| Mutex::new(None));
    let mut guard = cell.lock().unwrap_or_else(|p| p.into_inner());
    match &*guard {
        Some((first, result)) if first == python => result.clone(),
        Some((first, Ok(()))) => Err(format!(
            "this process already embeds the Python of `{first}`; it cannot switch to `{python}`"
        )),
        Some((_, Err(_))) | None => {
            let result = prepare(python);
            *guard = Some((python.to_string(), result.clone()));
            result
        }
    }
}
