//! The bound a candidate must beat ([`Candidate::must_beat`]) and the best so far, one rule
//! for every optimizer of this crate.
//!
//! Exact pruning: the tune's result is its best `keep` candidates
//! ([`gadrl_core::OptimizerContext::keep`]: 1, or a study's `reevaluate_top`), ranked by
//! fitness with ties to the earlier index. A candidate can enter them only by strictly
//! beating the `keep`-th best fitness told before it was asked (every one of those `keep`
//! candidates has an earlier index and the `keep`-th best only rises), so that fitness is its
//! bound ([`kth_best`] over the [`enter_top`] list): `None` while fewer than `keep`
//! fitnesses are known. Random search, TPE and CMA-ES bound their candidates so; the GA's
//! steady states bound a child by the fitness of the worst member it must strictly beat to
//! enter the population (`Ga::must_beat` in `ga.rs`).

use gadrl_core::{Candidate, Scored};

/// Whether `s` is the point `c` (the tune's cache key: the genome, else the hyperparameters).
fn same_point(s: &Scored, c: &Candidate) -> bool {
    match (&s.genome, &c.genome) {
        (Some(a), Some(b)) => a == b,
        (None, None) => s.hyperparams == c.hyperparams,
        _ => false,
    }
}

/// Enters `candidate`'s told `fitness` into `top`, the best `keep` so far in the order a
/// study's top-k takes them: fitness descending, ties to the earlier index. Skipped: a failed
/// (non-finite) fitness, and a point already in `top` (a repeated genome is a cache copy of
/// the same record, which the top-k does not count twice).
pub(crate) fn enter_top(top: &mut Vec<Scored>, keep: usize, candidate: &Candidate, fitness: f64) {
    if !fitness.is_finite() || top.iter().any(|s| same_point(s, candidate)) {
        return;
    }
    let at = top
        .iter()
        .position(|s| fitness > s.fitness || (fitness == s.fitness && candidate.index < s.index))
        .unwrap_or(top.len());
    if at < keep {
        top.insert(at, Scored::new(candidate, fitness));
        top.truncate(keep);
    }
}

/// The pruning bound: the `keep`-th best fitness in `top`, `None` while fewer are known.
pub(crate) fn kth_best(top: &[Scored], keep: usize) -> Option<f64> {
    top.get(keep.max(1) - 1).map(|s| s.fitness)
}

/// Keeps `best` as the first strictly fittest finite candidate seen.
pub(crate) fn update_best(best: &mut Option<Scored>, candidate: &Candidate, fitness: f64) {
    let better = match best {
        Some(b) => fitness > b.fitness,
        None => fitness.is_finite(),
    };
    if better {
        *best = Some(Scored::new(candidate, fitness));
    }
}

#[cfg(test)]
mod tests {
    use gadrl_core::{Genome, Hyperparams};

    use super::*;

    fn candidate(index: u64, bits: &[bool]) -> Candidate {
        Candidate {
            index,
            genome: Some(Genome(bits.to_vec())),
            hyperparams: Hyperparams::default(),
            must_beat: None,
        }
    }

    /// Tells `fitness[i]` for a candidate of index i and genome i (distinct), returning the
    /// bound after each.
    fn bounds(keep: usize, fitness: &[f64]) -> Vec<Option<f64>> {
        let mut top = Vec::new();
        let mut out = vec![kth_best(&top, keep)];
        for (i, f) in fitness.iter().enumerate() {
            let bits: Vec<bool> = (0..8).map(|b| (i >> b) & 1 == 1).collect();
            enter_top(&mut top, keep, &candidate(i as u64, &bits), *f);
            out.push(kth_best(&top, keep));
        }
        out
    }

    #[test]
    fn the_bound_is_the_kth_best_fitness_and_none_before_k_are_known() {
        let f = [0.1, f64::NEG_INFINITY, 0.5, 0.3, 0.2, 0.5, 0.05, 0.4];
        assert_eq!(
            bounds(1, &f),
            [
                None,
                Some(0.1),
                Some(0.1),
                Some(0.5),
                Some(0.5),
                Some(0.5),
                Some(0.5),
                Some(0.5),
                Some(0.5)
            ]
        );
        // A failed run (−∞) is no result: three finite ones are needed.
        assert_eq!(
            bounds(3, &f),
            [
                None,
                None,
                None,
                None,
                Some(0.1),
                Some(0.2),
                Some(0.3),
                Some(0.3),
                Some(0.4)
            ]
        );
        assert_eq!(bounds(9, &f), vec![None; 9]);
    }

    #[test]
    fn ties_go_to_the_earlier_index_and_a_repeated_genome_counts_once() {
        let mut top = Vec::new();
        let (a, b, c) = (
            candidate(0, &[false]),
            candidate(1, &[true]),
            candidate(2, &[true]),
        );
        enter_top(&mut top, 2, &a, 0.5);
        enter_top(&mut top, 2, &b, 0.5);
        // #2 repeats #1's genome (a cache copy): not a third result.
        enter_top(&mut top, 2, &c, 0.5);
        let order: Vec<u64> = top.iter().map(|s| s.index).collect();
        assert_eq!(order, [0, 1]);
        // A later tie does not enter; a strictly better one does, ahead of the ties.
        let mut top = vec![Scored::new(&a, 0.5), Scored::new(&b, 0.25)];
        enter_top(&mut top, 2, &candidate(3, &[false, true]), 0.25);
        assert_eq!(top.iter().map(|s| s.index).collect::<Vec<_>>(), [0, 1]);
        enter_top(&mut top, 2, &candidate(4, &[true, true]), 0.75);
        assert_eq!(top.iter().map(|s| s.index).collect::<Vec<_>>(), [4, 0]);
        // Told out of order, an earlier index still wins its tie.
        let mut top = vec![Scored::new(&candidate(7, &[true, false]), 0.5)];
        enter_top(&mut top, 1, &candidate(5, &[false, false]), 0.5);
        assert_eq!(top[0].index, 5);
    }
}
