//! `gadrl render`: one episode of a task drawn step by step (orthographic views from above
//! and from the front) into an animated GIF or PNG frames, acted by a saved agent or the
//! task's scripted expert.

use std::path::{Path, PathBuf};

use anyhow::Context;
use gadrl_core::{ActMode, Agent, Env};

use super::golden::build_task;
use super::CliError;
use crate::input::InputError;
use crate::render::{self, Frame};

/// `gadrl render`'s arguments.
#[derive(Debug, clap::Args)]
pub struct RenderArgs {
    /// Task type with a physical world, e.g. `rapier.fetch_push`.
    #[arg(long)]
    pub task: String,
    /// A saved agent (`agent.json` of `gadrl train`) to act greedily; without it the task's
    /// scripted expert acts.
    #[arg(long)]
    pub agent_file: Option<PathBuf>,
    /// Seed of the episode's reset.
    #[arg(long, default_value_t = 0)]
    pub seed: u64,
    /// `run.gif` for an animated GIF; any other path is a directory for `frame-0000.png`, ….
    #[arg(long)]
    pub out: PathBuf,
}

/// The saved agent at `path`, built for `env`'s spec and loaded.
fn load_agent(path: &Path, env: &dyn Env) -> Result<Box<dyn Agent>, CliError> {
    crate::saved_agent::load(path, env.spec())
        .map_err(|e| InputError(format!("--agent-file {}: {e}", path.display())).into())
}

/// Runs `gadrl render`.
pub(super) fn render(args: RenderArgs) -> Result<(), CliError> {
    let mut env = build_task(&args.task)?;
    if env.scene().is_none() {
        return Err(InputError(format!(
            "--task {}: the task has no physical world to draw (try a rapier.* task)",
            args.task
        ))
        .into());
    }
    let mut agent = match &args.agent_file {
        Some(path) => Some(load_agent(path, env.as_ref())?),
        None => None,
    };
    let expert = gadrl_tasks::expert::for_task(&args.task);
    if agent.is_none() && expert.is_none() {
        return Err(InputError(format!(
            "--task {}: no scripted expert; give --agent-file",
            args.task
        ))
        .into());
    }
    check_writable(&args.out)?;
    let mut obs = env.reset(Some(args.seed)).context("resetting the task")?;
    let scene = |env: &dyn Env| env.scene().unwrap_or_default();
    let mut frames = vec![Frame {
        scene: scene(env.as_ref()),
        success: false,
    }];
    let mut action = vec![0.0f32; env.spec().action_dim];
    let mut successes = 0;
    for _ in 0..env.spec().max_episode_steps {
        match (&mut agent, expert) {
            (Some(agent), _) => agent
                .act(&obs, ActMode::Greedy, &mut action)
                .context("the agent's action")?,
            (None, Some(expert)) => action.copy_from_slice(&expert(&obs)),
            (None, None) => unreachable!("checked above"),
        }
        let step = env.step(&action).context("stepping the task")?;
        successes += usize::from(step.is_success);
        frames.push(Frame {
            scene: scene(env.as_ref()),
            success: step.is_success,
        });
        obs = step.obs;
        if step.terminated || step.truncated {
            break;
        }
    }
    let is_gif = args
        .out
        .extension()
        .is_some_and(|e| e.eq_ignore_ascii_case("gif"));
    if is_gif {
        render::write_gif(&args.out, &frames, env.spec().dt).map_err(anyhow::Error::from)?;
    } else {
        render::write_pngs(&args.out, &frames).map_err(anyhow::Error::from)?;
    }
    println!(
        "{} frames of {} (seed {}, {} by {}; success on {successes} of {} steps, last {}) in {}",
        frames.len(),
        args.task,
        args.seed,
        if agent.is_some() { "acted" } else { "scripted" },
        if agent.is_some() {
            "the saved agent"
        } else {
            "the task's expert"
        },
        frames.len() - 1,
        frames.last().is_some_and(|f| f.success),
        args.out.display()
    );
    Ok(())
}

/// Checks before anything is rendered that `--out` can be written: a GIF's directory (a
/// probe file made and removed there), or the PNG directory (created if missing).
fn check_writable(out: &std::path::Path) -> Result<(), CliError> {
    let is_gif = out
        .extension()
        .is_some_and(|e| e.eq_ignore_ascii_case("gif"));
    let dir = if is_gif {
        match out.parent() {
            Some(p) if !p.as_os_str().is_empty() => p.to_path_buf(),
            _ => std::path::PathBuf::from("."),
        }
    } else {
        std::fs::create_dir_all(out)
            .map_err(|e| InputError(format!("--out: cannot create {}: {e}", out.display())))?;
        out.to_path_buf()
    };
    let probe = dir.join(format!(".gadrl-render-probe.{}", std::process::id()));
    std::fs::OpenOptions::new()
        .write(true)
        .create_new(true)
        .open(&probe)
        .and_then(|_| std::fs::remove_file(&probe))
        .map_err(|e| {
            InputError(format!(
                "--out {}: cannot write into its directory {}: {e}",
                out.display(),
                dir.display()
            ))
        })?;
    Ok(())
}
