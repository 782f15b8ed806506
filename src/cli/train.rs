//! `gadrl train`: one agent on one task through the Trainer; progress.csv, run.json and the
//! trained agent in `<out>/<agent>/<task>/seed-<k>/`.

use std::io::IsTerminal;
use std::path::PathBuf;

use anyhow::Context;
use gadrl_core::{
    AgentConfig, DirLock, EnvConfig, EpochRecord, Hyperparams, RunOutcome, StopRule, Trainer,
    TrainerConfig,
};
use indicatif::{ProgressBar, ProgressStyle};
use serde::de::DeserializeOwned;
use serde::Serialize;
use serde_json::json;

use super::CliError;
use crate::input::{missing_feature_hint, InputError};
use crate::run_dir::{train_run, RunSpec};

/// The files a run directory holds.
const RUN_FILES: [&str; 3] = ["progress.csv", "run.json", "agent.json"];

/// What `gadrl train` was asked.
#[derive(Debug, clap::Args)]
pub struct TrainArgs {
    /// Task type (see `gadrl list`), e.g. `point_reach`.
    #[arg(long)]
    pub task: String,
    /// Agent type, e.g. `ddpg_her`.
    #[arg(long)]
    pub agent: String,
    /// Set an agent field by key path, e.g. `--set polyak=0.8 --set her.k=8`; `--set
    /// preset=sb3` first picks the preset's defaults (DDPG's Stable-Baselines3 settings),
    /// which the other assignments then override.
    #[arg(long = "set", value_name = "KEY=VALUE")]
    pub set: Vec<String>,
    /// Set a task field by key path, e.g. `--task-set reward=dense`.
    #[arg(long = "task-set", value_name = "KEY=VALUE")]
    pub task_set: Vec<String>,
    /// Seed of the run.
    #[arg(long, default_value_t = 0)]
    pub seed: u64,
    /// Epoch cap.
    #[arg(long, default_value_t = 50)]
    pub max_epochs: u32,
    /// When the target counts as reached: `first_reach:THRESHOLD` (the first epoch with test
    /// success ≥ THRESHOLD, the paper's 0.85) or `consecutive:N:THRESHOLD` (N epochs in a
    /// row, the paper's AuboReach: `consecutive:10:1.0`).
    #[arg(long, default_value = "first_reach:0.85", value_name = "RULE")]
    pub stop: StopRule,
    /// Train to `--max-epochs` even after the target (full learning curves, as final runs
    /// need); the first epoch at the target is still recorded.
    #[arg(long)]
    pub run_to_cap: bool,
    /// Results root.
    #[arg(long, default_value = "results")]
    pub out: PathBuf,
    /// Replace the results of an earlier run in the same directory (refused without it).
    #[arg(long)]
    pub force: bool,
    /// Print only the result.
    #[arg(long)]
    pub quiet: bool,
}

/// A plugin of type `name` with its defaults, then `assignments` applied by key path.
fn plugin<T: Serialize + DeserializeOwned>(
    flag: &str,
    name: &str,
    assignments: &[String],
    set_flag: &str,
) -> Result<(T, Hyperparams), InputError> {
    // A `preset` picks the defaults the other assignments then override, so it goes into
    // the table the plugin is read from.
    let mut table = json!({ "type": name });
    let mut hp = Hyperparams::new();
    for a in assignments {
        let (k, v) = Hyperparams::parse_assignment(a)
            .map_err(|e| InputError(format!("{set_flag} {a}: {e}")))?;
        if k == "preset" {
            table["preset"] = v;
        } else {
            hp.insert(k, v);
        }
    }
    let base: T = serde_json::from_value(table).map_err(|e| {
        let e = e.to_string();
        InputError(format!("{flag} {name}: {e}{}", missing_feature_hint(&e)))
    })?;
    let configured = hp
        .apply(&base)
        .map_err(|e| InputError(format!("{set_flag}: {e}")))?;
    Ok((configured, hp))
}

fn describe_rule(rule: &StopRule) -> String {
    match rule {
        StopRule::FirstReach { threshold } => format!("success ≥ {threshold}"),
        StopRule::Consecutive { n, threshold } => {
            format!("success ≥ {threshold} for {n} consecutive epochs")
        }
    }
}

/// `gadrl train`'s input, every check passed.
struct Resolved {
    task: Box<dyn EnvConfig>,
    task_hp: Hyperparams,
    agent: Box<dyn AgentConfig>,
    agent_hp: Hyperparams,
    trainer: Trainer,
}

