//! The CLI's commands from Python (`gadrl.run_study`, `gadrl.tune`, …): parsed as `gadrl`
//! parses its arguments, run on a thread of their own with the interpreter's lock released.
//! Ctrl-C stays Python's: a `KeyboardInterrupt` asks the run to stop at its next safe point
//! (running work finishes and is recorded, a resume goes on), then is raised.

use std::time::Duration;

use clap::Parser;
use gadrl::cli::{run_embedded, Cli, CliError};
use gadrl_core::CancelFlag;
use pyo3::exceptions::{PyKeyboardInterrupt, PyValueError};
use pyo3::prelude::*;

use crate::errors::{config_error, GadrlError};

/// Runs `gadrl <args>` in this process; returns when it ends. Bad input raises `ConfigError`,
/// a failed run `GadrlError`, an interrupted one `KeyboardInterrupt`.
#[pyfunction]
pub(crate) fn run_cli(py: Python<'_>, args: Vec<String>) -> PyResult<()> {
    let argv = std::iter::once("gadrl".to_string()).chain(args);
    let cli =
        Cli::try_parse_from(argv).map_err(|e| PyValueError::new_err(e.render().to_string()))?;
    let cancel = CancelFlag::new();
    let flag = cancel.clone();
    let worker = std::thread::Builder::new()
        .name("gadrl-cli".into())
        .spawn(move || run_embedded(cli, flag))
        .map_err(|e| GadrlError::new_err(format!("starting the run: {e}")))?;
    let mut interrupted: Option<PyErr> = None;
    while !worker.is_finished() {
        py.detach(|| std::thread::sleep(Duration::from_millis(50)));
        if interrupted.is_none() {
            if let Err(e) = py.check_signals() {
                cancel.cancel();
                interrupted = Some(e);
            }
        }
    }
    let result = py
        .detach(|| worker.join())
        .map_err(|_| GadrlError::new_err("the run panicked (a bug: please report it)"))?;
    if let Some(e) = interrupted {
        return Err(e);
    }
    match result {
        Ok(()) => Ok(()),
        Err(CliError::Input(e)) => Err(config_error(py, "", e)),
        Err(CliError::Run(e)) => Err(GadrlError::new_err(format!("{e:#}"))),
        Err(CliError::Cancelled(m)) => Err(PyKeyboardInterrupt::new_err(m)),
    }
}
