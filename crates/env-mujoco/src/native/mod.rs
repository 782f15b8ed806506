//! The native bridge (`bridge = "native"`, the default): MuJoCo's C library stepped from Rust,
//! in every build, never through the embedded interpreter. The library of the pinned `mujoco`
//! wheel (or `$GADRL_MUJOCO_LIB`) is loaded at run time and checked against the version whose
//! headers the struct layout was generated from (`scripts/mujoco-layout.sh`); safe wrappers
//! over a model and its state return MuJoCo's fatal errors as [`NativeError::Mujoco`] instead
//! of ending the process. On them: the four Fetch tasks as the Gymnasium envs compute them
//! ([`NativeFetchEnv`], NumPy's generator for the resets: [`NumpyRandom`]), and the door and
//! Aubo MJCF models ([`NativeDoor`], [`NativeAubo`]) — the same shape as [`crate::python`].

mod aubo;
mod door;
mod fetch;
mod handlers;
pub mod layout;
mod library;
mod mjcf;
mod model;
mod numpy_random;

pub use aubo::NativeAubo;
pub use door::NativeDoor;
pub use fetch::{fetch_assets, NativeFetchEnv};
pub use library::{Library, NativeError, LIBRARY_ENV};
pub use model::{Data, Model};
pub use numpy_random::NumpyRandom;
