//! `gadrl golden record`: golden trajectories of any task through gadrl's Env, in the
//! layout python/record_golden.py writes (docs/results.md), so backends can be compared.

use std::path::{Path, PathBuf};

use anyhow::Context;
use gadrl_core::golden::{self, GoldenFile, GoldenObs, GoldenRun, ReplayError};
use gadrl_core::{write_atomic, Env, EnvConfig, EnvSpec, Obs};
use gadrl_tasks::expert::Expert;
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use serde_json::json;

use super::CliError;
use crate::input::{missing_feature_hint, InputError};

/// The actions a golden run takes.
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum Actions {
    /// Uniform in the action bounds, from a ChaCha8 stream seeded with the run's seed.
    Random,
    /// The task's scripted expert (gadrl_tasks::expert::for_task).
    Expert,
    /// Held and slowly varied commands (gadrl_tasks::sustained), shaped by the run's seed.
    Sustained,
}

/// How `gadrl golden compare` starts each run.
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum StartArg {
    /// `seed` if the file was recorded by the task replaying it, else `recorded`.
    Auto,
    /// Reset with the run's seed.
    Seed,
    /// Start from the recorded reset state.
    Recorded,
}

/// The task `task`, validated and built (seed 0; runs reset with their own seeds).
pub(super) fn build_task(task: &str) -> Result<Box<dyn Env>, CliError> {
    let config: Box<dyn EnvConfig> =
        serde_json::from_value(json!({ "type": task })).map_err(|e| {
            let e = e.to_string();
            InputError(format!("--task {task}: {e}{}", missing_feature_hint(&e)))
        })?;
    config
        .validate()
        .map_err(|e| InputError(format!("--task {task}: {e}")))?;
    Ok(config.build(0).context("building the task")?)
}

impl Actions {
    /// The name a golden file records its actions by.
    fn name(self) -> &'static str {
        match self {
            Actions::Random => "random",
            Actions::Expert => "expert",
            Actions::Sustained => "sustained",
        }
    }

    /// The golden file of `task` with these actions, in `out`.
    fn path(self, out: &Path, task: &str) -> PathBuf {
        match self {
            Actions::Random => out.join(format!("{task}.json")),
            Actions::Expert => out.join(format!("{task}.expert.json")),
            Actions::Sustained => out.join(format!("{task}.sustained.json")),
        }
    }
}

/// `gadrl golden record`: a run of `task` per seed, acted by `actions`, written to `out`.
pub(super) fn record(
    task: &str,
    seeds: &[u64],
    steps: Option<usize>,
    actions: Actions,
    out: &Path,
) -> Result<(), CliError> {
    check_record(seeds, steps)?;
    let expert = match actions {
        Actions::Random | Actions::Sustained => None,
        Actions::Expert => Some(gadrl_tasks::expert::for_task(task).ok_or_else(|| {
            InputError(format!("--actions expert: {task} has no scripted expert"))
        })?),
    };
    let mut env = build_task(task)?;
    let spec = env.spec().clone();
    let steps = steps.unwrap_or(spec.max_episode_steps);
    let mut runs = Vec::new();
    for &seed in seeds {
        let actor = Actor::new(expert, actions == Actions::Sustained, seed, steps, &spec);
        runs.push(record_run(env.as_mut(), actor, seed, steps)?);
    }
    let mut versions = serde_json::Map::new();
    versions.insert("gadrl".into(), gadrl_core::VERSION.into());
    let doc = GoldenFile {
        schema: 1,
        task: task.to_string(),
        recorded_by: Some("gadrl".into()),
        actions: Some(actions.name().into()),
        versions: Some(versions),
        runs,
    };
    std::fs::create_dir_all(out)
        .map_err(|e| InputError(format!("--out: cannot write {}: {e}", out.display())))?;
    let path = actions.path(out, task);
    let bytes = serde_json::to_vec(&doc).context("serialising the trajectories")?;
    write_atomic(&path, &bytes).with_context(|| format!("writing {}", path.display()))?;
    println!("{} run(s) of {task} in {}", seeds.len(), path.display());
    Ok(())
}

