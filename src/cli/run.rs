//! `gadrl run FILE [--out DIR] [--resume] [--jobs N] [--quiet]`, `gadrl run FILE --estimate
//! [--jobs N] [--slots S] [--estimate-json PATH]` and `gadrl report DIR`.

use std::io::IsTerminal;
use std::path::{Path, PathBuf};

use anyhow::Context;
use indicatif::{MultiProgress, ProgressBar, ProgressStyle};

use super::cancel::cancel_flag;
use super::CliError;
use crate::input::{read_toml, InputError};
use crate::study::{run_study, ExperimentFile, StudyError, StudyObserver, StudyOptions, StudyPlan};

/// What `gadrl run` was asked.
#[derive(Debug, clap::Args)]
pub struct RunArgs {
    /// The experiment config (`[experiment]`, `[[task]]`, `[[method]]`, `[[sweep]]`).
    pub file: PathBuf,
    /// Study directory (default `results/<experiment.name>`).
    #[arg(long)]
    pub out: Option<PathBuf>,
    /// Continue the study in `--out` where it stopped (also after a kill): finished units
    /// and evaluations are kept.
    #[arg(long)]
    pub resume: bool,
    /// With `--resume`: run again the units that failed (those with a `failed.json`: a tune
    /// with no measured candidate, a final run that diverged or whose tune failed), e.g.
    /// after fixing what made them fail; otherwise a resume keeps them as results.
    #[arg(long, requires = "resume")]
    pub retry_failed: bool,
    /// Units run at once (parallel evaluations in a tune, parallel final runs); default: one
    /// per core.
    #[arg(long)]
    pub jobs: Option<usize>,
    /// Print only the result.
    #[arg(long)]
    pub quiet: bool,
    /// Say what the study will cost instead of running it: plan it as a run would (nothing is
    /// written to `--out`), time the first epoch (the first few, within 2 s, when it made
    /// no update) of every distinct task and agent its units train on this machine, and print per method and task the core-hours of its
    /// final runs, tunes (a range: pruning and early targets are unknown), re-evaluations and
    /// sweeps, the total, and the wall time at `--jobs` and at `--slots`.
    #[arg(long, conflicts_with = "resume")]
    pub estimate: bool,
    /// With `--estimate`: Slurm slots (array tasks running at once) to give the wall time
    /// for.
    #[arg(long, requires = "estimate", default_value_t = 32)]
    pub slots: usize,
    /// With `--estimate`: also write the estimate as JSON to this file (core-seconds).
    #[arg(long, requires = "estimate")]
    pub estimate_json: Option<PathBuf>,
}

/// One overall bar (work items done / total, ETA) and a line for what runs now, on a
/// terminal; a plain line per finished unit otherwise.
struct StudyProgress {
    bars: Option<(MultiProgress, ProgressBar, ProgressBar)>,
    quiet: bool,
}

impl StudyProgress {
    fn new(quiet: bool) -> Self {
        let bars = (!quiet && std::io::stderr().is_terminal()).then(|| {
            let multi = MultiProgress::new();
            let overall = multi.add(ProgressBar::new(0));
            overall.set_style(
                ProgressStyle::with_template(
                    "{elapsed_precise} [{bar:30}] {pos}/{len} evaluations and runs, ETA {eta}",
                )
                .unwrap_or_else(|_| ProgressStyle::default_bar())
                .progress_chars("=> "),
            );
            let status = multi.add(ProgressBar::new_spinner());
            status.set_style(
                ProgressStyle::with_template("  {msg}")
                    .unwrap_or_else(|_| ProgressStyle::default_spinner()),
            );
            (multi, overall, status)
        });
        Self { bars, quiet }
    }

    fn finish(&self) {
        if let Some((_, overall, status)) = &self.bars {
            status.finish_and_clear();
            overall.finish_and_clear();
        }
    }
}

impl StudyObserver for StudyProgress {
    fn on_start(&self, total: u64, done: u64) {
        match &self.bars {
            Some((_, overall, _)) => {
                overall.set_length(total);
                overall.set_position(done);
                overall.reset_eta();
            }
            None if !self.quiet => eprintln!("{done}/{total} evaluations and runs done before"),
            None => {}
        }
    }

