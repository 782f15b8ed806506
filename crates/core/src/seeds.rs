//! Seed derivation: independent, reproducible streams from one user seed.

/// SplitMix64's finaliser: a bijective mix of 64 bits.
pub fn mix64(mut z: u64) -> u64 {
    z = z.wrapping_add(0x9E37_79B9_7F4A_7C15);
    z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
    z ^ (z >> 31)
}

/// A seed for stream `index` of purpose `label` under `seed`: the same inputs always give the
/// same seed, and different labels or indices give unrelated ones.
pub fn derive_seed(seed: u64, label: &str, index: u64) -> u64 {
    let mut h = mix64(seed);
    for b in label.bytes() {
        h = mix64(h ^ u64::from(b));
    }
    mix64(h ^ mix64(index))
}

/// The evaluation seeds a tune with seed `tune_seed` uses: `n` of them, the same for every
/// candidate (so the genome cache is exact).
pub fn evaluation_seeds(tune_seed: u64, n: usize) -> Vec<u64> {
    (0..n as u64)
        .map(|i| derive_seed(tune_seed, "evaluation", i) >> 1)
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn derived_seeds_differ_by_label_and_index() {
        let a = derive_seed(0, "a", 0);
        assert_ne!(a, derive_seed(0, "b", 0));
        assert_ne!(a, derive_seed(0, "a", 1));
        assert_ne!(a, derive_seed(1, "a", 0));
        assert_eq!(a, derive_seed(0, "a", 0));
    }
}
