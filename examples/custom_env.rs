//! Add a task of your own — registered as a plugin, so TOML configs name it by type — and
//! tune DDPG+HER on it with the paper's GA.
//!
//! `cargo run --release --example custom_env`
//!
//! A task is two types: an [`EnvConfig`] (the TOML table, `type = "line_reach"`, registered
//! with `#[typetag::serde]`) that builds an [`Env`]. Nothing else in gadrl changes: the
//! trainer, the agents, the tune files and `gadrl run` experiments all take it by name.

use gadrl::core::{
    check_action, ConfigError, Env, EnvConfig, EnvError, EnvSpec, MemoryRecorder, Obs, Step,
};
use gadrl::input::parse_toml;
use gadrl::tune_file::TuneFile;
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use serde::{Deserialize, Serialize};

/// `type = "line_reach"`: move a point along a line to a random goal.
#[derive(Debug, Clone, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
struct LineReachConfig {
    /// Distance that counts as reached.
    #[serde(default = "default_tolerance")]
    tolerance: f32,
}

fn default_tolerance() -> f32 {
    0.05
}

#[typetag::serde(name = "line_reach")]
impl EnvConfig for LineReachConfig {
    fn build(&self, seed: u64) -> Result<Box<dyn Env>, EnvError> {
        self.validate()?;
        Ok(Box::new(LineReach {
            spec: EnvSpec {
                name: "line_reach".into(),
                obs_dim: 1,
                goal_dim: 1,
                action_dim: 1,
                action_low: vec![-1.0],
                action_high: vec![1.0],
                max_episode_steps: 20,
                dt: 0.1,
                epoch_episodes: 10,
            },
            tolerance: self.tolerance,
            rng: ChaCha8Rng::seed_from_u64(seed),
            x: 0.0,
            goal: 0.0,
            steps: None,
        }))
    }

    fn validate(&self) -> Result<(), ConfigError> {
        if self.tolerance > 0.0 && self.tolerance < 1.0 {
            Ok(())
        } else {
            Err(ConfigError::new("tolerance", "must be in (0, 1)"))
        }
    }
}

struct LineReach {
    spec: EnvSpec,
    tolerance: f32,
    rng: ChaCha8Rng,
    x: f32,
    goal: f32,
    /// Steps taken in the running episode; `None` before the first reset.
    steps: Option<usize>,
}

impl LineReach {
    fn obs(&self) -> Obs {
        Obs {
            observation: vec![self.x],
            achieved_goal: vec![self.x],
            desired_goal: vec![self.goal],
        }
    }
}

impl Env for LineReach {
    fn spec(&self) -> &EnvSpec {
        &self.spec
    }

    fn reset(&mut self, seed: Option<u64>) -> Result<Obs, EnvError> {
        if let Some(seed) = seed {
            self.rng = ChaCha8Rng::seed_from_u64(seed);
        }
        self.x = 0.0;
        self.goal = self.rng.gen_range(-0.8..0.8);
        self.steps = Some(0);
        Ok(self.obs())
    }

    fn step(&mut self, action: &[f32]) -> Result<Step, EnvError> {
        check_action(&self.spec, action)?;
        let steps = self.steps.ok_or(EnvError::NotRunning)?;
        if steps >= self.spec.max_episode_steps {
            return Err(EnvError::NotRunning);
        }
        self.steps = Some(steps + 1);
        self.x = (self.x + 0.1 * action[0].clamp(-1.0, 1.0)).clamp(-1.0, 1.0);
        let obs = self.obs();
        Ok(Step {
            reward: self.compute_reward(&obs.achieved_goal, &obs.desired_goal),
            is_success: (self.x - self.goal).abs() < self.tolerance,
            terminated: false,
            truncated: steps + 1 == self.spec.max_episode_steps,
            obs,
        })
    }

    fn compute_reward(&self, achieved: &[f32], desired: &[f32]) -> f32 {
        -f32::from(u8::from((achieved[0] - desired[0]).abs() >= self.tolerance))
    }
}

/// A tune file naming the new task by its type.
fn config(population: usize, generations: usize, max_epochs: u32) -> String {
    format!(
        r#"
[tune]
name = "line-reach"
optimizer = {{ type = "ga", population = {population}, generations = {generations} }}
max_epochs = {max_epochs}
stop = {{ rule = "first_reach", threshold = 0.8 }}
space = [{{ key = "polyak", low = 0.5, high = 0.99, resolution = 0.01 }}]
threads = 1

[objective]
type = "train"
n_test_episodes = 10
task = {{ type = "line_reach", tolerance = 0.05 }}
agent = {{ type = "ddpg_her", hidden = [32, 32], n_batches = 10 }}
"#
    )
}

fn run(
    population: usize,
    generations: usize,
    max_epochs: u32,
) -> Result<(), Box<dyn std::error::Error>> {
    let file: TuneFile = parse_toml(&config(population, generations, max_epochs), "the example")?;
    let mut tuner = file.build()?.tuner;
    let mut recorder = MemoryRecorder::default();
    let summary = tuner.run(
        &mut recorder,
        None,
        &mut (),
        &gadrl::core::CancelFlag::new(),
    )?;
    println!(
        "{} evaluations of DDPG+HER on line_reach ({} ran, {} cache hits)",
        summary.cost.evaluations, summary.cost.evaluated, summary.cost.cache_hits
    );
    if let Some(best) = &summary.best {
        let epochs = summary
            .best_epochs_to_target
            .map_or("never".into(), |e| format!("{e}"));
        println!("best: {} (epochs to 0.8: {epochs})", best.hyperparams);
    }
    assert_eq!(recorder.evaluations.len() as u64, summary.cost.evaluations);
    Ok(())
}

fn main() -> Result<(), Box<dyn std::error::Error>> {
    run(8, 2, 10)
}

#[cfg(test)]
mod tests {
    #[test]
    fn the_new_task_is_tuned_by_name() {
        super::run(3, 1, 2).unwrap();
    }
}
