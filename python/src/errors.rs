//! The exceptions gadrl raises in Python, and the mapping of its Rust errors onto them.

use std::sync::{Mutex, MutexGuard, TryLockError};

use gadrl_core::EnvError;
use pyo3::create_exception;
use pyo3::exceptions::{PyRuntimeError, PyValueError};
use pyo3::prelude::*;

create_exception!(
    gadrl,
    GadrlError,
    PyRuntimeError,
    "A failure inside gadrl that is not the caller's input (a backend, a file, a run)."
);
create_exception!(
    gadrl,
    ConfigError,
    PyValueError,
    "A bad configuration value; `key` names it (a dotted path, or None when no one key is at fault)."
);
create_exception!(
    gadrl,
    ResetNeeded,
    PyRuntimeError,
    "An env was stepped before its first reset or after its episode ended."
);

/// A [`ConfigError`] at `key` (empty: none) with its `key` attribute set.
pub(crate) fn config_error(py: Python<'_>, key: &str, message: impl std::fmt::Display) -> PyErr {
    let text = if key.is_empty() {
        message.to_string()
    } else {
        format!("`{key}`: {message}")
    };
    let err = ConfigError::new_err(text);
    let key: Option<&str> = (!key.is_empty()).then_some(key);
    // Setting an attribute on a fresh exception object cannot fail short of memory; the
    // message names the key either way.
    let _ = err.value(py).setattr("key", key);
    err
}

/// The Python exception for a Rust [`gadrl_core::ConfigError`].
pub(crate) fn from_config(py: Python<'_>, e: &gadrl_core::ConfigError) -> PyErr {
    config_error(py, &e.path, &e.message)
}

/// The Python exception for an env's error: the caller's input is a `ValueError`, a step out
/// of an episode [`ResetNeeded`], the rest [`GadrlError`].
pub(crate) fn from_env(py: Python<'_>, e: EnvError) -> PyErr {
    match e {
        EnvError::ActionDim { .. } | EnvError::NonFiniteAction | EnvError::Unsupported(_) => {
            PyValueError::new_err(e.to_string())
        }
        EnvError::NotRunning => ResetNeeded::new_err(
            "step() called on an episode that is not running: call reset() first",
        ),
        EnvError::Config(c) => from_config(py, &c),
        EnvError::Backend(_) => GadrlError::new_err(e.to_string()),
    }
}

/// Locks an env's state for one call. A second thread calling into the same env while a
/// call runs (with the interpreter's lock released) gets `RuntimeError` at once: waiting in
/// `lock()` would hold the interpreter's lock and deadlock against the running call, which
/// needs it back to return (and Ctrl-C could not break the wait).
pub(crate) fn lock_env<T>(state: &Mutex<T>) -> PyResult<MutexGuard<'_, T>> {
    match state.try_lock() {
        Ok(guard) => Ok(guard),
        Err(TryLockError::WouldBlock) => Err(PyRuntimeError::new_err(
            "the env is in use by another thread: one env steps, resets or computes on one \
             thread at a time (give each thread its own env, or a vector env)",
        )),
        Err(TryLockError::Poisoned(_)) => Err(GadrlError::new_err(
            "the env was poisoned by an earlier failure",
        )),
    }
}
