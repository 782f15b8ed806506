//! The `gadrl` command line.

mod cancel;
mod evaluate;
mod golden;
mod progress;
mod render;
mod run;
mod serve;
mod train;
mod tune;

pub use cancel::ProgressHook;
pub use render::RenderArgs;
pub use run::RunArgs;
pub use train::TrainArgs;

use std::path::PathBuf;
use std::process::ExitCode;

use clap::{Parser, Subcommand};

use crate::input::InputError;

/// gadrl: genetic-algorithm hyperparameter tuning for deep RL on robotic manipulation.
#[derive(Debug, Parser)]
#[command(name = "gadrl", version, about)]
pub struct Cli {
    /// What to do.
    #[command(subcommand)]
    pub command: Command,
    /// Break the lock of a results directory held by another gadrl process instead of
    /// refusing (naming the holder): for a holder on another host that is known to be gone,
    /// e.g. a driver whose node crashed. A holder on this host that is gone is taken over
    /// without it (at once where its pid is visible here, else once its heartbeat is 60 s
    /// old). A holder whose lock is broken while it runs stops writing, with an error.
    #[arg(long, global = true)]
    pub break_lock: bool,
}

/// The subcommands.
#[derive(Debug, Subcommand)]
pub enum Command {
    /// Print every registered plugin (tasks, agents, optimizers, fitnesses, objectives,
    /// executors) with
    /// its fields and defaults (required ones marked), then the `[tune]` fields, the stop
    /// rules, the space presets with their ranges, and the encodings.
    List,
    /// Print the JSON Schema of an experiment file (`gadrl run FILE`) or a tune file (`gadrl
    /// tune FILE`), with this build's plugins and their defaults, from the files' types and
    /// doc comments. Editors check and complete TOML files with it: save it as
    /// `experiment.schema.json` and start the TOML file with `#:schema ./experiment.schema.json`
    /// (Taplo, Even Better TOML).
    Schema {
        /// Which file.
        #[arg(value_enum, default_value_t = crate::schema::SchemaFile::Experiment)]
        file: crate::schema::SchemaFile,
    },
    /// Train one agent on one task: progress.csv, run.json and agent.json in
    /// `<out>/<agent>/<task>/seed-<seed>/`.
    Train(TrainArgs),
    /// Draw one episode of a task (from above and from the front, step by step) into an
    /// animated GIF or PNG frames, acted by a saved agent or the task's scripted expert.
    Render(RenderArgs),
    /// Golden trajectories for comparing backends.
    Golden {
        /// What to do with them.
        #[command(subcommand)]
        action: GoldenAction,
    },
    /// Run a whole study as a TOML file describes — per task and method, tune where the
    /// method says so, then final runs on fresh seeds to the epoch cap — and write its report
    /// (`[experiment]`, `[[task]]`, `[[method]]`, `[[sweep]]`; configs/quickstart.toml is a
    /// small one, configs/paper.toml the paper's). With `--estimate`, say what it would cost
    /// instead, without running it.
    Run(RunArgs),
    /// Write the report of a study directory made by `gadrl run` (tables, figures and
    /// report.md in `DIR/report/`).
    Report {
        /// The study directory.
        dir: PathBuf,
    },
    /// Serve the live page of a study directory (`gadrl run --out`) or a tune directory
    /// (`gadrl tune --out`), running or finished: every unit's state, the time spent and
    /// left, each tune's fitness per evaluation, its hyperparameters' importances (fANOVA),
    /// slice and parallel-coordinate plots, each final run's curve, and the report once
    /// written. It updates itself while the study runs, works offline and never writes into
    /// the directory.
    Serve {
        /// The study or tune directory.
        dir: PathBuf,
        /// The port to listen on (0: any free one; the URL is printed).
        #[arg(long, default_value_t = 8765)]
        port: u16,
        /// The address to listen on. The default answers this machine only; `0.0.0.0` answers
        /// every network the machine is on (the page has no login).
        #[arg(long, default_value = "127.0.0.1")]
        bind: String,
    },
    /// Tune hyperparameters as a TOML file describes (`[tune]` and `[objective]`; `gadrl list`
    /// shows every field, plugin, stop rule and space preset).
    Tune {
        /// The tune config.
        file: PathBuf,
        /// Results directory (default `results/<tune.name>`); files go to `<out>/tune/`.
        #[arg(long)]
        out: Option<PathBuf>,
        /// Continue the tune in `--out` where it stopped (also after a kill).
        #[arg(long)]
        resume: bool,
        /// Print only the result.
        #[arg(long)]
        quiet: bool,
    },
    /// Run one pending evaluation of a tune directory (what a Slurm array task of the `slurm`
    /// executor runs): reads the tune's config from DIR/state.json and the candidate from
    /// DIR/pending/INDEX.json, writes DIR/records/INDEX.json; does nothing if that record
    /// exists. Uses $SLURM_CPUS_PER_TASK threads.
    Evaluate {
        /// The tune directory (`<out>/tune`, or a study's tune unit directory).
        dir: PathBuf,
        /// The candidate's index.
        #[arg(long)]
        index: u64,
    },
}

