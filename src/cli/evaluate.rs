//! `gadrl evaluate DIR --index I`: one evaluation of a tune directory's pending job — what a
//! cluster executor's array task runs. It reads the tune's config from `DIR/state.json` and the
//! job from `DIR/pending/I.json`, and writes `DIR/records/I.json` atomically; the driver
//! appends the record to the log.

use std::path::Path;

use anyhow::Context;
use gadrl_core::{JobFiles, TuneRecorder, TuneState};

use super::CliError;
use crate::input::InputError;
use crate::tune_file::TuneFile;

/// `gadrl evaluate DIR --index I`: runs pending evaluation `index` of the tune in `dir` and
/// writes its record, unless one is there.
pub(super) fn evaluate(dir: &Path, index: u64) -> Result<(), CliError> {
    if !TuneRecorder::holds_tune(dir) {
        return Err(InputError(format!(
            "{} is not a tune directory (it has no state.json or evaluations.jsonl): `gadrl \
             evaluate` runs a pending evaluation of a tune that `gadrl tune` or `gadrl run` \
             started there",
            dir.display()
        ))
        .into());
    }
    // The record is stamped with the identity of the tune that wrote the job.
    let tune = JobFiles::pending_tune(dir, index).map_err(|e| no_pending(dir, index, e))?;
    let files = JobFiles::new(dir, &tune);
    if files
        .read_record(index)
        .map_err(|e| InputError(format!("cannot read the record of #{index}: {e}")))?
        .is_some()
    {
        // A retried or duplicated task: the evaluation exists, it is not run twice.
        println!("evaluation #{index} is already recorded");
        return Ok(());
    }
    let built = recorded_tune(dir)?.build()?;
    let job = files
        .read_pending(index)
        .map_err(|e| no_pending(dir, index, e))?;
    let seeds = built.tuner.evaluation_seeds();
    if job.seeds != seeds {
        return Err(InputError(format!(
            "pending evaluation #{index} trains on seeds {:?}, the tune's config on {seeds:?}",
            job.seeds
        ))
        .into());
    }
    use_task_cpus();
    let started = std::time::SystemTime::now()
        .duration_since(std::time::UNIX_EPOCH)
        .map_or(0.0, |d| d.as_secs_f64());
    println!("evaluation #{index} starts at unix time {started:.3}");
    // A failure of this machine (I/O, the backend) writes no record: the task fails, and the
    // tune retries it or counts it lost, never as the candidate's fitness.
    let record = built
        .tuner
        .evaluator()
        .evaluate(&job.candidate, &job.seeds)
        .map_err(|lost| {
            anyhow::anyhow!(
                "evaluation #{index} was lost, not failed by its candidate: {lost}; no record \
                 was written"
            )
        })?;
    files
        .write_record(&record)
        .with_context(|| format!("writing the record of #{index}"))?;
    println!(
        "evaluation #{index}: fitness {:.6}, {} epochs trained, {:.1} s",
        record.fitness, record.epochs_trained, record.wall_s
    );
    Ok(())
}

/// Pending evaluation `index` of `dir` could not be read.
fn no_pending(dir: &Path, index: u64, e: impl std::fmt::Display) -> InputError {
    InputError(format!(
        "no pending evaluation #{index} in {}: {e}",
        dir.display()
    ))
}

/// The tune's config, as `dir/state.json` records it.
fn recorded_tune(dir: &Path) -> Result<TuneFile, CliError> {
    let state_path = dir.join(TuneRecorder::STATE);
    let bytes = std::fs::read(&state_path)
        .map_err(|e| InputError(format!("cannot read {}: {e}", state_path.display())))?;
    let state: TuneState = serde_json::from_slice(&bytes)
        .map_err(|e| InputError(format!("{}: {e}", state_path.display())))?;
    let file = serde_path_to_error::deserialize(state.config).map_err(|e| {
        InputError(format!(
            "{}: the recorded config does not load in this gadrl (at `{}`): {}",
            state_path.display(),
            e.path(),
            e.inner()
        ))
    })?;
    Ok(file)
}

/// A cluster task's evaluation uses the CPUs it was given (one thread otherwise).
fn use_task_cpus() {
    let threads = std::env::var("SLURM_CPUS_PER_TASK")
        .ok()
        .and_then(|v| v.parse::<usize>().ok())
        .unwrap_or(1);
    let _ = rayon::ThreadPoolBuilder::new()
        .num_threads(threads.max(1))
        .build_global();
}
