//! The GA's operators: linear ranking selection, uniform crossover, flip mutation.

use gadrl_core::Genome;
use rand::Rng;

/// Selection probability of each rank under linear ranking with selective pressure `sp`
/// (1 ≤ sp ≤ 2), rank 1 = worst: P(r) = (2 − sp + 2(sp − 1)(r − 1)/(n − 1)) / n. Index `i`
/// holds rank `i + 1`.
pub fn rank_probabilities(n: usize, sp: f64) -> Vec<f64> {
    if n == 1 {
        return vec![1.0];
    }
    (1..=n)
        .map(|r| (2.0 - sp + 2.0 * (sp - 1.0) * (r - 1) as f64 / (n - 1) as f64) / n as f64)
        .collect()
}

/// Population slots ordered worst first (rank 1) to best (rank n); ties keep slot order.
pub fn ranked_slots(fitness: &[f64]) -> Vec<usize> {
    let mut slots: Vec<usize> = (0..fitness.len()).collect();
    slots.sort_by(|&a, &b| fitness[a].total_cmp(&fitness[b]).then(a.cmp(&b)));
    slots
}

/// Selection probability of each population slot under linear ranking with selective
/// pressure `sp`. Tied fitnesses share their average rank: since P(r) is linear in r, each
/// member of a tie gets the mean of the probabilities of the ranks the tie spans, so equal
/// fitnesses are equally likely whatever their slots (epoch counts tie often; breaking ties
/// by slot would favour old members).
pub fn slot_probabilities(fitness: &[f64], sp: f64) -> Vec<f64> {
    let ranked = ranked_slots(fitness);
    let by_rank = rank_probabilities(fitness.len(), sp);
    let mut p = vec![0.0; fitness.len()];
    let mut start = 0;
    while start < ranked.len() {
        let f = fitness[ranked[start]];
        let end = start
            + ranked[start..]
                .iter()
                .take_while(|&&s| fitness[s].total_cmp(&f).is_eq())
                .count();
        let shared = by_rank[start..end].iter().sum::<f64>() / (end - start) as f64;
        for &slot in &ranked[start..end] {
            p[slot] = shared;
        }
        start = end;
    }
    p
}

/// Draws a population slot; `cumulative` is the running sum of [`slot_probabilities`].
pub fn select<R: Rng>(rng: &mut R, cumulative: &[f64]) -> usize {
    let u: f64 = rng.gen::<f64>() * cumulative.last().copied().unwrap_or(1.0);
    cumulative
        .partition_point(|c| *c <= u)
        .min(cumulative.len().saturating_sub(1))
}

/// Running sums of `p`.
pub fn cumulative(p: &[f64]) -> Vec<f64> {
    p.iter()
        .scan(0.0, |acc, x| {
            *acc += x;
            Some(*acc)
        })
        .collect()
}

/// Uniform crossover: each bit of the first child from either parent with p = 0.5; the second
/// child takes the other parent's bit, so the children are complementary.
pub fn uniform_crossover<R: Rng>(rng: &mut R, a: &Genome, b: &Genome) -> (Genome, Genome) {
    let (mut c1, mut c2) = (a.clone(), b.clone());
    for i in 0..a.len() {
        if rng.gen_bool(0.5) {
            c1.0[i] = b.0[i];
            c2.0[i] = a.0[i];
        }
    }
    (c1, c2)
}

/// Flip mutation: each bit flips with probability `rate`.
pub fn flip_mutation<R: Rng>(rng: &mut R, genome: &mut Genome, rate: f64) {
    for bit in genome.0.iter_mut() {
        if rng.gen_bool(rate) {
            *bit = !*bit;
        }
    }
}

