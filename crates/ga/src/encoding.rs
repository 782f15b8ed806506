//! Binary genomes over a search space, with the two decodings.

use gadrl_core::{ConfigError, Encoding, EncodingError, Genome, Hyperparams, Scale, SearchSpace};
use serde::{Deserialize, Serialize};

/// How a parameter's bit slice becomes a value.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(rename_all = "snake_case")]
pub enum Decoding {
    /// The slice's unsigned integer maps linearly onto [low, high] (in log space for log
    /// parameters), then rounds to the resolution.
    Binary,
    /// The original code's reading, opt-in for reproducing it: six parameters of 11 bits (66
    /// in all) read at the fixed slices [`PAPER_SLICES`] (bits 10, 21, 33, 44, 55 unused),
    /// value = low + k · resolution (k the slice's integer, resolution default 0.001), values
    /// above `high` become `high` — with `paper6`, k / 1000 and ≥ 1 → 0.999. Reading whole
    /// 11-bit fields as k / 1000 would put 51 % of the codes on that clamp; these slices put
    /// 24 of 1,024 there for the 10-bit ones (the third slice is 11 bits wide in the original).
    Paper,
}

/// The original code's bit slices `[start, end)` of its 66-bit genome, one per parameter.
pub const PAPER_SLICES: [(usize, usize); 6] =
    [(0, 10), (11, 21), (22, 33), (34, 44), (45, 55), (56, 66)];

/// A binary chromosome: the space's parameters' slices concatenated in order.
#[derive(Debug, Clone, PartialEq)]
pub struct BinaryEncoding {
    space: SearchSpace,
    decoding: Decoding,
}

impl BinaryEncoding {
    /// The encoding of `space` under `decoding`; the paper decoding needs the original
    /// layout: six linear parameters of 11 bits.
    pub fn new(space: SearchSpace, decoding: Decoding) -> Result<Self, ConfigError> {
        space.validate()?;
        if decoding == Decoding::Paper {
            if let Some(p) = space.params.iter().find(|p| p.scale == Scale::Log) {
                return Err(ConfigError::new(
                    "encoding",
                    format!("the paper decoding is linear; `{}` is log-scaled", p.key),
                ));
            }
            if space.params.len() != PAPER_SLICES.len() || space.params.iter().any(|p| p.bits != 11)
            {
                return Err(ConfigError::new(
                    "encoding",
                    format!(
                        "the paper decoding reads the original code's layout, six parameters of \
                         11 bits; this space has {} parameters of {:?} bits (use `binary`)",
                        space.params.len(),
                        space.params.iter().map(|p| p.bits).collect::<Vec<_>>()
                    ),
                ));
            }
        }
        Ok(Self { space, decoding })
    }

    /// The bit slice `[start, end)` parameter `i` is read from, given its field's offset.
    fn slice(&self, i: usize, offset: usize, bits: usize) -> (usize, usize) {
        match self.decoding {
            Decoding::Binary => (offset, offset + bits),
            Decoding::Paper => PAPER_SLICES[i],
        }
    }

    /// The space.
    pub fn space(&self) -> &SearchSpace {
        &self.space
    }

    /// The decoding.
    pub fn decoding(&self) -> Decoding {
        self.decoding
    }
}

pub(crate) fn to_unit(scale: Scale, v: f64) -> f64 {
    match scale {
        Scale::Linear => v,
        Scale::Log => v.ln(),
    }
}

pub(crate) fn from_unit(scale: Scale, u: f64) -> f64 {
    match scale {
        Scale::Linear => u,
        Scale::Log => u.exp(),
    }
}

impl Encoding for BinaryEncoding {
    fn genome_len(&self) -> usize {
        self.space.total_bits()
    }

    fn decode(&self, genome: &Genome) -> Result<Hyperparams, EncodingError> {
        if genome.len() != self.genome_len() {
            return Err(EncodingError::Length {
                expected: self.genome_len(),
                got: genome.len(),
            });
        }
        let mut hp = Hyperparams::new();
        let mut offset = 0;
        for (i, p) in self.space.params.iter().enumerate() {
            let (start, end) = self.slice(i, offset, p.bits as usize);
            let bits = end - start;
            let k = genome.slice_value(start, bits) as f64;
            offset += p.bits as usize;
            let value = match self.decoding {
                Decoding::Binary => {
                    let frac = k / ((1u64 << bits) - 1) as f64;
                    let (lo, hi) = (to_unit(p.scale, p.low), to_unit(p.scale, p.high));
                    from_unit(p.scale, lo + frac * (hi - lo))
                }
                Decoding::Paper => p.low + k * p.resolution.unwrap_or(0.001),
            };
            hp.insert(p.key.clone(), p.snap(value));
        }
        hp.extend(&self.space.fixed);
        Ok(hp)
    }

