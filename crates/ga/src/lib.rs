//! gadrl-ga: the paper's genetic algorithm and the other optimizers behind the same
//! [`gadrl_core::Optimizer`] trait, the binary and paper encodings, the search-space presets, and
//! the function objectives that let a tune run before any RL.
//!
//! - [`Ga`] (`type = "ga"`): binary chromosome, linear ranking, uniform crossover, flip
//!   mutation; `steady_state` (default, the original code) or `generational` with elites; exact
//!   pruning through each child's `must_beat`.
//! - [`RandomSearch`] (`type = "random_search"`) and [`Grid`] (`type = "grid"`, a sweep over one
//!   or two parameters).
//! - [`BinaryEncoding`] with [`Decoding::Binary`] or [`Decoding::Paper`]; [`SpaceSpec`] presets
//!   `paper6`, `paper4`, `recommended`, or explicit lists.
//! - Objectives [`Sphere`] and [`SyntheticEpochs`].
#![deny(missing_docs)]

mod cmaes;
mod common;
mod encoding;
mod ga;
mod grid;
mod must_beat;
pub mod operators;
mod plugins;
mod random_search;
mod space;
mod sphere;
mod synthetic_epochs;
mod tpe;
pub mod unit_cube;

pub use cmaes::{Cmaes, CmaesConfig};
pub use encoding::{BinaryEncoding, Decoding, PAPER_SLICES};
pub use ga::{Ga, GaConfig, GaShape, Scheme};
pub use grid::{Grid, GridConfig};
pub use plugins::plugins;
pub use random_search::{RandomSearch, RandomSearchConfig};
pub use space::{paper2, paper4, paper6, recommended, SpaceSpec, PRESETS};
pub use sphere::{Sphere, SphereConfig};
pub use synthetic_epochs::{
    synthetic_tuner, SyntheticEpochs, SyntheticEpochsConfig, SyntheticParam,
};
pub use tpe::{Tpe, TpeConfig};

/// Most evaluations one tune may ask for.
pub const MAX_EVALUATIONS: u64 = 10_000_000;
/// Most candidates in one batch (a population, a generation's children).
pub const MAX_BATCH: u64 = 100_000;

/// The typetag names this crate registers, by plugin kind (for the facade's registry check).
pub const OPTIMIZER_NAMES: [&str; 5] = ["ga", "random_search", "grid", "tpe", "cmaes"];
/// The objective names this crate registers.
pub const OBJECTIVE_NAMES: [&str; 2] = ["sphere", "synthetic_epochs"];
