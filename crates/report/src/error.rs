//! What [`crate::write_report`] returns: the files it wrote, or why it could not.

use std::io;
use std::path::{Path, PathBuf};

use gadrl_core::write_atomic;

/// What [`write_report`](crate::write_report) wrote.
#[derive(Debug, Clone, PartialEq)]
pub struct ReportSummary {
    /// `report/report.md`.
    pub markdown: PathBuf,
    /// The CSV files, one per table.
    pub tables: Vec<PathBuf>,
    /// The figure files (PNG and SVG of each).
    pub figures: Vec<PathBuf>,
}

/// Why a report could not be made.
#[derive(Debug, thiserror::Error)]
pub enum ReportError {
    /// The directory has no `experiment.json`.
    #[error("{0} not found: not a study directory (made by `gadrl run`)")]
    NoManifest(PathBuf),
    /// Reading or writing a file failed.
    #[error("{path}: {source}", path = path.display())]
    Io {
        /// The file.
        path: PathBuf,
        /// What went wrong.
        #[source]
        source: io::Error,
    },
    /// A file exists but does not hold what it should.
    #[error("{path}: {message}", path = path.display())]
    Parse {
        /// The file.
        path: PathBuf,
        /// What is wrong with it.
        message: String,
    },
    /// Drawing or encoding a figure failed.
    #[error("drawing {path}: {message}", path = path.display())]
    Draw {
        /// The figure file.
        path: PathBuf,
        /// What went wrong.
        message: String,
    },
}

/// Writes `text` to `path` atomically, the error naming the file.
pub(crate) fn write_file(path: &Path, text: &str) -> Result<(), ReportError> {
    write_atomic(path, text.as_bytes()).map_err(|source| ReportError::Io {
        path: path.to_path_buf(),
        source,
    })
}
