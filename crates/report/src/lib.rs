//! gadrl's report (`gadrl report DIR`): tables, statistics and figures from a study directory.
//!
//! [`write_report`] reads a study directory (its layout is `gadrl_study::layout`) into a
//! [`Study`], computes the [`Tables`] (pure: [`Study::tables`]) and writes into
//! `<DIR>/report/`:
//!
//! - `report.md`: what this run found (in words, computed from the tables: [`findings()`]),
//!   the setup against the paper's (the study's recorded networks, workers, tune, epochs,
//!   test episodes, budgets, physics and stop rules beside the paper's, deviations marked:
//!   [`setup()`]), the paper's claims with a verdict each and the interval it rests on
//!   ([`claims()`]), how to read it, the tables, "Against the paper" (the paper's Tables 5–8,
//!   `gadrl_study::paper`, beside ours in its units and statistic: [`against_paper()`]), the
//!   figures, the hyperparameters and the cost;
//! - one CSV per table: `measure-episodes.csv`, `measure-wall_s.csv`,
//!   `measure-env_steps.csv`, `measure-epochs.csv`, `aggregate.csv`, `hyperparams.csv`,
//!   `choice.csv`, `reevaluations.csv`, `improvement.csv` (with two or more tuned methods:
//!   the probability of improvement of each pair, [`improvement_rows`]), `cost.csv` and
//!   `runs.csv` (every final run's measures), `paper-episodes.csv`, `paper-env_steps.csv`,
//!   `paper-epochs.csv` (the measures in the paper's units and statistic, beside the paper's
//!   own numbers), `paper-time-ratio.csv`, `setup.csv` (every setting, ours beside the
//!   paper's) and `claims.csv` (every claim's verdicts);
//! - each figure as PNG and SVG: `summary-env_steps` (every finished run's env steps to the
//!   target on a log axis, a never-reached run at its own budget, with the IQM and its
//!   interval), `intervals-env_steps` (IQM and 95 % interval per task and method),
//!   `probability-of-improvement` (each pair of tuned methods), `profile-<task>` (the
//!   fraction of runs at the target by env steps), `success-<task>` and `return-<task>`
//!   (against training env steps, log axis, smoothed), `tune-progress-<task>` (every
//!   optimizer of the task per batch), `ga-progress-<task>-{reward,epochs,success}` (the
//!   paper's GA-progress panels) and `sweep-<name>` (see [`plot`] for what a reader of the
//!   SVG can count on);
//! - per tune, what it says about its hyperparameters: `importance.csv` (fANOVA,
//!   [`importances`]) and, SVG only, `slice-<method>-<task>` and `parallel-<method>-<task>`
//!   ([`slice_grid`], [`parallel_chart`]). [`evaluation_chart`] and [`run_curves_chart`] draw
//!   a running study's tune and final runs for `gadrl serve`.
//!
//! The statistics are in [`stats`]: mean ± std over the runs that reached the target, the
//! paper's mean with never-reached runs entered at the cap, and the interquartile mean over
//! all runs (never reached = +∞, `scipy.stats.trim_mean(x, 0.25)`), each with a seeded
//! percentile bootstrap interval. Hyperparameter importances (fANOVA over a random forest,
//! as Optuna's) are [`importances`].
//!
//! **What is public.** Two modules, for the contracts their docs state: [`plot`] (what a
//! reader of a figure's SVG can count on, and the sizes and colours it is drawn with) and
//! [`stats`] (the statistics, reusable on any sample). Everything else is re-exported here:
//! reading a study ([`Study`] and its parts), the tables it computes ([`Tables`] and their
//! rows), the measures ([`Measure`], [`at_target`]), the findings ([`findings()`] and what
//! they say), the comparison with the paper ([`against_paper()`], [`setup()`],
//! [`claims()`]), the probability of
//! improvement ([`improvement_rows`]), the number format of the report's text ([`sig3`]) and
//! [`write_report`] with its [`ReportSummary`] and [`ReportError`]. How the report renders
//! them (Markdown and CSV text, the figures' specs, `report.md`'s sections) is private:
//! [`write_report`] is the way to it.

#![warn(missing_docs)]

mod against_paper;
mod claims;
mod document;
mod error;
mod figures;
mod findings;
mod format;
mod ga_progress;
mod hyperparam_figures;
mod importance;
mod improvement;
mod intervals;
mod live;
mod measures;
pub mod plot;
mod profiles;
mod setup;
pub mod stats;
mod study;
mod summary;
mod table_text;
mod tables;
mod write;

pub use against_paper::{against_paper, AgainstPaper, AgainstRow, PaperCellKind, TimeRatioRow};
pub use claims::{claims, ClaimRow, ClaimVerdict};
pub use error::{ReportError, ReportSummary};
pub use findings::{
    findings, Comparison, Fastest, Findings, MethodRuns, OverallFinding, TaskFinding, Verdict,
    CONTROL_METHOD, DEFAULT_METHOD, TUNED_METHOD,
};
pub use format::sig3;
pub use hyperparam_figures::{parallel_chart, slice_grid, TunePoints, IMPORTANCE_SEED};
pub use importance::{importances, importances_with, ForestConfig, Importance, ImportanceError};
pub use improvement::{improvement_rows, ImprovementRow};
pub use live::{evaluation_chart, run_curves_chart, RunCurve};
pub use measures::{at_cap, at_target, at_target_on, AtTarget, Measure, PaperUnits, SuccessSignal};
pub use setup::{setup, SetupComparison, SetupEntry, METHOD_SETTINGS, TASK_SETTINGS};
pub use study::{FinalRun, RunState, Study, SweepData, TuneData};
pub use tables::{
    AggregateRow, Cell, ChoiceRow, CostRow, HyperparamRow, MeasureTable, PaperCell, PaperRun,
    PaperUnitsTable, ReevaluationRow, RunResult, RunRow, Tables,
};
pub use write::write_report;