    fn on_advance(&self, n: u64, line: Option<&str>) {
        if let Some(line) = line {
            super::cancel::report_progress(line);
        }
        match &self.bars {
            Some((multi, overall, _)) => {
                overall.inc(n);
                if let Some(line) = line {
                    let _ = multi.println(line);
                }
            }
            None if !self.quiet => {
                if let Some(line) = line {
                    eprintln!("{line}");
                }
            }
            None => {}
        }
    }

    fn on_status(&self, status: &str) {
        if let Some((_, _, bar)) = &self.bars {
            bar.set_message(status.to_string());
        }
    }
}

pub(super) fn run(args: RunArgs) -> Result<(), CliError> {
    // Every check on input happens before the first file is written.
    let file: ExperimentFile = read_toml(&args.file)?;
    let plan = StudyPlan::build(&file)?;
    if let Some(jobs) = args.jobs {
        gadrl_core::ConfigError::count("--jobs", jobs as u64, 4_096).map_err(InputError::from)?;
    }
    let jobs = args.jobs.unwrap_or_else(|| {
        std::thread::available_parallelism()
            .map(|n| n.get())
            .unwrap_or(1)
    });
    if args.estimate {
        return estimate(&plan, jobs, &args);
    }
    let out = args
        .out
        .unwrap_or_else(|| PathBuf::from("results").join(&plan.manifest.name));
    // Evaluations and final runs are tasks of rayon's global pool.
    if jobs > 1 {
        let _ = rayon::ThreadPoolBuilder::new()
            .num_threads(jobs)
            .build_global();
    }
    let options = StudyOptions {
        out: out.clone(),
        resume: args.resume,
        retry_failed: args.retry_failed,
        jobs,
    };
    let progress = StudyProgress::new(args.quiet);
    let result = run_study(&plan, &options, &cancel_flag(), &progress);
    progress.finish();
    let outcome = result.map_err(|e| match e {
        StudyError::Input(m) => CliError::Input(InputError(m)),
        StudyError::Cancelled => CliError::Cancelled(format!(
            "cancelled: finished units are kept in {}; continue with `gadrl run {} --out {} --resume`",
            out.display(),
            args.file.display(),
            out.display()
        )),
        other => CliError::Run(anyhow::Error::new(other)),
    })?;
    println!(
        "{} final runs finished, {} failed",
        outcome.finals_ok, outcome.finals_failed
    );
    report(&out)
}

/// `--estimate`: the plan's cost, printed (and written as JSON); nothing runs, `--out` is not
/// touched.
fn estimate(plan: &StudyPlan, jobs: usize, args: &RunArgs) -> Result<(), CliError> {
    gadrl_core::ConfigError::count("--slots", args.slots as u64, 1_000_000)
        .map_err(InputError::from)?;
    let quiet = args.quiet;
    let estimate = gadrl_study::estimate::estimate(plan, jobs, args.slots, &mut |line| {
        if !quiet {
            eprintln!("{line}");
        }
    })
    .map_err(anyhow::Error::from)?;
    if let Some(path) = &args.estimate_json {
        let mut bytes = serde_json::to_vec_pretty(&estimate).context("writing the estimate")?;
        bytes.push(b'\n');
        std::fs::write(path, bytes).with_context(|| format!("writing {}", path.display()))?;
    }
    print!("{}", estimate.render());
    Ok(())
}

pub(super) fn report(dir: &Path) -> Result<(), CliError> {
    if !dir.join(crate::study::layout::StudyManifest::FILE).exists() {
        return Err(InputError(format!(
            "{} holds no study (no experiment.json); make one with `gadrl run`",
            dir.display()
        ))
        .into());
    }
    let summary = crate::report::write_report(dir).map_err(|e| match e {
        // A study file that does not hold what it should is bad input (exit 2), as a bad
        // config is; a failed write or drawing is a run-time failure.
        e @ (crate::report::ReportError::Parse { .. }
        | crate::report::ReportError::NoManifest(_)) => CliError::Input(InputError(format!(
            "{} is not a study this gadrl reads: {e}",
            dir.display()
        ))),
        e => CliError::Run(anyhow::Error::new(e).context("writing the report")),
    })?;
    println!("report in {}", summary.markdown.display());
    Ok(())
}
