//! gadrl's study runner (`gadrl run`): the paper's study from one config — tunes, their
//! re-evaluations, final runs on fresh seeds — and the files a report is made from.
//!
//! [`config`] reads the experiment file, [`plan`] checks it into units, [`layout`] says where
//! every unit's files go and when a unit is finished, and [`run`] runs the units (the tunes in
//! `tune_units`, the final runs in `final_runs`) with the `Runner` they share;
//! [`provenance`] records each session's command, build and machine; [`estimate`] prices a
//! plan's units without running them (`gadrl run --estimate`).
//!
//! Beside them: [`tune_file`] (the `gadrl tune` file, whose tune section a study's method
//! reuses), [`input`] (reading a TOML file into a config with the key named in its errors),
//! [`run_dir`] (one training run into its directory: `gadrl train` and a study's final runs)
//! and [`paper`] (the paper's published numbers, `data/sehgal2022.toml`).
//!
//! The crate depends on core's traits and records and ga's encodings, never on an agent,
//! backend or the report: the agents and tasks an experiment file names are plugins, found at
//! run time among those the program links (the `gadrl` crate links them all).
#![warn(missing_docs)]

pub mod config;
pub mod estimate;
mod final_runs;
pub mod input;
pub mod layout;
pub mod paper;
pub mod paper_runs;
pub mod plan;
pub mod provenance;
pub mod run;
pub mod run_dir;
mod runner;
pub mod schema;
pub mod tune_file;
mod tune_units;

pub use config::ExperimentFile;
pub use plan::StudyPlan;
pub use run::run_study;
pub use runner::{StudyError, StudyObserver, StudyOptions, StudyOutcome};

// The unit tests read experiment files naming these crates' agents and tasks (plugins).
#[cfg(test)]
mod test_plugins {
    extern crate gadrl_a2c;
    extern crate gadrl_ddpg_her;
    extern crate gadrl_env_rapier;
    extern crate gadrl_ppo;
    extern crate gadrl_tasks;
}
