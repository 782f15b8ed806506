//! gadrl's report (`gadrl report DIR`): tables, statistics and figures from a study directory.
//!
//! [`write_report`] reads a study directory (its layout is `gadrl_study::layout`) into a
//! [`Study`], computes the [`Tables`] (pure: [`Study::tables`]) and writes into
//! `<DIR>/report/`:
//!
//! - `report.md`: what this run found (in words, computed from the tables: [`findings`]),
//!   how to read it, the tables, "Against the paper" (the paper's Tables 5–8,
//!   `gadrl_study::paper`, beside ours in its units and statistic: [`against_paper`]), the figures,
//!   the hyperparameters and the cost;
//! - one CSV per table: `measure-episodes.csv`, `measure-wall_s.csv`,
//!   `measure-env_steps.csv`, `measure-epochs.csv`, `aggregate.csv`, `hyperparams.csv`,
//!   `choice.csv`, `reevaluations.csv`, `improvement.csv` (with two or more tuned methods:
//!   the probability of improvement of each pair), `cost.csv` and `runs.csv` (every final run's
//!   measures), `paper-episodes.csv`, `paper-env_steps.csv`, `paper-epochs.csv` (the
//!   measures in the paper's units and statistic, beside the paper's own numbers) and
//!   `paper-time-ratio.csv`;
//! - each figure as PNG and SVG: `summary-epochs` (every finished run's epochs to the target
//!   ÷ its cap, per task and method, with the IQM and its interval: [`summary`]),
//!   `success-<task>` (test success per epoch), `return-<task>`
//!   (test return against training episodes), `tune-progress-<task>` (every optimizer of the
//!   task per batch), `ga-progress-<task>-{reward,epochs,success}` (the paper's GA-progress
//!   panels, [`ga_progress`]) and `sweep-<name>` (see [`plot`] for what a reader of the SVG
//!   can count on).
//!
//! The statistics are in [`stats`]: mean ± std over the runs that reached the target, the
//! paper's mean with never-reached runs entered at the cap, and the interquartile mean over
//! all runs (never reached = +∞, `scipy.stats.trim_mean(x, 0.25)`), each with a seeded
//! percentile bootstrap interval.

#![warn(missing_docs)]

pub mod against_paper;
pub mod document;
mod error;
pub mod figures;
pub mod findings;
pub mod format;
pub mod ga_progress;
pub mod improvement;
pub mod measures;
pub mod plot;
pub mod stats;
pub mod study;
pub mod summary;
pub mod table_text;
pub mod tables;
mod write;

pub use error::{ReportError, ReportSummary};
pub use measures::{at_target, AtTarget, Measure, PaperUnits, SuccessSignal};
pub use study::{FinalRun, RunState, Study, SweepData, TuneData};
pub use tables::{Cell, PaperCell, PaperRun, PaperUnitsTable, RunResult, Tables};
pub use write::write_report;
