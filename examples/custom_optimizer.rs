//! Plug a new optimizer in behind the `Optimizer` trait — here a (1+λ) hill climber — and
//! run it through the same driver, cache and result files as the GA.
//!
//! `cargo run --release --example custom_optimizer`
//!
//! An optimizer only steps (ask a batch, be told its fitnesses, save and load its state);
//! the `Tuner` owns the loop, the records and resume. Registering its config with
//! `#[typetag::serde]` lets tune files and experiments name it: `type = "hill_climb"`.

use gadrl::core::{
    Candidate, ConfigError, Hyperparams, MemoryRecorder, Optimizer, OptimizerConfig,
    OptimizerContext, OptimizerError, Scored, SearchSpace,
};
use gadrl::input::parse_toml;
use gadrl::tune_file::TuneFile;
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use serde::{Deserialize, Serialize};

/// `type = "hill_climb"`: from the middle of the space, each step tries `lambda` Gaussian
/// neighbours and moves to the best if it is fitter.
#[derive(Debug, Clone, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
struct HillClimbConfig {
    steps: usize,
    lambda: usize,
    /// Neighbour spread as a fraction of each range.
    sigma: f64,
}

#[typetag::serde(name = "hill_climb")]
impl OptimizerConfig for HillClimbConfig {
    fn build(&self, context: &OptimizerContext) -> Result<Box<dyn Optimizer>, OptimizerError> {
        self.validate()?;
        let centre = context
            .space
            .params
            .iter()
            .map(|p| (p.low + p.high) / 2.0)
            .collect();
        Ok(Box::new(HillClimb {
            config: self.clone(),
            space: context.space.clone(),
            state: State {
                rng: ChaCha8Rng::seed_from_u64(context.seed),
                current: centre,
                best: None,
                asked: Vec::new(),
                next_index: 0,
                steps_done: 0,
            },
        }))
    }

    fn validate(&self) -> Result<(), ConfigError> {
        ConfigError::count("steps", self.steps as u64, 100_000)?;
        ConfigError::count("lambda", self.lambda as u64, 1_000)?;
        if !(self.sigma > 0.0 && self.sigma <= 1.0) {
            return Err(ConfigError::new("sigma", "must be in (0, 1]"));
        }
        Ok(())
    }

    fn max_candidates(&self, _space: &SearchSpace) -> Option<u64> {
        Some((self.steps * self.lambda) as u64)
    }
}

/// Everything a checkpoint must hold to continue exactly.
#[derive(Debug, Clone, Serialize, Deserialize)]
struct State {
    rng: ChaCha8Rng,
    current: Vec<f64>,
    best: Option<Scored>,
    asked: Vec<Candidate>,
    next_index: u64,
    steps_done: usize,
}

struct HillClimb {
    config: HillClimbConfig,
    space: SearchSpace,
    state: State,
}

impl Optimizer for HillClimb {
    fn ask(&mut self) -> Result<Vec<Candidate>, OptimizerError> {
        if self.is_finished() {
            return Ok(Vec::new());
        }
        let s = &mut self.state;
        s.asked = (0..self.config.lambda)
            .map(|_| {
                let mut hp = self.space.fixed.clone();
                for (p, &x) in self.space.params.iter().zip(&s.current) {
                    let step =
                        self.config.sigma * (p.high - p.low) * (s.rng.gen::<f64>() * 2.0 - 1.0);
                    hp.insert(p.key.clone(), p.snap((x + step).clamp(p.low, p.high)));
                }
                let index = s.next_index;
                s.next_index += 1;
                Candidate {
                    index,
                    genome: None,
                    hyperparams: hp,
                    must_beat: None,
                }
            })
            .collect();
        Ok(s.asked.clone())
    }

    fn tell(&mut self, fitness: &[f64]) -> Result<(), OptimizerError> {
        let s = &mut self.state;
        if fitness.len() != s.asked.len() {
            return Err(OptimizerError::TellMismatch {
                asked: s.asked.len(),
                got: fitness.len(),
            });
        }
        for (c, &f) in s.asked.iter().zip(fitness) {
            if s.best.as_ref().is_none_or(|b| f > b.fitness) {
                s.best = Some(Scored::new(c, f));
                s.current = self
                    .space
                    .params
                    .iter()
                    .map(|p| c.hyperparams.get_f64(&p.key).unwrap_or(p.low))
                    .collect();
            }
        }
        s.asked.clear();
        s.steps_done += 1;
        Ok(())
    }

    fn best(&self) -> Option<Scored> {
        self.state.best.clone()
    }

    fn is_finished(&self) -> bool {
        self.state.steps_done >= self.config.steps
    }

    fn save_state(&self) -> Result<serde_json::Value, OptimizerError> {
        serde_json::to_value(&self.state).map_err(|e| OptimizerError::State(e.to_string()))
    }

    fn load_state(&mut self, state: serde_json::Value) -> Result<(), OptimizerError> {
        self.state =
            serde_json::from_value(state).map_err(|e| OptimizerError::State(e.to_string()))?;
        Ok(())
    }
}

fn run(steps: usize) -> Result<Hyperparams, Box<dyn std::error::Error>> {
    let text = format!(
        r#"
[tune]
optimizer = {{ type = "hill_climb", steps = {steps}, lambda = 4, sigma = 0.3 }}
space = [
  {{ key = "polyak", low = 0.5, high = 0.999, resolution = 0.001 }},
  {{ key = "gamma", low = 0.9, high = 0.999, resolution = 0.001 }},
]
threads = 1

[objective]
type = "sphere"
target = {{ polyak = 0.95, gamma = 0.98 }}
"#
    );
    let file: TuneFile = parse_toml(&text, "the example")?;
    let mut tuner = file.build()?.tuner;
    let mut recorder = MemoryRecorder::default();
    let summary = tuner.run(
        &mut recorder,
        None,
        &mut (),
        &gadrl::core::CancelFlag::new(),
    )?;
    let best = summary.best.ok_or("nothing was evaluated")?;
    println!(
        "{} evaluations; best {} (fitness {:.5})",
        summary.cost.evaluations, best.hyperparams, best.fitness
    );
    Ok(best.hyperparams)
}

fn main() -> Result<(), Box<dyn std::error::Error>> {
    run(30).map(|_| ())
}

#[cfg(test)]
mod tests {
    #[test]
    fn the_hill_climber_closes_in_on_the_target() {
        let best = super::run(25).unwrap();
        let polyak = best.get_f64("polyak").unwrap();
        assert!((polyak - 0.95).abs() < 0.05, "{polyak}");
    }
}