/// A uniformly random genome.
pub fn random_genome<R: Rng>(rng: &mut R, len: usize) -> Genome {
    Genome((0..len).map(|_| rng.gen_bool(0.5)).collect())
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::SeedableRng;
    use rand_chacha::ChaCha8Rng;

    #[test]
    fn ranking_frequencies_match_the_formula() {
        let mut rng = ChaCha8Rng::seed_from_u64(7);
        let n = 30;
        // Fitnesses in scrambled order, so rank ≠ slot.
        let fitness: Vec<f64> = (0..n).map(|i| ((i * 17) % n) as f64).collect();
        let ranked = ranked_slots(&fitness);
        let p = rank_probabilities(n, 1.5);
        assert!((p.iter().sum::<f64>() - 1.0).abs() < 1e-12);
        let cum = cumulative(&slot_probabilities(&fitness, 1.5));
        let draws = 100_000;
        let mut counts = vec![0usize; n];
        for _ in 0..draws {
            counts[select(&mut rng, &cum)] += 1;
        }
        for (rank, slot) in ranked.iter().enumerate() {
            let freq = counts[*slot] as f64 / draws as f64;
            assert!(
                (freq - p[rank]).abs() < 0.01,
                "rank {} slot {slot}: {freq} vs {}",
                rank + 1,
                p[rank]
            );
        }
        // The best is 3× as likely as the worst at SP 1.5.
        assert!((p[n - 1] / p[0] - 3.0).abs() < 1e-9);
    }

    #[test]
    fn tied_fitnesses_share_their_average_rank() {
        // Slots 1, 3 and 4 tie (ranks 2–4 of 6), slot 0 is the worst, 2 and 5 tie at the top.
        let fitness = [0.1, 0.5, 0.9, 0.5, 0.5, 0.9];
        let sp = 1.5;
        let p = slot_probabilities(&fitness, sp);
        let by_rank = rank_probabilities(6, sp);
        assert!((p.iter().sum::<f64>() - 1.0).abs() < 1e-12);
        assert_eq!(p[0], by_rank[0]);
        let middle = (by_rank[1] + by_rank[2] + by_rank[3]) / 3.0;
        for slot in [1, 3, 4] {
            assert!((p[slot] - middle).abs() < 1e-15, "slot {slot}: {}", p[slot]);
        }
        let top = (by_rank[4] + by_rank[5]) / 2.0;
        assert!((p[2] - top).abs() < 1e-15 && (p[5] - top).abs() < 1e-15);

        // All equal: uniform, and the draws say so too (the old slot order gave slot 29
        // three times slot 0's chance).
        let equal = vec![1.0 / 12.0; 30];
        let p = slot_probabilities(&equal, sp);
        assert!(p.iter().all(|q| (q - 1.0 / 30.0).abs() < 1e-15));
        let cum = cumulative(&p);
        let mut rng = ChaCha8Rng::seed_from_u64(11);
        let mut counts = [0usize; 30];
        for _ in 0..60_000 {
            counts[select(&mut rng, &cum)] += 1;
        }
        let (lo, hi) = (counts.iter().min().unwrap(), counts.iter().max().unwrap());
        assert!(
            *lo > 1700 && *hi < 2300,
            "counts {lo}..{hi} for an expected 2000"
        );
    }

    #[test]
    fn crossover_children_are_complementary() {
        let mut rng = ChaCha8Rng::seed_from_u64(1);
        let a = random_genome(&mut rng, 66);
        let b = random_genome(&mut rng, 66);
        let (c1, c2) = uniform_crossover(&mut rng, &a, &b);
        let mut took_from_b = 0;
        for i in 0..66 {
            assert!(
                (c1.0[i] == a.0[i] && c2.0[i] == b.0[i])
                    || (c1.0[i] == b.0[i] && c2.0[i] == a.0[i])
            );
            if a.0[i] != b.0[i] && c1.0[i] == b.0[i] {
                took_from_b += 1;
            }
        }
        assert!(took_from_b > 0, "uniform crossover mixed nothing");
    }

    #[test]
    fn mutation_flips_each_bit_at_its_rate() {
        let mut rng = ChaCha8Rng::seed_from_u64(3);
        let mut g = Genome::zeros(100_000);
        flip_mutation(&mut rng, &mut g, 0.1);
        let rate = g.count_ones() as f64 / 100_000.0;
        assert!((rate - 0.1).abs() < 0.005, "rate {rate}");
    }
}
