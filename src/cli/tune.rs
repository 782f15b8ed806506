//! `gadrl tune FILE [--out DIR] [--resume] [--quiet]`.

use std::path::{Path, PathBuf};

use anyhow::Context;
use gadrl_core::{TuneRecorder, TuneSummary};

use super::cancel::cancel_flag;

use super::progress::TuneProgress;
use super::CliError;
use crate::input::{read_toml, InputError};
use crate::tune_file::TuneFile;

pub(super) fn tune(
    file: &Path,
    out: Option<PathBuf>,
    resume: bool,
    quiet: bool,
) -> Result<(), CliError> {
    let config: TuneFile = read_toml(file)?;
    let mut built = config.build()?;
    let out = out.unwrap_or_else(|| PathBuf::from("results").join(&built.name));
    let dir = out.join("tune");

    // Every check on input happens before the first file is written.
    if resume && !TuneRecorder::holds_tune(&dir) {
        return Err(InputError(format!(
            "--resume: {} holds no tune to continue",
            dir.display()
        ))
        .into());
    }
    let (mut recorder, resumed) = TuneRecorder::open(&dir, resume).map_err(|e| {
        InputError(if resume {
            format!("--resume: cannot read {}: {e}", dir.display())
        } else {
            format!("--out: cannot write results to {}: {e}", dir.display())
        })
    })?;

    // Evaluations run as tasks of rayon's global pool, shared with the networks' matmuls
    // (sized before a local executor is built over it).
    if built.threads > 1 {
        let _ = rayon::ThreadPoolBuilder::new()
            .num_threads(built.threads)
            .build_global();
    }
    let cancel = cancel_flag();
    built.attach_executor(&dir, built.threads > 1, &cancel)?;
    let mut tuner = built.tuner;
    let mut progress = TuneProgress::new(quiet);
    let summary = tuner
        .run(&mut recorder, resumed, &mut progress, &cancel)
        .map_err(|e| match e {
            gadrl_core::TuneError::Resume(m) => {
                CliError::Input(InputError(format!("--resume: {m}")))
            }
            gadrl_core::TuneError::Cancelled => CliError::Cancelled(format!(
                "cancelled: the finished evaluations are in {}; continue with --resume",
                dir.display()
            )),
            other => CliError::Run(anyhow::Error::new(other).context("tune failed")),
        })?;
    progress.finish();
    print_summary(&summary, &dir).context("printing the summary")?;
    Ok(())
}

fn print_summary(summary: &TuneSummary, dir: &Path) -> anyhow::Result<()> {
    let Some(best) = &summary.best else {
        println!(
            "no candidate succeeded; see {}",
            dir.join(TuneRecorder::EVALUATIONS).display()
        );
        return Ok(());
    };
    println!("best hyperparameters (evaluation #{}):", best.index);
    for (k, v) in best.hyperparams.iter() {
        println!("  {k} = {v}");
    }
    let epochs = summary
        .best_epochs_to_target
        .map_or("never reached".to_string(), |e| format!("{e}"));
    println!("fitness {:.6}, epochs to target: {epochs}", best.fitness);
    println!(
        "{} evaluations ({} run, {} cache hits, {} pruned, {} failed), {} epochs trained",
        summary.cost.evaluations,
        summary.cost.evaluated,
        summary.cost.cache_hits,
        summary.cost.pruned,
        summary.cost.failed,
        summary.cost.epochs_trained
    );
    println!("results in {}", dir.display());
    Ok(())
}
