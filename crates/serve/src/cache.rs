//! Parsed files kept between requests, read again only when their size or modification time
//! changes: a page polling a large study reads each evaluation log and `progress.csv` once per
//! change, not once per poll.

use std::collections::HashMap;
use std::path::{Path, PathBuf};
use std::sync::{Arc, Mutex, PoisonError};

use gadrl_core::{read_jsonl, read_progress, Evaluation, ProgressRow};

use crate::snapshot::stamp;

type Entries<T> = Mutex<HashMap<PathBuf, (String, Arc<Vec<T>>)>>;

/// The cache of evaluation logs and progress files.
#[derive(Default)]
pub struct FileCache {
    evaluations: Entries<Evaluation>,
    progress: Entries<ProgressRow>,
}

fn cached<T>(
    entries: &Entries<T>,
    path: &Path,
    read: impl FnOnce(&Path) -> std::io::Result<Vec<T>>,
) -> Arc<Vec<T>> {
    let now = stamp(path);
    let mut map = entries.lock().unwrap_or_else(PoisonError::into_inner);
    if let Some((seen, value)) = map.get(path) {
        if *seen == now {
            return Arc::clone(value);
        }
    }
    // Absent or unreadable (a file being replaced): nothing yet; the next poll reads it again.
    let value = Arc::new(if now.is_empty() {
        Vec::new()
    } else {
        read(path).unwrap_or_default()
    });
    map.insert(path.to_path_buf(), (now, Arc::clone(&value)));
    value
}

impl FileCache {
    /// `evaluations.jsonl` at `path`, sorted by ask index (empty if absent).
    pub fn evaluations(&self, path: &Path) -> Arc<Vec<Evaluation>> {
        cached(&self.evaluations, path, |p| {
            let mut v: Vec<Evaluation> = read_jsonl(p)?;
            v.sort_by_key(|e| e.index);
            Ok(v)
        })
    }

    /// The complete rows of the `progress.csv` at `path` (empty if absent).
    pub fn progress(&self, path: &Path) -> Arc<Vec<ProgressRow>> {
        cached(&self.progress, path, read_progress)
    }
}
