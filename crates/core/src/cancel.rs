//! A cancellation flag: set (from a Ctrl-C handler, say) to stop long work at the next safe
//! point — the running evaluations finish and are recorded, nothing new starts.

use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::Arc;

/// A shared flag; clones see the same flag.
#[derive(Debug, Clone, Default)]
pub struct CancelFlag(Arc<AtomicBool>);

impl CancelFlag {
    /// A flag not set.
    pub fn new() -> Self {
        Self::default()
    }

    /// Sets the flag.
    pub fn cancel(&self) {
        self.0.store(true, Ordering::SeqCst);
    }

    /// Whether the flag was set.
    pub fn is_cancelled(&self) -> bool {
        self.0.load(Ordering::SeqCst)
    }
}
