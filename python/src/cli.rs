//! The CLI's commands from Python (`gadrl.run_study`, `gadrl.tune`, …): parsed as `gadrl`
//! parses its arguments, run on a thread of their own with the interpreter's lock released.
//! Ctrl-C stays Python's: a `KeyboardInterrupt` asks the run to stop at its next safe point
//! (running work finishes and is recorded, a resume goes on), then is raised; a second one
//! raises at once, while the run still stops at its safe point in the background.

use std::sync::mpsc;
use std::sync::{Arc, Mutex};
use std::time::Duration;

use clap::Parser;
use gadrl::cli::{run_embedded, Cli, CliError, ProgressHook};
use gadrl_core::CancelFlag;
use pyo3::exceptions::{PyKeyboardInterrupt, PyValueError};
use pyo3::prelude::*;

use crate::errors::{config_error, GadrlError};

/// A progress line from the run's thread, and the way to tell it to go on.
type Line = (String, mpsc::Sender<()>);

/// A hook that hands each progress line to this thread and waits until it was handled, so
/// what `on_progress` does (raise, or Ctrl-C) takes effect before the run goes on. The
/// receiver is in a mutex: it is waited on with the interpreter's lock released.
fn line_hook() -> (ProgressHook, Mutex<mpsc::Receiver<Line>>) {
    let (lines, received) = mpsc::channel::<Line>();
    let hook: ProgressHook = Arc::new(move |line: &str| {
        let (done, wait) = mpsc::channel();
        if lines.send((line.to_string(), done)).is_ok() {
            // Ends when handled, or when the caller stopped waiting (the channel dropped).
            let _ = wait.recv();
        }
    });
    (hook, Mutex::new(received))
}

/// Runs `gadrl <args>` in this process; returns when it ends. Bad input raises `ConfigError`,
/// a failed run `GadrlError`, an interrupted one `KeyboardInterrupt`. `on_progress`, if
/// given, is called with each progress line; an exception it raises stops the run as Ctrl-C
/// does, and is raised.
#[pyfunction]
#[pyo3(signature = (args, on_progress = None))]
pub(crate) fn run_cli(
    py: Python<'_>,
    args: Vec<String>,
    on_progress: Option<Py<PyAny>>,
) -> PyResult<()> {
    let argv = std::iter::once("gadrl".to_string()).chain(args);
    let cli =
        Cli::try_parse_from(argv).map_err(|e| PyValueError::new_err(e.render().to_string()))?;
    let cancel = CancelFlag::new();
    let flag = cancel.clone();
    let (hook, lines) = match on_progress {
        Some(_) => {
            let (hook, lines) = line_hook();
            (Some(hook), Some(lines))
        }
        None => (None, None),
    };
    let worker = std::thread::Builder::new()
        .name("gadrl-cli".into())
        .spawn(move || run_embedded(cli, flag, hook))
        .map_err(|e| GadrlError::new_err(format!("starting the run: {e}")))?;
    let mut interrupted: Option<PyErr> = None;
    while !worker.is_finished() {
        let line = py.detach(|| match &lines {
            Some(lines) => lines
                .lock()
                .ok()
                .and_then(|l| l.recv_timeout(Duration::from_millis(50)).ok()),
            None => {
                std::thread::sleep(Duration::from_millis(50));
                None
            }
        });
        let mut raised = None;
        if let (Some((text, _)), Some(callback)) = (&line, &on_progress) {
            raised = callback.call1(py, (text.as_str(),)).err();
        }
        // Ctrl-C, or what the callback raised (a Ctrl-C in it among them), before the run
        // goes on.
        for e in raised.into_iter().chain(py.check_signals().err()) {
            if interrupted.is_some() {
                // A second interrupt: stop waiting. The run stops at its safe point (its
                // flag is set) on its own thread.
                return Err(e);
            }
            cancel.cancel();
            interrupted = Some(e);
        }
        drop(line);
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
