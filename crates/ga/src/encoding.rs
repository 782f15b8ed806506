//! Binary genomes over a search space, with the two decodings.

use gadrl_core::{ConfigError, Encoding, EncodingError, Genome, Hyperparams, Scale, SearchSpace};
use serde::{Deserialize, Serialize};

/// How a parameter's bit slice becomes a value.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Decoding {
    /// The slice's unsigned integer maps linearly onto [low, high] (in log space for log
    /// parameters), then rounds to the resolution.
    Binary,
    /// The original code's: value = low + k · resolution (k the slice's integer, resolution
    /// default 0.001); values above `high` become `high` (so with paper6, ≥ 1 → 0.999).
    Paper,
}

/// A binary chromosome: the space's parameters' slices concatenated in order.
#[derive(Debug, Clone, PartialEq)]
pub struct BinaryEncoding {
    space: SearchSpace,
    decoding: Decoding,
}

impl BinaryEncoding {
    /// The encoding of `space` under `decoding`; the paper decoding is linear only.
    pub fn new(space: SearchSpace, decoding: Decoding) -> Result<Self, ConfigError> {
        space.validate()?;
        if decoding == Decoding::Paper {
            if let Some(p) = space.params.iter().find(|p| p.scale == Scale::Log) {
                return Err(ConfigError::new(
                    "encoding",
                    format!("the paper decoding is linear; `{}` is log-scaled", p.key),
                ));
            }
        }
        Ok(Self { space, decoding })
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

fn to_unit(scale: Scale, v: f64) -> f64 {
    match scale {
        Scale::Linear => v,
        Scale::Log => v.ln(),
    }
}

fn from_unit(scale: Scale, u: f64) -> f64 {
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
        for p in &self.space.params {
            let bits = p.bits as usize;
            let k = genome.slice_value(offset, bits) as f64;
            offset += bits;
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
        for p in &self.space.params {
            let bits = p.bits as usize;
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
            genome.set_slice_value(offset, bits, k.round().clamp(0.0, max) as u64);
            offset += bits;
        }
        Ok(genome)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::{paper6, recommended};

    fn paper() -> BinaryEncoding {
        BinaryEncoding::new(paper6(), Decoding::Paper).unwrap()
    }

    /// polyak 0.484, gamma 0.928, critic_lr 0.001, actor_lr 0.001, random_eps 0.1,
    /// noise_eps 0.597 as 11-bit integers 484, 928, 1, 1, 100, 597.
    const PAPER_BITS: &str = concat!(
        "00111100100",
        "01110100000",
        "00000000001",
        "00000000001",
        "00001100100",
        "01001010101"
    );

    fn paper_values() -> Hyperparams {
        let mut hp = Hyperparams::new();
        for (k, v) in [
            ("polyak", 0.484),
            ("gamma", 0.928),
            ("critic_lr", 0.001),
            ("actor_lr", 0.001),
            ("random_eps", 0.1),
            ("noise_eps", 0.597),
        ] {
            hp.insert(k, v);
        }
        hp
    }

    #[test]
    fn papers_found_values_encode_to_their_bits_and_back() {
        let g = paper().encode(&paper_values()).unwrap();
        assert_eq!(g.to_string(), PAPER_BITS);
        assert_eq!(paper().decode(&g).unwrap(), paper_values());
    }

    #[test]
    fn a_fixed_genome_decodes_to_named_values_under_both_decodings() {
        // Slices: 0, 2047, 1023, 1024, 1500, 999.
        let bits = concat!(
            "00000000000",
            "11111111111",
            "01111111111",
            "10000000000",
            "10111011100",
            "01111100111"
        );
        let g: Genome = bits.parse().unwrap();
        let hp = paper().decode(&g).unwrap();
        let got: Vec<f64> = hp.iter().map(|(_, v)| v.as_f64().unwrap()).collect();
        assert_eq!(got, [0.0, 0.999, 0.999, 0.999, 0.999, 0.999]);

        let binary = BinaryEncoding::new(paper6(), Decoding::Binary).unwrap();
        let hp = binary.decode(&g).unwrap();
        // k / 2047 · 0.999, rounded to 0.001.
        assert_eq!(hp.get_f64("polyak"), Some(0.0));
        assert_eq!(hp.get_f64("gamma"), Some(0.999));
        assert_eq!(hp.get_f64("critic_lr"), Some(0.499));
        assert_eq!(hp.get_f64("actor_lr"), Some(0.5));
        assert_eq!(hp.get_f64("random_eps"), Some(0.732));
        assert_eq!(hp.get_f64("noise_eps"), Some(0.488));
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
