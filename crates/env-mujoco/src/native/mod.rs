//! MuJoCo's C library stepped from Rust, without the interpreter: the library of the pinned
//! `mujoco` wheel (or `$GADRL_MUJOCO_LIB`) loaded at run time and checked against the version
//! whose headers the struct layout was generated from (`scripts/mujoco-layout.sh`), and safe
//! wrappers over a model and its state, MuJoCo's fatal errors returned as
//! [`NativeError::Mujoco`] instead of ending the process; on them, the four Fetch tasks
//! ([`NativeFetchEnv`]) and the door and Aubo MJCF models ([`NativeDoor`], [`NativeAubo`]).

mod fetch;
mod handlers;
pub mod layout;
mod library;
mod mjcf_sims;
mod model;
mod numpy_random;

pub use fetch::{fetch_assets, NativeFetchEnv};
pub use library::{Library, NativeError, LIBRARY_ENV};
pub use mjcf_sims::{DoorReport, NativeAubo, NativeDoor};
pub use model::{Data, Model};
pub use numpy_random::NumpyRandom;
