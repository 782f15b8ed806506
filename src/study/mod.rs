//! `gadrl run`: the paper's study from one config — tunes, final runs on fresh seeds, and
//! the files a report is made from.

pub mod config;
mod final_runs;
pub mod layout;
pub mod plan;
pub mod run;
mod tune_units;

pub use config::ExperimentFile;
pub use plan::StudyPlan;
pub use run::{run_study, StudyError, StudyObserver, StudyOptions, StudyOutcome};
