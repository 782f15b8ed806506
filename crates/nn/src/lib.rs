//! gadrl's networks: runtime-sized MLPs on dfdx (forward and autodiff), Adam on the flat
//! parameter buffers, the running normaliser and the deterministic actor head.
//!
//! The only crate that uses dfdx, so the hot path can be tuned (or the library swapped) in
//! one place. What dfdx requires per update: every tensor op allocates its output, and a
//! backward pass allocates one gradient buffer per parameter and per intermediate; that is
//! all. Parameters live twice — in their dfdx tensors and in flat host buffers that Adam,
//! Polyak averaging and save/load work on — and are copied into the tensors in place after
//! each step (no allocation: the tensors' storage is not shared at that point).
#![warn(missing_docs)]

mod adam;
pub mod heads;
mod mlp;
mod normalizer;

pub use adam::{Adam, AdamSettings};
pub use mlp::{Activation, Batch, Mlp, MlpSnapshot, Tracked};
pub use normalizer::{Normalizer, NormalizerSnapshot};

/// The dfdx device every network runs on.
pub type Device = dfdx::tensor::Cpu;

/// What can go wrong in this crate.
#[derive(Debug, thiserror::Error)]
pub enum NnError {
    /// Inputs or saved weights of the wrong size.
    #[error("shape mismatch: {0}")]
    Shape(String),
}
