//! Why a directory could not be served.

use std::path::PathBuf;

/// A failure to start serving.
#[derive(Debug, thiserror::Error)]
pub enum ServeError {
    /// The path is not a directory.
    #[error("{0}: not a directory")]
    NotADirectory(PathBuf),
    /// The directory holds neither a study nor a tune.
    #[error(
        "{0}: neither a study directory (no experiment.json: `gadrl run --out`) nor a tune \
         directory (no state.json or evaluations.jsonl, here or in tune/: `gadrl tune --out`)"
    )]
    NotAStudy(PathBuf),
    /// A file of it could not be read.
    #[error("reading {0}: {1}")]
    Read(PathBuf, String),
    /// The address could not be bound.
    #[error("listening on {addr}: {message}")]
    Bind {
        /// The address asked for.
        addr: String,
        /// Why not.
        message: String,
    },
}
