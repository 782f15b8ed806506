//! Binary chromosomes.

use std::fmt;
use std::str::FromStr;

use serde::{Deserialize, Deserializer, Serialize, Serializer};

/// A binary chromosome, most significant bit of each slice first. Serialised as a string of
/// `0`s and `1`s.
#[derive(Debug, Clone, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub struct Genome(pub Vec<bool>);

impl Genome {
    /// All zeros.
    pub fn zeros(len: usize) -> Self {
        Self(vec![false; len])
    }

    /// Number of bits.
    pub fn len(&self) -> usize {
        self.0.len()
    }

    /// True for an empty genome.
    pub fn is_empty(&self) -> bool {
        self.0.is_empty()
    }

    /// The bits.
    pub fn bits(&self) -> &[bool] {
        &self.0
    }

    /// Number of ones.
    pub fn count_ones(&self) -> usize {
        self.0.iter().filter(|b| **b).count()
    }

    /// The unsigned integer of bits `start..start + len`, most significant first.
    pub fn slice_value(&self, start: usize, len: usize) -> u64 {
        self.0[start..start + len]
            .iter()
            .fold(0u64, |acc, b| (acc << 1) | u64::from(*b))
    }

    /// Writes `value` into bits `start..start + len`, most significant first.
    pub fn set_slice_value(&mut self, start: usize, len: usize, value: u64) {
        for i in 0..len {
            self.0[start + i] = (value >> (len - 1 - i)) & 1 == 1;
        }
    }
}

/// A string that is not a genome.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("a genome is a string of 0s and 1s, got {0:?}")]
pub struct GenomeParseError(pub String);

impl FromStr for Genome {
    type Err = GenomeParseError;
    fn from_str(s: &str) -> Result<Self, Self::Err> {
        s.chars()
            .map(|c| match c {
                '0' => Ok(false),
                '1' => Ok(true),
                _ => Err(GenomeParseError(s.to_string())),
            })
            .collect::<Result<Vec<_>, _>>()
            .map(Genome)
    }
}

impl fmt::Display for Genome {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        for b in &self.0 {
            f.write_str(if *b { "1" } else { "0" })?;
        }
        Ok(())
    }
}

impl Serialize for Genome {
    fn serialize<S: Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        s.collect_str(self)
    }
}

impl<'de> Deserialize<'de> for Genome {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        let s = String::deserialize(d)?;
        s.parse().map_err(serde::de::Error::custom)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn slices_round_trip_msb_first() {
        let mut g = Genome::zeros(11);
        g.set_slice_value(0, 11, 484);
        assert_eq!(g.to_string(), "00111100100");
        assert_eq!(g.slice_value(0, 11), 484);
        assert_eq!("00111100100".parse::<Genome>().unwrap(), g);
        assert!("0012".parse::<Genome>().is_err());
    }
}
