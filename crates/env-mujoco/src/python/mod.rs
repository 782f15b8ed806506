//! Python for the MuJoCo tasks. In every build: the interpreter a task names, run as a
//! program ([`interpreter()`], the pinned packages [`PINNED`] and their [`install_line`]),
//! through whose packages both bridges find MuJoCo (the native one its C library and
//! Gymnasium's Fetch models). With the cargo feature `python` (on by default), the Python
//! bridge (`bridge = "python"`, the reference) through pyo3: the embedded interpreter
//! (`ensure_ready`), the four Fetch tasks as the Gymnasium envs themselves
//! (`PythonFetchEnv`) and the door and Aubo MJCF models simulated by this crate's `door.py`
//! and `aubo.py` (`PythonDoor`, `PythonAubo`). The GIL is held only inside a reset or
//! step, so envs stepped from several worker threads take turns in Python and run Rust in
//! parallel.

mod interpreter;

pub(crate) use interpreter::check_packages;
pub use interpreter::{install_line, interpreter, PINNED, PYTHON_ENV};

#[cfg(feature = "python")]
mod aubo;
#[cfg(feature = "python")]
mod convert;
#[cfg(feature = "python")]
mod door;
#[cfg(feature = "python")]
mod embed;
#[cfg(feature = "python")]
mod fetch;
#[cfg(feature = "python")]
mod mjcf;

#[cfg(feature = "python")]
pub use aubo::PythonAubo;
#[cfg(feature = "python")]
pub use door::PythonDoor;
#[cfg(feature = "python")]
pub use embed::ensure_ready;
#[cfg(feature = "python")]
pub use fetch::PythonFetchEnv;