/// `gadrl golden` subcommands.
#[derive(Debug, Subcommand)]
pub enum GoldenAction {
    /// Record the reset observation and every step of seeded random actions, the task's
    /// scripted expert, or sustained commands.
    Record {
        /// Task type, e.g. `mujoco.fetch_push`.
        #[arg(long)]
        task: String,
        /// Seeds, comma-separated.
        #[arg(long, value_delimiter = ',', default_value = "0")]
        seeds: Vec<u64>,
        /// Steps per run (default: the task's episode length).
        #[arg(long)]
        steps: Option<usize>,
        /// Which actions to take: seeded uniform random ones, the scripted expert's, or held
        /// and slowly varied commands shaped by each seed (`sustained`).
        #[arg(long, value_enum, default_value_t = golden::Actions::Random)]
        actions: golden::Actions,
        /// Directory for `<task>.json` (`<task>.expert.json`, `<task>.sustained.json` for
        /// expert and sustained actions).
        #[arg(long)]
        out: PathBuf,
    },
    /// Replay a recorded trajectory file's actions on a task and report how far the task's
    /// observations, goals, rewards and successes are from the recorded ones (exit 1 if
    /// beyond the tolerance) — how one backend is measured against another.
    Compare {
        /// Task type to replay on, e.g. `mujoco.fetch_push`.
        #[arg(long)]
        task: String,
        /// A golden file (gadrl's or python/record_golden.py's layout).
        #[arg(long)]
        fixture: PathBuf,
        /// Largest absolute difference that counts as equal.
        #[arg(long, default_value_t = 1e-6)]
        tolerance: f64,
        /// How each run starts: `seed` resets with the recorded seed (the task that recorded
        /// the file), `recorded` puts the task in the recorded reset state (another backend:
        /// its RNG made the start); `auto` picks `seed` when the file was recorded by this
        /// very task type, else `recorded`.
        #[arg(long, value_enum, default_value_t = golden::StartArg::Auto)]
        start: golden::StartArg,
    },
}

/// A CLI failure: bad input (exit 2, nothing written) or a failure while running (exit 1).
#[derive(Debug)]
pub enum CliError {
    /// Bad input.
    Input(InputError),
    /// Failure at run time.
    Run(anyhow::Error),
    /// Stopped by Ctrl-C at a safe point (exit 130); the message says how to go on.
    Cancelled(String),
}

impl From<InputError> for CliError {
    fn from(e: InputError) -> Self {
        CliError::Input(e)
    }
}

impl From<anyhow::Error> for CliError {
    fn from(e: anyhow::Error) -> Self {
        CliError::Run(e)
    }
}

/// Parses the arguments, runs the command and maps failures to exit codes.
pub fn main() -> ExitCode {
    let cli = Cli::parse();
    match run(cli) {
        Ok(()) => ExitCode::SUCCESS,
        Err(CliError::Input(e)) => {
            eprintln!("error: {e}");
            ExitCode::from(2)
        }
        Err(CliError::Run(e)) => {
            eprintln!("error: {e:#}");
            ExitCode::from(1)
        }
        Err(CliError::Cancelled(m)) => {
            eprintln!("{m}");
            ExitCode::from(130)
        }
    }
}

/// Runs one parsed command inside a host that handles Ctrl-C itself (gadrl's Python
/// package): long work watches `cancel` instead of installing a signal handler, and each
/// progress line (a study's unit finished, a tune's evaluation recorded) is handed to
/// `on_progress` on the run's thread before the run goes on. One embedded run at a time; a
/// second waits for the first.
pub fn run_embedded(
    cli: Cli,
    cancel: gadrl_core::CancelFlag,
    on_progress: Option<ProgressHook>,
) -> Result<(), CliError> {
    static ONE_AT_A_TIME: std::sync::Mutex<()> = std::sync::Mutex::new(());
    let _turn = ONE_AT_A_TIME
        .lock()
        .unwrap_or_else(std::sync::PoisonError::into_inner);
    cancel::set_embedded(Some(cancel));
    cancel::set_progress_hook(on_progress);
    let result = run(cli);
    cancel::set_progress_hook(None);
    cancel::set_embedded(None);
    result
}

/// Runs one parsed command.
pub fn run(cli: Cli) -> Result<(), CliError> {
    gadrl_core::DirLock::set_breaking(cli.break_lock);
    match cli.command {
        Command::List => {
            print!("{}", crate::registry::render());
            Ok(())
        }
        Command::Schema { file } => {
            let schema = crate::schema::schema(file);
            let text = serde_json::to_string_pretty(&schema)
                .map_err(|e| anyhow::anyhow!("writing the schema: {e}"))?;
            println!("{text}");
            Ok(())
        }
        Command::Tune {
            file,
            out,
            resume,
            quiet,
        } => tune::tune(&file, out, resume, quiet),
        Command::Golden {
            action:
                GoldenAction::Record {
                    task,
                    seeds,
                    steps,
                    actions,
                    out,
                },
        } => golden::record(&task, &seeds, steps, actions, &out),
        Command::Golden {
            action:
                GoldenAction::Compare {
                    task,
                    fixture,
                    tolerance,
                    start,
                },
        } => golden::compare(&task, &fixture, tolerance, start),
        Command::Train(args) => train::train(args),
        Command::Run(args) => run::run(args),
        Command::Report { dir } => run::report(&dir),
        Command::Serve { dir, port, bind } => serve::serve(&dir, &bind, port),
        Command::Render(args) => render::render(args),
        Command::Evaluate { dir, index } => evaluate::evaluate(&dir, index),
    }
}