    fn encode(&self, hyperparams: &Hyperparams) -> Result<Genome, EncodingError> {
        let mut genome = Genome::zeros(self.genome_len());
        let mut offset = 0;
        for (i, p) in self.space.params.iter().enumerate() {
            let (start, end) = self.slice(i, offset, p.bits as usize);
            let bits = end - start;
            offset += p.bits as usize;
            let max = ((1u64 << bits) - 1) as f64;
            let v = hyperparams
                .get_f64(&p.key)
                .ok_or_else(|| EncodingError::Missing(p.key.clone()))?
                .clamp(p.low, p.high);
            let k = match self.decoding {
                Decoding::Binary => {
                    let (lo, hi) = (to_unit(p.scale, p.low), to_unit(p.scale, p.high));
                    (to_unit(p.scale, v) - lo) / (hi - lo) * max
                }
                Decoding::Paper => (v - p.low) / p.resolution.unwrap_or(0.001),
            };
            genome.set_slice_value(start, bits, k.round().clamp(0.0, max) as u64);
        }
        Ok(genome)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::{paper4, paper6, recommended};

    fn paper() -> BinaryEncoding {
        BinaryEncoding::new(paper6(), Decoding::Paper).unwrap()
    }

    fn binary() -> BinaryEncoding {
        BinaryEncoding::new(paper6(), Decoding::Binary).unwrap()
    }

    fn values(pairs: [(&str, f64); 6]) -> Hyperparams {
        pairs.into_iter().collect()
    }

    fn decoded(enc: &BinaryEncoding, bits: &str) -> Vec<f64> {
        let g: Genome = bits.parse().unwrap();
        let hp = enc.decode(&g).unwrap();
        hp.iter().map(|(_, v)| v.as_f64().unwrap()).collect()
    }

    /// The paper's found values (polyak 0.484, gamma 0.928, critic_lr 0.001, actor_lr 0.001,
    /// random_eps 0.1, noise_eps 0.597) in the original layout: 10-bit integers 484, 928,
    /// an 11-bit 1, then 1, 100, 597, each slice behind its field's unused bit (`x` = 0 here).
    const PAPER_BITS: &str = concat!(
        "0111100100",
        "0", // [0:10] 484, bit 10 unused
        "1110100000",
        "0",           // [11:21] 928, bit 21 unused
        "00000000001", // [22:33] 1 (11 bits)
        "0",
        "0000000001", // bit 33 unused, [34:44] 1
        "0",
        "0001100100", // bit 44 unused, [45:55] 100
        "0",
        "1001010101", // bit 55 unused, [56:66] 597
    );

    #[test]
    fn papers_found_values_encode_to_the_original_slices_and_back() {
        let found = values([
            ("polyak", 0.484),
            ("gamma", 0.928),
            ("critic_lr", 0.001),
            ("actor_lr", 0.001),
            ("random_eps", 0.1),
            ("noise_eps", 0.597),
        ]);
        let g = paper().encode(&found).unwrap();
        assert_eq!(g.to_string(), PAPER_BITS);
        assert_eq!(paper().decode(&g).unwrap(), found);
    }

    #[test]
    fn the_paper_decoding_ignores_the_unused_bits_and_clamps_at_one() {
        // Every unused bit set: nothing changes.
        let mut g: Genome = PAPER_BITS.parse().unwrap();
        for bit in [10, 21, 33, 44, 55] {
            g.0[bit] = true;
        }
        assert_eq!(
            decoded(&paper(), &g.to_string()),
            [0.484, 0.928, 0.001, 0.001, 0.1, 0.597]
        );
        // Hand-computed: slices 1023, 1000, 2047 (11 bits), 999, 0, 512.
        let bits = concat!(
            "1111111111",
            "1", // 1023 → 1.023 → 0.999
            "1111101000",
            "0",           // 1000 → 1.0 → 0.999
            "11111111111", // 2047 → 0.999
            "1",
            "1111100111", // 999 → 0.999 (not clamped)
            "1",
            "0000000000", // 0 → 0
            "0",
            "1000000000", // 512 → 0.512
        );
        assert_eq!(
            decoded(&paper(), bits),
            [0.999, 0.999, 0.999, 0.999, 0.0, 0.512]
        );
    }

    #[test]
    fn the_share_of_clamped_codes_under_the_paper_decoding() {
        // Per slice, the codes k with k / 1000 ≥ 1: 24 of 1,024 for a 10-bit slice; the
        // original's third slice is 11 bits wide, so 1,048 of its 2,048 codes clamp.
        for (i, (start, end)) in PAPER_SLICES.into_iter().enumerate() {
            let width = end - start;
            let mut clamped = 0;
            for k in 0..(1u64 << width) {
                let mut g = Genome::zeros(66);
                g.set_slice_value(start, width, k);
                let v = paper()
                    .decode(&g)
                    .unwrap()
                    .iter()
                    .nth(i)
                    .unwrap()
                    .1
                    .as_f64()
                    .unwrap();
                let expected = (k as f64 / 1000.0).min(0.999);
                assert!((v - expected).abs() < 1e-12, "slice {i}, k {k}: {v}");
                clamped += usize::from(k >= 1000);
            }
            let expected = if width == 10 {
                (24, 1024)
            } else {
                (1048, 2048)
            };
            assert_eq!((clamped, 1usize << width), expected, "slice {i}");
        }
    }

    #[test]
    fn the_binary_decoding_maps_each_field_linearly() {
        // Fields 0, 2047, 1023, 1024, 1500, 999: k / 2047 · 0.999, rounded to 0.001.
        let bits = concat!(
            "00000000000",
            "11111111111",
            "01111111111",
            "10000000000",
            "10111011100",
            "01111100111"
        );
        assert_eq!(
            decoded(&binary(), bits),
            [0.0, 0.999, 0.499, 0.5, 0.732, 0.488]
        );
        // No value is a clamp: only the two top codes round to 0.999 (k / 2047 · 999 ≥ 998.5),
        // where reading the 11 bits as k / 1000 put 1,049 of 2,048 codes there.
        let mut at_top = 0;
        for k in 0..2048u64 {
            let mut g = Genome::zeros(66);
            g.set_slice_value(0, 11, k);
            at_top += usize::from(binary().decode(&g).unwrap().get_f64("polyak") == Some(0.999));
        }
        assert_eq!(at_top, 2);
    }

    #[test]
    fn paper_presets_default_to_binary_and_paper_is_opt_in() {
        // The sphere objective's default target is DDPG+HER's defaults of the six.
        let found = crate::SphereConfig::default().target;
        // The defaults round-trip through the binary decoding to within its resolution.
        let back = binary().decode(&binary().encode(&found).unwrap()).unwrap();
        for (k, v) in found.iter() {
            let got = back.get_f64(k).unwrap();
            assert!((got - v.as_f64().unwrap()).abs() <= 0.001, "{k}: {got}");
        }
        assert!(BinaryEncoding::new(paper4(), Decoding::Paper).is_err());
    }

    #[test]
    fn log_parameters_decode_inside_their_bounds() {
        let enc = BinaryEncoding::new(recommended(), Decoding::Binary).unwrap();
        let mut g = Genome::zeros(66);
        for k in [0u64, 1, 17, 1023, 2046, 2047] {
            g.set_slice_value(22, 11, k);
            g.set_slice_value(33, 11, 2047 - k);
            let hp = enc.decode(&g).unwrap();
            for key in ["critic_lr", "actor_lr"] {
                let v = hp.get_f64(key).unwrap();
                assert!((1e-4..=1e-2).contains(&v), "{key} = {v} for k = {k}");
            }
        }
        g.set_slice_value(22, 11, 1023);
        let mid = enc.decode(&g).unwrap().get_f64("critic_lr").unwrap();
        assert!((mid - 1e-3).abs() < 1e-5, "log midpoint {mid}");
    }

    #[test]
    fn wrong_length_and_log_paper_are_errors() {
        assert!(paper().decode(&Genome::zeros(65)).is_err());
        assert!(BinaryEncoding::new(recommended(), Decoding::Paper).is_err());
    }
}
