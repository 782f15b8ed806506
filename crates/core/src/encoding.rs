//! Genome ↔ hyperparameters.

use crate::{Genome, Hyperparams};

/// A genome or hyperparameter set that does not fit an encoding.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum EncodingError {
    /// The genome has the wrong number of bits.
    #[error("genome has {got} bits, the encoding needs {expected}")]
    Length {
        /// Bits the layout needs.
        expected: usize,
        /// Bits given.
        got: usize,
    },
    /// A searched key has no (numeric) value.
    #[error("no numeric value for `{0}`")]
    Missing(String),
}

/// Maps genomes to hyperparameters and back, over a search space's layout.
pub trait Encoding: Send + Sync + std::fmt::Debug {
    /// Bits in a genome.
    fn genome_len(&self) -> usize;

    /// The hyperparameters a genome stands for (fixed values of the space included).
    fn decode(&self, genome: &Genome) -> Result<Hyperparams, EncodingError>;

    /// The genome closest to `hyperparams` (only the searched keys are read).
    fn encode(&self, hyperparams: &Hyperparams) -> Result<Genome, EncodingError>;
}
