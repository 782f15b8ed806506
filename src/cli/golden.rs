//! `gadrl golden record`: golden trajectories of any task through gadrl's Env, in the
//! layout python/record_golden.py writes (docs/results.md), so backends can be compared.

use std::path::Path;

use anyhow::Context;
use gadrl_core::golden::{self, GoldenFile, GoldenObs, GoldenRun, ReplayError};
use gadrl_core::{write_atomic, Env, EnvConfig};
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

pub(super) fn record(
    task: &str,
    seeds: &[u64],
    steps: Option<usize>,
    actions: Actions,
    out: &Path,
) -> Result<(), CliError> {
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
    let expert = match actions {
        Actions::Random | Actions::Sustained => None,
        Actions::Expert => Some(gadrl_tasks::expert::for_task(task).ok_or_else(|| {
            InputError(format!("--actions expert: {task} has no scripted expert"))
        })?),
    };
    let sustain = actions == Actions::Sustained;
    let mut env = build_task(task)?;
    let spec = env.spec().clone();
    let steps = steps.unwrap_or(spec.max_episode_steps);
    let mut runs = Vec::new();
    for &seed in seeds {
        let reset = env.reset(Some(seed)).context("reset")?;
        let mut rng = ChaCha8Rng::seed_from_u64(seed);
        let mut actions = Vec::new();
        let mut recorded = Vec::new();
        let mut obs = reset.clone();
        let sustained =
            sustain.then(|| gadrl_tasks::sustained::actions(seed, steps, spec.action_low.len()));
        for t in 0..steps {
            let a: Vec<f32> = match (expert, &sustained) {
                (Some(expert), _) => expert(&obs),
                (None, Some(sustained)) => sustained[t]
                    .iter()
                    .zip(spec.action_low.iter().zip(&spec.action_high))
                    .map(|(&x, (&l, &h))| x.clamp(l, h))
                    .collect(),
                (None, None) => spec
                    .action_low
                    .iter()
                    .zip(&spec.action_high)
                    .map(|(&l, &h)| rng.gen_range(l..=h))
                    .collect(),
            };
            let s = env.step(&a).context("step")?;
            obs = s.obs.clone();
            recorded.push(GoldenObs::from_step(&s));
            actions.push(a);
            if s.terminated || s.truncated {
                break;
            }
        }
        runs.push(GoldenRun {
            seed,
            actions,
            reset: GoldenObs::from_obs(&reset),
            steps: recorded,
        });
    }
    let mut versions = serde_json::Map::new();
    versions.insert("gadrl".into(), gadrl_core::VERSION.into());
    let doc = GoldenFile {
        schema: 1,
        task: task.to_string(),
        recorded_by: Some("gadrl".into()),
        actions: Some(
            match actions {
                Actions::Random => "random",
                Actions::Expert => "expert",
                Actions::Sustained => "sustained",
            }
            .into(),
        ),
        versions: Some(versions),
        runs,
    };
    std::fs::create_dir_all(out)
        .map_err(|e| InputError(format!("--out: cannot write {}: {e}", out.display())))?;
    let path = match actions {
        Actions::Random => out.join(format!("{task}.json")),
        Actions::Expert => out.join(format!("{task}.expert.json")),
        Actions::Sustained => out.join(format!("{task}.sustained.json")),
    };
    let bytes = serde_json::to_vec(&doc).context("serialising the trajectories")?;
    write_atomic(&path, &bytes).with_context(|| format!("writing {}", path.display()))?;
    println!("{} run(s) of {task} in {}", seeds.len(), path.display());
    Ok(())
}

pub(super) fn compare(
    task: &str,
    fixture: &Path,
    tolerance: f64,
    start: StartArg,
) -> Result<(), CliError> {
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
    if tolerance.is_nan() || tolerance < 0.0 {
        return Err(InputError(format!("--tolerance {tolerance}: must be ≥ 0")).into());
    }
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
    let mut env = build_task(task)?;
    let start = match start {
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
    };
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
        let r = golden::replay(env.as_mut(), run, tolerance, start).map_err(|e| match e {
            ReplayError::Width { .. } => InputError(e.to_string()),
            ReplayError::Env { .. } => {
                InputError(format!("the task cannot replay the recorded run: {e}"))
            }
        })?;
        worst = worst.max(r.worst());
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
