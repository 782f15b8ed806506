//! `gadrl report DIR`: tables and figures from a study directory.
//!
//! [`write_report`] reads a study directory (its layout is [`crate::study::layout`]) into a
//! [`Study`], computes the [`Tables`] (pure: [`Study::tables`]) and writes into
//! `<DIR>/report/`:
//!
//! - `report.md`: what this run found (in words, computed from the tables: [`findings`]),
//!   how to read it, the tables, "Against the paper" (the paper's Tables 5–8,
//!   [`paper_data`], beside ours in its units and statistic: [`against_paper`]), the figures,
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

use std::io;
use std::path::{Path, PathBuf};

use gadrl_core::write_atomic;

pub mod against_paper;
pub mod document;
pub mod figures;
pub mod findings;
pub mod format;
pub mod ga_progress;
pub mod improvement;
pub mod measures;
pub mod paper_data;
pub mod plot;
pub mod stats;
pub mod study;
pub mod summary;
pub mod table_text;
pub mod tables;

pub use measures::{at_target, AtTarget, Measure, PaperUnits, SuccessSignal};
pub use study::{FinalRun, RunState, Study, SweepData, TuneData};
pub use tables::{Cell, PaperCell, PaperRun, PaperUnitsTable, RunResult, Tables};

use crate::study::layout::report_dir;
use document::RenderedTables;

/// What [`write_report`] wrote.
#[derive(Debug, Clone, PartialEq)]
pub struct ReportSummary {
    /// `report/report.md`.
    pub markdown: PathBuf,
    /// The CSV files, one per table.
    pub tables: Vec<PathBuf>,
    /// The figure files (PNG and SVG of each).
    pub figures: Vec<PathBuf>,
}

/// Why a report could not be made.
#[derive(Debug, thiserror::Error)]
pub enum ReportError {
    /// The directory has no `experiment.json`.
    #[error("{0} not found: not a study directory (made by `gadrl run`)")]
    NoManifest(PathBuf),
    /// Reading or writing a file failed.
    #[error("{path}: {source}", path = path.display())]
    Io {
        /// The file.
        path: PathBuf,
        /// What went wrong.
        #[source]
        source: io::Error,
    },
    /// A file exists but does not hold what it should.
    #[error("{path}: {message}", path = path.display())]
    Parse {
        /// The file.
        path: PathBuf,
        /// What is wrong with it.
        message: String,
    },
    /// Drawing or encoding a figure failed.
    #[error("drawing {path}: {message}", path = path.display())]
    Draw {
        /// The figure file.
        path: PathBuf,
        /// What went wrong.
        message: String,
    },
}

fn write_file(path: &Path, text: &str) -> Result<(), ReportError> {
    write_atomic(path, text.as_bytes()).map_err(|source| ReportError::Io {
        path: path.to_path_buf(),
        source,
    })
}

/// Writes the report of the study in `study_dir` into `<study_dir>/report/` (created if
/// missing; files of an earlier report are replaced).
pub fn write_report(study_dir: &Path) -> Result<ReportSummary, ReportError> {
    let study = Study::load(study_dir)?;
    let tables = study.tables();
    let paper = paper_data::sehgal2022().map_err(|e| ReportError::Parse {
        path: PathBuf::from(paper_data::PAPER_DATA_PATH),
        message: e.to_string(),
    })?;
    let out = report_dir(study_dir);
    std::fs::create_dir_all(&out).map_err(|source| ReportError::Io {
        path: out.clone(),
        source,
    })?;
    let rendered = RenderedTables {
        measures: tables
            .measures
            .iter()
            .map(|t| (t.measure, table_text::measure_table(t)))
            .collect(),
        aggregate: table_text::aggregate_table(&tables),
        improvement: {
            let rows = improvement::improvement_rows(&study, &tables);
            (!rows.is_empty()).then(|| table_text::improvement_table(&rows))
        },
        hyperparams: table_text::hyperparam_table(&tables),
        choice: table_text::choice_table(&tables),
        reevaluations: (!tables.reevaluations.is_empty())
            .then(|| table_text::reevaluation_table(&tables)),
        cost: table_text::cost_table(&tables),
        runs: table_text::runs_table(&tables),
        against_paper: against_paper::against_paper_text(&against_paper::against_paper(
            &study, &tables, &paper,
        )),
        findings: findings::findings_markdown(&findings::findings(&study, &tables)),
    };
    let mut csvs: Vec<&table_text::TableText> = rendered.measures.iter().map(|(_, t)| t).collect();
    csvs.extend([
        &rendered.aggregate,
        &rendered.hyperparams,
        &rendered.choice,
        &rendered.cost,
        &rendered.runs,
    ]);
    csvs.extend(rendered.reevaluations.as_ref());
    csvs.extend(rendered.improvement.as_ref());
    csvs.extend(&rendered.against_paper);
    let mut table_paths = Vec::new();
    for t in csvs {
        let path = out.join(format!("{}.csv", t.stem));
        write_file(&path, &t.csv)?;
        table_paths.push(path);
    }
    let mut specs: Vec<figures::FigureSpec> = summary::summary_figure(&study, &tables)
        .into_iter()
        .collect();
    specs.extend(figures::success_figures(&study));
    specs.extend(figures::return_figures(&study));
    specs.extend(figures::tune_figures(&study));
    specs.extend(ga_progress::ga_progress_figures(&study));
    specs.extend(figures::sweep_figures(&study));
    let mut figure_paths = Vec::new();
    for spec in &specs {
        figure_paths.extend(spec.chart.save(&out, &spec.stem)?);
    }
    let markdown = out.join("report.md");
    write_file(
        &markdown,
        &document::markdown(&study, &rendered, &tables.warnings, &specs),
    )?;
    Ok(ReportSummary {
        markdown,
        tables: table_paths,
        figures: figure_paths,
    })
}
