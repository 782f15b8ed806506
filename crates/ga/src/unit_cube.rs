//! The search space as a unit cube, for optimizers that search continuously (TPE, CMA-ES):
//! coordinate `u ∈ [0, 1]` of a parameter is its position between `low` and `high` in its
//! scale (log for log parameters), rounded to the parameter's `bits` levels — the values a
//! binary genome of the same space decodes to, so every optimizer searches the same points.

use gadrl_core::{Candidate, Hyperparams, Scored, SearchSpace};
use serde::{Deserialize, Serialize};

use crate::encoding::{from_unit, to_unit};
use crate::must_beat::{enter_top, kth_best, update_best};

/// The hyperparameters at unit-cube point `u` (one coordinate per parameter, clamped).
pub fn decode_unit(space: &SearchSpace, u: &[f64]) -> Hyperparams {
    let mut hp = Hyperparams::new();
    for (p, &x) in space.params.iter().zip(u) {
        let levels = ((1u64 << p.bits.min(52)) - 1) as f64;
        let frac = (x.clamp(0.0, 1.0) * levels).round() / levels;
        let (lo, hi) = (to_unit(p.scale, p.low), to_unit(p.scale, p.high));
        hp.insert(
            p.key.clone(),
            p.snap(from_unit(p.scale, lo + frac * (hi - lo))),
        );
    }
    hp.extend(&space.fixed);
    hp
}

/// The unit-cube point of `hp`'s values of the space's keys: the inverse of
/// [`decode_unit`] on the grid (each value clamped to its range and rounded to its nearest
/// level), so `decode_unit(encode_unit(hp))` is `hp` put on the grid.
pub fn encode_unit(
    space: &SearchSpace,
    hp: &Hyperparams,
) -> Result<Vec<f64>, gadrl_core::OptimizerError> {
    space
        .params
        .iter()
        .map(|p| {
            let v = hp
                .get_f64(&p.key)
                .ok_or_else(|| gadrl_core::EncodingError::Missing(p.key.clone()))?
                .clamp(p.low, p.high);
            let levels = ((1u64 << p.bits.min(52)) - 1) as f64;
            let (lo, hi) = (to_unit(p.scale, p.low), to_unit(p.scale, p.high));
            let frac = if hi > lo {
                (to_unit(p.scale, v) - lo) / (hi - lo)
            } else {
                0.0
            };
            Ok((frac.clamp(0.0, 1.0) * levels).round() / levels)
        })
        .collect()
}

/// One told point.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub(crate) struct Observation {
    pub u: Vec<f64>,
    #[serde(with = "gadrl_core::fitness_serde")]
    pub fitness: f64,
}

/// What every unit-cube optimizer keeps: the asked batch, the told points, the best and
/// the `keep` best (the pruning bound's rank).
#[derive(Debug, Clone, Default, Serialize, Deserialize)]
pub(crate) struct Ledger {
    pub next_index: u64,
    /// The asked batch with its points, until told.
    pub pending: Vec<(Candidate, Vec<f64>)>,
    pub observations: Vec<Observation>,
    pub best: Option<Scored>,
    pub top: Vec<Scored>,
}

impl Ledger {
    /// A candidate at `u`, bounded by the `rank`-th best known when its batch is asked
    /// (`rank` 0: unbounded); `top` holds the best `rank` (see [`Ledger::tell`]).
    pub fn candidate(&mut self, space: &SearchSpace, u: Vec<f64>, rank: usize) -> Candidate {
        let c = Candidate {
            index: self.next_index,
            genome: None,
            hyperparams: decode_unit(space, &u),
            must_beat: if rank == 0 {
                None
            } else {
                kth_best(&self.top, rank)
            },
        };
        self.next_index += 1;
        self.pending.push((c.clone(), u));
        c
    }

    /// Takes the pending batch's fitnesses (in ask order), keeping the best `rank` points
    /// for the bounds; returns its points and fitnesses.
    pub fn tell(
        &mut self,
        fitness: &[f64],
        rank: usize,
    ) -> Result<Vec<Observation>, gadrl_core::OptimizerError> {
        if fitness.len() != self.pending.len() {
            return Err(gadrl_core::OptimizerError::TellMismatch {
                asked: self.pending.len(),
                got: fitness.len(),
            });
        }
        let mut told = Vec::with_capacity(fitness.len());
        for ((c, u), &f) in std::mem::take(&mut self.pending).into_iter().zip(fitness) {
            update_best(&mut self.best, &c, f);
            enter_top(&mut self.top, rank.max(1), &c, f);
            told.push(Observation { u, fitness: f });
        }
        self.observations.extend(told.iter().cloned());
        Ok(told)
    }

    /// Whether all `evaluations` were asked and told.
    pub fn finished(&self, evaluations: usize) -> bool {
        self.pending.is_empty() && self.next_index >= evaluations as u64
    }

    /// The pending batch's candidates.
    pub fn asked(&self) -> Vec<Candidate> {
        self.pending.iter().map(|(c, _)| c.clone()).collect()
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use gadrl_core::ParamSpec;

    #[test]
    fn the_cube_decodes_to_the_binary_genomes_values() {
        let space = SearchSpace::new(vec![
            ParamSpec::linear("a", 0.0, 1.0, 2, None),
            ParamSpec::log("b", 1e-4, 1e-2, 11),
        ]);
        let hp = decode_unit(&space, &[0.4, 0.5]);
        // 2 bits: levels 0, 1/3, 2/3, 1 — 0.4 rounds to 1/3.
        assert!((hp.get("a").unwrap().as_f64().unwrap() - 1.0 / 3.0).abs() < 1e-12);
        let b = hp.get("b").unwrap().as_f64().unwrap();
        assert!((b.log10() + 3.0).abs() < 1e-3, "{b}");
        let hp = decode_unit(&space, &[-3.0, 7.0]);
        assert_eq!(hp.get("a").unwrap().as_f64(), Some(0.0));
        assert!((hp.get("b").unwrap().as_f64().unwrap() - 1e-2).abs() < 1e-12);
    }
}
