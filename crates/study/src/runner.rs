//! What every unit of a running study shares: how it is run ([`StudyOptions`]), who hears
//! of it ([`StudyObserver`]), how it ends ([`StudyOutcome`], [`StudyError`]) and the
//! `Runner` the tune and final-run units are given.

use std::io;
use std::path::{Path, PathBuf};

use gadrl_core::{CancelFlag, LocalPool, TuneError};

use crate::plan::StudyPlan;

/// How to run a study.
#[derive(Debug, Clone)]
pub struct StudyOptions {
    /// The study directory.
    pub out: PathBuf,
    /// Continue the study in `out`.
    pub resume: bool,
    /// On resume, run the failed units (`failed.json`) again.
    pub retry_failed: bool,
    /// Units (final runs, evaluations) run at once.
    pub jobs: usize,
}

/// Hears of a study's progress; called from worker threads too.
pub trait StudyObserver: Sync {
    /// Before any work: the work items in all (evaluations, re-evaluation runs, final runs)
    /// and how many are already done (a resume).
    fn on_start(&self, _total: u64, _done: u64) {}
    /// `n` more work items are done; `line` describes a finished unit, if one finished.
    fn on_advance(&self, _n: u64, _line: Option<&str>) {}
    /// What is running now (a unit and its epoch).
    fn on_status(&self, _status: &str) {}
}

impl StudyObserver for () {}

/// Why a study stopped.
#[derive(Debug, thiserror::Error)]
pub enum StudyError {
    /// The directory cannot hold this study (exists without `--resume`, holds another
    /// config, …): bad input, nothing was run.
    #[error("{0}")]
    Input(String),
    /// Writing or reading the study's files failed.
    #[error("{context}: {source}")]
    Io {
        /// What was being done.
        context: String,
        /// The I/O error.
        source: io::Error,
    },
    /// A tune could not go on.
    #[error("tune of {unit}: {source}")]
    Tune {
        /// Which tune.
        unit: String,
        /// Why.
        source: TuneError,
    },
    /// A final run stopped on an I/O error (not a result: no `failed.json`); the others
    /// finished, and a resume runs it again.
    #[error("a final run did not finish: {0}; the other units are kept (resume to run it again)")]
    Unfinished(String),
    /// The cancellation flag was set; finished work is kept.
    #[error("cancelled; the finished units and evaluations are kept (resume to go on)")]
    Cancelled,
}

/// Turns an I/O error into a [`StudyError::Io`] saying what was being done.
pub(crate) fn io_err(context: impl Into<String>) -> impl FnOnce(io::Error) -> StudyError {
    let context = context.into();
    move |source| StudyError::Io { context, source }
}

/// What a finished study did.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct StudyOutcome {
    /// Final runs that finished.
    pub finals_ok: usize,
    /// Final runs that failed (with `failed.json`).
    pub finals_failed: usize,
}

/// A study being run: its plan, where it goes, how, and who hears of it.
#[derive(Clone, Copy)]
pub(crate) struct Runner<'a> {
    pub(crate) plan: &'a StudyPlan,
    pub(crate) out: &'a Path,
    pub(crate) options: &'a StudyOptions,
    pub(crate) cancel: &'a CancelFlag,
    pub(crate) observer: &'a dyn StudyObserver,
}

impl Runner<'_> {
    /// The pool evaluations, re-evaluations and final runs run on (`--jobs`).
    pub(crate) fn executor(&self) -> LocalPool {
        if self.options.jobs > 1 {
            LocalPool::parallel()
        } else {
            LocalPool::sequential()
        }
    }
}
