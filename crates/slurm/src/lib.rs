//! gadrl-slurm: a tune's evaluations on a Slurm cluster, as job arrays.
//!
//! `executor = { type = "slurm", partition, time, cpus_per_task, max_parallel, sbatch_args }`
//! in a tune's `[tune]` (or a study's `[experiment]`). Each batch the optimizer asks becomes
//! one job array (`sbatch --array=0-(n-1)%max_parallel`), one task per evaluation, running
//! `gadrl evaluate DIR --index I`: the task reads `DIR/pending/I.json`, trains, and writes
//! `DIR/records/I.json` atomically. The driver follows the tasks with `squeue` and the record
//! files, appends each record to `evaluations.jsonl` and tells the optimizer. A task that ends
//! without a record (failed, timed out, cancelled) is submitted again up to `retries` times,
//! then reported lost ([`gadrl_core::JobResult::Lost`]) with Slurm's reason (`scontrol show
//! job`, else `sacct`): not a result, so nothing is recorded, the tune stops once the other
//! tasks end, and a resume runs it again. The running tasks' ids are kept in `state.json`, and every job name carries a tag
//! of the tune directory, so a restarted driver takes over its tasks instead of submitting
//! them twice. Nothing but the Slurm commands and files in the tune directory: no daemon, no
//! network protocol of our own.
#![deny(missing_docs)]

mod commands;
mod config;
mod executor;
mod plugins;
mod program;
mod submission;

#[cfg(test)]
mod fake;

pub use commands::{parse_scontrol, parse_squeue, QueuedTask};
pub use config::SlurmConfig;
pub use executor::{cancel_all_submitted, SlurmExecutor};
pub use plugins::plugins;
pub use submission::Submission;

/// The typetag names this crate registers (for the facade's registry check).
pub const EXECUTOR_NAMES: [&str; 1] = ["slurm"];
