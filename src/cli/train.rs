//! `gadrl train`: one agent on one task through the Trainer; progress.csv, run.json and the
//! trained agent in `<out>/<agent>/<task>/seed-<k>/`.

use std::fs::File;
use std::io::{BufWriter, IsTerminal, Write};
use std::path::PathBuf;
use std::time::Instant;

use anyhow::Context;
use gadrl_core::{
    write_atomic, AgentConfig, DirLock, EnvConfig, EpochRecord, Hyperparams, StopRule, Trainer,
    TrainerConfig,
};
use indicatif::{ProgressBar, ProgressStyle};
use serde::de::DeserializeOwned;
use serde::Serialize;
use serde_json::json;

use super::CliError;
use crate::input::{missing_feature_hint, InputError};

/// Version of the run.json layout (docs/results.md).
pub const RUN_SCHEMA: u32 = 2;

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

fn host() -> serde_json::Value {
    json!({
        "os": std::env::consts::OS,
        "arch": std::env::consts::ARCH,
        "cpus": std::thread::available_parallelism().map_or(1, |n| n.get()),
        "rayon_threads": rayon::current_num_threads(),
    })
}

pub(super) fn train(args: TrainArgs) -> Result<(), CliError> {
    // Everything about the input is checked before a file is written.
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
    let _lock = DirLock::acquire(&dir).map_err(|e| InputError(format!("--out: {e}")))?;
    for f in earlier {
        std::fs::remove_file(dir.join(f))
            .with_context(|| format!("removing the earlier {f} (--force)"))?;
    }

    let progress_path = dir.join("progress.csv");
    let mut csv = BufWriter::new(
        File::create(&progress_path)
            .with_context(|| format!("creating {}", progress_path.display()))?,
    );
    // The agent's own losses and diagnostics follow the common columns, named by the agent.
    let diagnostics = agent.diagnostic_names();
    let mut header =
        "epoch,env_steps,episodes,gradient_steps,wall_s,env_s,test_success_rate,test_mean_return"
            .to_string();
    for name in &diagnostics {
        header.push(',');
        header.push_str(name);
    }
    writeln!(csv, "{header}").context("writing progress.csv")?;
    csv.flush().context("writing progress.csv")?;

    let bar = (!args.quiet && std::io::stderr().is_terminal()).then(|| {
        let bar = ProgressBar::new(u64::from(args.max_epochs));
        bar.set_style(
            ProgressStyle::with_template(
                "{elapsed_precise} [{bar:30}] epoch {pos}/{len}, ETA {eta} {msg}",
            )
            .unwrap_or_else(|_| ProgressStyle::default_bar())
            .progress_chars("=> "),
        );
        bar
    });
    let mut csv_error: Option<std::io::Error> = None;
    let start = Instant::now();
    let mut on_epoch = |r: &EpochRecord| {
        let mut line = format!(
            "{},{},{},{},{:.3},{:.3},{},{}",
            r.epoch,
            r.env_steps,
            r.episodes,
            r.gradient_steps,
            r.wall_s,
            r.env_s,
            r.test_success_rate,
            r.test_mean_return
        );
        for name in &diagnostics {
            line.push(',');
            // Empty where the epoch measured nothing (an on-policy epoch without an update).
            if let Some((_, v)) = r.diagnostics.iter().find(|(n, _)| n == name) {
                if v.is_finite() {
                    line.push_str(&v.to_string());
                }
            }
        }
        let line = writeln!(csv, "{line}").and_then(|()| csv.flush());
        if let Err(e) = line {
            csv_error.get_or_insert(e);
        }
        match &bar {
            Some(bar) => {
                bar.set_position(u64::from(r.epoch));
                bar.set_message(format!("success {:.2}", r.test_success_rate));
            }
            None if !args.quiet => eprintln!(
                "epoch {}: success {:.2}, return {:.1}, {:.1} s",
                r.epoch, r.test_success_rate, r.test_mean_return, r.wall_s
            ),
            None => {}
        }
    };
    let result = trainer.run_keeping_agent(
        task.as_ref(),
        agent.as_ref(),
        args.seed,
        None,
        &mut on_epoch,
    );
    if let Some(bar) = &bar {
        bar.finish_and_clear();
    }
    if let Some(e) = csv_error {
        return Err(anyhow::Error::new(e).context("writing progress.csv").into());
    }
    let (outcome, learner) = result.context("training failed")?;

    // The paper's measures at the target epoch: episodes, env steps, running time.
    let at_target = outcome
        .epochs_to_target
        .and_then(|e| outcome.records.get(e as usize - 1));
    let saved = learner.save(&dir.join("agent.json"));
    let mut hyperparams = serde_json::Map::new();
    for (k, v) in agent_hp.iter() {
        hyperparams.insert(k.to_string(), v.clone());
    }
    let mut task_set = serde_json::Map::new();
    for (k, v) in task_hp.iter() {
        task_set.insert(k.to_string(), v.clone());
    }
    let run = json!({
        "schema": RUN_SCHEMA,
        "gadrl_version": gadrl_core::VERSION,
        "git_revision": option_env!("GADRL_GIT_REVISION"),
        "seed": args.seed,
        "config": {
            "task": &task,
            "agent": &agent,
            "trainer": {
                "max_epochs": args.max_epochs,
                "stop": trainer.config.stop,
                "run_to_cap": args.run_to_cap,
                "n_test_episodes": trainer.config.n_test_episodes,
                "workers": agent.workers(),
            },
        },
        "hyperparams": hyperparams,
        "task_set": task_set,
        "host": host(),
        "outcome": {
            "epochs_to_target": outcome.epochs_to_target,
            "epochs_run": outcome.records.len(),
            "final_success_rate": outcome.records.last().map(|r| r.test_success_rate),
            "episodes_to_target": at_target.map(|r| r.episodes),
            "env_steps_to_target": at_target.map(|r| r.env_steps),
            "wall_s_to_target": at_target.map(|r| r.wall_s),
            "setup_s": outcome.setup_s,
            "train_wall_s": outcome.records.last().map_or(0.0, |r| r.wall_s),
            "train_env_s": outcome.records.last().map_or(0.0, |r| r.env_s),
            "wall_s": start.elapsed().as_secs_f64(),
        },
        "agent_file": saved.as_ref().ok().map(|_| "agent.json"),
    });
    let bytes = serde_json::to_vec_pretty(&run).context("serialising run.json")?;
    write_atomic(&dir.join("run.json"), &bytes).context("writing run.json")?;
    if let Err(e) = saved {
        eprintln!("warning: the trained agent was not saved: {e}");
    }
    let rule = describe_rule(&args.stop);
    match (outcome.epochs_to_target, at_target) {
        (Some(e), Some(r)) => println!(
            "reached {rule} at epoch {e} ({} episodes, {} env steps, {:.1} s of training and \
             test; setup {:.1} s apart)",
            r.episodes, r.env_steps, r.wall_s, outcome.setup_s
        ),
        (Some(e), None) => println!("reached {rule} at epoch {e}"),
        (None, _) => println!("did not reach {rule} in {} epochs", outcome.records.len()),
    }
    if args.run_to_cap {
        if let Some(last) = outcome.records.last() {
            println!(
                "final success rate {:.2} after {} epochs",
                last.test_success_rate, last.epoch
            );
        }
    }
    println!("results in {}", dir.display());
    Ok(())
}