/// `golden record`'s `--seeds` and `--steps`, checked before anything runs.
fn check_record(seeds: &[u64], steps: Option<usize>) -> Result<(), CliError> {
    if seeds.is_empty() {
        return Err(InputError("--seeds: give at least one seed".into()).into());
    }
    if seeds.len() > 1_000 {
        return Err(InputError(format!("--seeds: at most 1,000, got {}", seeds.len())).into());
    }
    // A fixture is a few episodes: 10^8 steps would be gigabytes of JSON.
    if let Some(n) = steps.filter(|&n| n == 0 || n > 100_000) {
        return Err(InputError(format!("--steps {n}: must be 1 to 100,000")).into());
    }
    Ok(())
}

/// What acts in one golden run: the task's expert, sustained commands, or uniform actions.
struct Actor {
    expert: Option<Expert>,
    /// The run's sustained commands, one per step.
    sustained: Option<Vec<Vec<f32>>>,
    /// The uniform actions' stream, seeded with the run's seed.
    rng: ChaCha8Rng,
    low: Vec<f32>,
    high: Vec<f32>,
}

impl Actor {
    /// The actor of the run on `seed` of `steps` steps, in `spec`'s action bounds.
    fn new(expert: Option<Expert>, sustain: bool, seed: u64, steps: usize, spec: &EnvSpec) -> Self {
        Self {
            expert,
            sustained: sustain
                .then(|| gadrl_tasks::sustained::actions(seed, steps, spec.action_low.len())),
            rng: ChaCha8Rng::seed_from_u64(seed),
            low: spec.action_low.clone(),
            high: spec.action_high.clone(),
        }
    }

    /// The action at step `t`, seeing `obs`.
    fn act(&mut self, t: usize, obs: &Obs) -> Vec<f32> {
        match (self.expert, &self.sustained) {
            (Some(expert), _) => expert(obs),
            (None, Some(sustained)) => sustained[t]
                .iter()
                .zip(self.low.iter().zip(&self.high))
                .map(|(&x, (&l, &h))| x.clamp(l, h))
                .collect(),
            (None, None) => self
                .low
                .iter()
                .zip(&self.high)
                .map(|(&l, &h)| self.rng.gen_range(l..=h))
                .collect(),
        }
    }
}

/// One golden run: reset with `seed`, then up to `steps` steps acted by `actor` (fewer if the
/// episode ends).
fn record_run(
    env: &mut dyn Env,
    mut actor: Actor,
    seed: u64,
    steps: usize,
) -> Result<GoldenRun, CliError> {
    let reset = env.reset(Some(seed)).context("reset")?;
    let mut actions = Vec::new();
    let mut recorded = Vec::new();
    let mut obs = reset.clone();
    for t in 0..steps {
        let a = actor.act(t, &obs);
        let s = env.step(&a).context("step")?;
        obs = s.obs.clone();
        recorded.push(GoldenObs::from_step(&s));
        actions.push(a);
        if s.terminated || s.truncated {
            break;
        }
    }
    Ok(GoldenRun {
        seed,
        actions,
        reset: GoldenObs::from_obs(&reset),
        steps: recorded,
    })
}

/// `gadrl golden compare`: `task` replays `fixture`'s runs, equal if no difference exceeds
/// `tolerance`.
pub(super) fn compare(
    task: &str,
    fixture: &Path,
    tolerance: f64,
    start: StartArg,
) -> Result<(), CliError> {
    let doc = read_fixture(fixture)?;
    if tolerance.is_nan() || tolerance < 0.0 {
        return Err(InputError(format!("--tolerance {tolerance}: must be ≥ 0")).into());
    }
    check_fixture_runs(fixture, &doc)?;
    let mut env = build_task(task)?;
    let start = resolve_start(start, &doc, task, env.as_mut());
    println!(
        "{task} replaying {} ({} run(s) recorded of {}), tolerance {tolerance:e}, start {}",
        fixture.display(),
        doc.runs.len(),
        doc.task,
        match start {
            golden::Start::Seed => "from the seed",
            golden::Start::Recorded => "from the recorded state",
        }
    );
    let mut worst = 0.0f64;
    for run in &doc.runs {
        worst = worst.max(replay_run(env.as_mut(), run, tolerance, start)?);
    }
    if worst <= tolerance {
        println!("equal within {tolerance:e}");
        Ok(())
    } else {
        Err(anyhow::anyhow!(
            "the task differs from the fixture beyond {tolerance:e} (largest difference {worst:.1e})"
        )
        .into())
    }
}

