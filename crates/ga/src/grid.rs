//! A sweep over one or two parameters (the paper's Fig. 1: 11 values of polyak).

use gadrl_core::{
    Candidate, ConfigError, Hyperparams, Optimizer, OptimizerConfig, OptimizerContext,
    OptimizerError, ParamSpec, Scored, SearchSpace,
};
use serde::{Deserialize, Serialize};

use crate::common::{load_state, save_state};
use crate::must_beat::update_best;

/// `optimizer = { type = "grid", points = 11 }`: evenly spaced values from `low` to `high`
/// of each searched parameter (log-spaced for log parameters); two parameters give the
/// points × points product.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct GridConfig {
    /// Values per parameter, ends included.
    pub points: usize,
}

impl Default for GridConfig {
    fn default() -> Self {
        Self { points: 11 }
    }
}

fn check_space(space: &SearchSpace) -> Result<(), ConfigError> {
    if !(1..=2).contains(&space.params.len()) {
        return Err(ConfigError::new(
            "space",
            format!(
                "the grid sweeps one or two parameters; the space has {}",
                space.params.len()
            ),
        ));
    }
    Ok(())
}

fn values(p: &ParamSpec, points: usize) -> Vec<f64> {
    (0..points)
        .map(|i| {
            let frac = if points == 1 {
                0.0
            } else {
                i as f64 / (points - 1) as f64
            };
            let v = match p.scale {
                gadrl_core::Scale::Linear => p.low + frac * (p.high - p.low),
                gadrl_core::Scale::Log => (p.low.ln() + frac * (p.high.ln() - p.low.ln())).exp(),
            };
            p.snap(v)
        })
        .collect()
}

/// The most candidates a grid may have (points, or points² over two keys).
pub const MAX_GRID_CANDIDATES: u64 = 100_000;

#[typetag::serde(name = "grid")]
impl OptimizerConfig for GridConfig {
    fn build(&self, context: &OptimizerContext) -> Result<Box<dyn Optimizer>, OptimizerError> {
        self.validate()?;
        check_space(&context.space)?;
        // Checked before any point is built: 4,096 points over two keys would be 16.7 M.
        let total = self.max_candidates(&context.space).unwrap_or(0);
        if total > MAX_GRID_CANDIDATES {
            return Err(ConfigError::new(
                "points",
                format!(
                    "{} points over {} keys make {total} candidates, more than a grid may have \
                     ({MAX_GRID_CANDIDATES})",
                    self.points,
                    context.space.params.len()
                ),
            )
            .into());
        }
        let params = &context.space.params;
        let first = values(&params[0], self.points);
        let mut points: Vec<Hyperparams> = Vec::new();
        let second = params.get(1).map(|p| values(p, self.points));
        for a in &first {
            match &second {
                None => {
                    let mut hp = Hyperparams::new();
                    hp.insert(params[0].key.clone(), *a);
                    points.push(hp);
                }
                Some(second) => {
                    for b in second {
                        let mut hp = Hyperparams::new();
                        hp.insert(params[0].key.clone(), *a);
                        hp.insert(params[1].key.clone(), *b);
                        points.push(hp);
                    }
                }
            }
        }
        for hp in &mut points {
            hp.extend(&context.space.fixed);
        }
        Ok(Box::new(Grid {
            points,
            state: GridState::default(),
        }))
    }

    fn validate(&self) -> Result<(), ConfigError> {
        // Two parameters at most: points² evaluations.
        ConfigError::count("points", self.points as u64, 1 << 12)
    }

    fn max_candidates(&self, space: &SearchSpace) -> Option<u64> {
        Some((self.points as u64).pow(space.params.len().clamp(1, 2) as u32))
    }
}

#[derive(Debug, Clone, Default, Serialize, Deserialize)]
struct GridState {
    asked: bool,
    told: bool,
    best: Option<Scored>,
}

/// Every grid point in one batch.
#[derive(Debug)]
pub struct Grid {
    points: Vec<Hyperparams>,
    state: GridState,
}

impl Grid {
    fn candidates(&self) -> Vec<Candidate> {
        self.points
            .iter()
            .enumerate()
            .map(|(i, hp)| Candidate {
                index: i as u64,
                genome: None,
                hyperparams: hp.clone(),
                must_beat: None,
            })
            .collect()
    }
}

impl Optimizer for Grid {
    fn ask(&mut self) -> Result<Vec<Candidate>, OptimizerError> {
        if self.state.told {
            return Ok(Vec::new());
        }
        self.state.asked = true;
        Ok(self.candidates())
    }

    fn tell(&mut self, fitness: &[f64]) -> Result<(), OptimizerError> {
        if !self.state.asked || self.state.told || fitness.len() != self.points.len() {
            return Err(OptimizerError::TellMismatch {
                asked: if self.state.asked && !self.state.told {
                    self.points.len()
                } else {
                    0
                },
                got: fitness.len(),
            });
        }
        for (c, f) in self.candidates().iter().zip(fitness) {
            update_best(&mut self.state.best, c, *f);
        }
        self.state.told = true;
        Ok(())
    }

    fn best(&self) -> Option<Scored> {
        self.state.best.clone()
    }

    fn is_finished(&self) -> bool {
        self.state.told
    }

    fn save_state(&self) -> Result<serde_json::Value, OptimizerError> {
        save_state(&self.state)
    }

    fn load_state(&mut self, state: serde_json::Value) -> Result<(), OptimizerError> {
        self.state = load_state(state)?;
        Ok(())
    }
}