/// Reads and checks everything about the input; nothing is written.
fn resolve(args: &TrainArgs) -> Result<Resolved, InputError> {
    let (task, task_hp): (Box<dyn EnvConfig>, _) =
        plugin("--task", &args.task, &args.task_set, "--task-set")?;
    let (agent, agent_hp): (Box<dyn AgentConfig>, _) =
        plugin("--agent", &args.agent, &args.set, "--set")?;
    task.validate()
        .map_err(|e| InputError(format!("--task-set: {e}")))?;
    let trainer = Trainer::new(TrainerConfig {
        max_epochs: args.max_epochs,
        stop: args.stop,
        run_to_cap: args.run_to_cap,
        ..TrainerConfig::default()
    });
    trainer
        .config
        .validate()
        .map_err(|e| InputError(format!("--max-epochs/--stop: {e}")))?;
    // The agent's fields, and what depends on the task (an action scale following its
    // bounds, checked on a built env), before anything is written.
    gadrl_core::check_agent_for_task(task.as_ref(), agent.as_ref())
        .map_err(|e| InputError(format!("--set/--task: invalid config: {e}")))?;
    Ok(Resolved {
        task,
        task_hp,
        agent,
        agent_hp,
        trainer,
    })
}

/// The run directory, created and locked; an earlier run's files are refused, or removed
/// with `--force`.
fn prepare_dir(args: &TrainArgs) -> Result<(PathBuf, DirLock), CliError> {
    let dir = args
        .out
        .join(&args.agent)
        .join(&args.task)
        .join(format!("seed-{}", args.seed));
    let earlier: Vec<&str> = RUN_FILES
        .into_iter()
        .filter(|f| dir.join(f).exists())
        .collect();
    if !earlier.is_empty() && !args.force {
        return Err(InputError(format!(
            "--out: {} already holds a run ({}); pass --force to replace it, or pick another \
             --out or --seed",
            dir.display(),
            earlier.join(", ")
        ))
        .into());
    }
    std::fs::create_dir_all(&dir).map_err(|e| {
        InputError(format!(
            "--out: cannot write results to {}: {e}",
            dir.display()
        ))
    })?;
    let lock = DirLock::acquire(&dir).map_err(|e| InputError(format!("--out: {e}")))?;
    for f in earlier {
        std::fs::remove_file(dir.join(f))
            .with_context(|| format!("removing the earlier {f} (--force)"))?;
    }
    Ok((dir, lock))
}

/// Per-epoch progress: a bar on a terminal, a line per epoch otherwise, nothing if quiet.
struct EpochProgress {
    bar: Option<ProgressBar>,
    quiet: bool,
}

impl EpochProgress {
    fn new(max_epochs: u32, quiet: bool) -> Self {
        let bar = (!quiet && std::io::stderr().is_terminal()).then(|| {
            let bar = ProgressBar::new(u64::from(max_epochs));
            bar.set_style(
                ProgressStyle::with_template(
                    "{elapsed_precise} [{bar:30}] epoch {pos}/{len}, ETA {eta} {msg}",
                )
                .unwrap_or_else(|_| ProgressStyle::default_bar())
                .progress_chars("=> "),
            );
            bar
        });
        Self { bar, quiet }
    }

    fn epoch(&self, r: &EpochRecord) {
        match &self.bar {
            Some(bar) => {
                bar.set_position(u64::from(r.epoch));
                bar.set_message(format!("success {:.2}", r.test_success_rate));
            }
            None if !self.quiet => eprintln!(
                "epoch {}: success {:.2}, return {:.1}, {:.1} s",
                r.epoch, r.test_success_rate, r.test_mean_return, r.wall_s
            ),
            None => {}
        }
    }

    fn finish(&self) {
        if let Some(bar) = &self.bar {
            bar.finish_and_clear();
        }
    }
}

pub(super) fn train(args: TrainArgs) -> Result<(), CliError> {
    // Everything about the input is checked before a file is written.
    let input = resolve(&args)?;
    let (dir, lock) = prepare_dir(&args)?;
    let progress = EpochProgress::new(args.max_epochs, args.quiet);
    let spec = RunSpec {
        task: input.task.as_ref(),
        agent: input.agent.as_ref(),
        trainer: &input.trainer,
        seed: args.seed,
        hyperparams: &input.agent_hp,
        task_set: &input.task_hp,
        save_agent: true,
    };
    let result = train_run(&dir, &lock, &spec, &mut |r| progress.epoch(r));
    progress.finish();
    let (run, save_error) = result.map_err(anyhow::Error::new)?;
    if let Some(e) = save_error {
        eprintln!("warning: the trained agent was not saved: {e}");
    }
    print_outcome(&run.outcome, &args.stop, args.run_to_cap);
    println!("results in {}", dir.display());
    Ok(())
}

fn print_outcome(outcome: &RunOutcome, stop: &StopRule, run_to_cap: bool) {
    let rule = describe_rule(stop);
    match (outcome.epochs_to_target, outcome.episodes_to_target) {
        (Some(e), Some(episodes)) => println!(
            "reached {rule} at epoch {e} ({episodes} episodes, {} env steps, {:.1} s of \
             training and test; setup {:.1} s apart)",
            outcome.env_steps_to_target.unwrap_or_default(),
            outcome.wall_s_to_target.unwrap_or_default(),
            outcome.setup_s
        ),
        (Some(e), None) => println!("reached {rule} at epoch {e}"),
        (None, _) => println!("did not reach {rule} in {} epochs", outcome.epochs_run),
    }
    if run_to_cap {
        if let Some(rate) = outcome.final_success_rate {
            println!(
                "final success rate {rate:.2} after {} epochs",
                outcome.epochs_run
            );
        }
    }
}