/// `--fixture`'s golden file, of the one schema there is.
fn read_fixture(fixture: &Path) -> Result<GoldenFile, CliError> {
    let text = std::fs::read_to_string(fixture)
        .map_err(|e| InputError(format!("--fixture {}: {e}", fixture.display())))?;
    let doc: GoldenFile = serde_json::from_str(&text).map_err(|e| {
        InputError(format!(
            "--fixture {}: not a golden file: {e}",
            fixture.display()
        ))
    })?;
    if doc.schema != 1 {
        return Err(InputError(format!("--fixture: schema {}, expected 1", doc.schema)).into());
    }
    Ok(doc)
}

/// The fixture records runs, each with a step for every action.
fn check_fixture_runs(fixture: &Path, doc: &GoldenFile) -> Result<(), CliError> {
    // A file with nothing to compare would report "equal".
    if doc.runs.is_empty() {
        return Err(InputError(format!(
            "--fixture {}: the file records no runs: nothing to compare",
            fixture.display()
        ))
        .into());
    }
    for (k, run) in doc.runs.iter().enumerate() {
        if run.actions.is_empty() || run.steps.len() != run.actions.len() {
            return Err(InputError(format!(
                "--fixture {}: run {k} (seed {}) records {} steps for {} actions: every action \
                 needs the step it led to",
                fixture.display(),
                run.seed,
                run.steps.len(),
                run.actions.len()
            ))
            .into());
        }
    }
    Ok(())
}

/// How `env` (the task `task`) starts each of `doc`'s runs, as `--start` asks.
fn resolve_start(
    start: StartArg,
    doc: &GoldenFile,
    task: &str,
    env: &mut dyn Env,
) -> golden::Start {
    match start {
        StartArg::Seed => golden::Start::Seed,
        StartArg::Recorded => golden::Start::Recorded,
        StartArg::Auto if doc.task == task => golden::Start::Seed,
        // Another task's file: its recorded state if this task can start from one.
        StartArg::Auto => match doc
            .runs
            .first()
            .map(|run| env.reset_to(&run.reset.to_obs()))
        {
            Some(Err(gadrl_core::EnvError::Unsupported(_))) => golden::Start::Seed,
            _ => golden::Start::Recorded,
        },
    }
}

/// Replays one recorded run, printing its line; its largest difference.
fn replay_run(
    env: &mut dyn Env,
    run: &GoldenRun,
    tolerance: f64,
    start: golden::Start,
) -> Result<f64, CliError> {
    let r = golden::replay(env, run, tolerance, start).map_err(|e| match e {
        ReplayError::Width { .. } => InputError(e.to_string()),
        ReplayError::Env { .. } => {
            InputError(format!("the task cannot replay the recorded run: {e}"))
        }
    })?;
    let first = r
        .first_beyond
        .map_or("none".to_string(), |t| format!("step {t}"));
    println!(
        "  seed {}: reset Δ {:.1e} (achieved {:.1e}); {} steps: max Δ observation {:.1e}, achieved goal {:.1e}, first beyond tolerance: {first}; rewards equal {}/{}, successes {}/{}",
        r.seed,
        r.reset_obs,
        r.reset_achieved,
        r.steps,
        r.max_obs,
        r.max_achieved,
        r.rewards_equal,
        r.judged,
        r.successes_equal,
        r.judged,
    );
    Ok(r.worst())
}
