//! Two gradient computations of one update (a critic's and an actor's, a value's and a
//! policy's), side by side on rayon's pool when it has a second thread, with the workspaces
//! they need.
//!
//! One thread: both run here, one after the other, on one workspace (one working set stays
//! in cache; a join from outside the pool would also move the work to the pool's thread).
//! Several: `rayon::join`; the first half takes the shared workspace, and the second half
//! reuses it when it was not stolen (it then runs after the first on this thread), else it
//! takes its own. Which workspace a half gets never changes its numbers.

use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::Mutex;

use crate::HeadWorkspace;

/// The workspaces of [`join_halves`], reused across updates.
#[derive(Debug, Default)]
pub struct HalvesWorkspace {
    shared: Mutex<HeadWorkspace>,
    side: HeadWorkspace,
}

/// Runs `first` and `second`, each with a workspace, side by side when the pool allows.
pub fn join_halves<A, B, RA, RB>(ws: &mut HalvesWorkspace, first: A, second: B) -> (RA, RB)
where
    A: FnOnce(&mut HeadWorkspace) -> RA + Send,
    B: FnOnce(&mut HeadWorkspace) -> RB + Send,
    RA: Send,
    RB: Send,
{
    let HalvesWorkspace { shared, side } = ws;
    if rayon::current_num_threads() == 1 {
        let hw = shared.get_mut().unwrap_or_else(|p| p.into_inner());
        let a = first(hw);
        return (a, second(hw));
    }
    let shared: &Mutex<HeadWorkspace> = shared;
    let first_done = AtomicBool::new(false);
    rayon::join(
        || {
            let mut hw = shared.lock().unwrap_or_else(|p| p.into_inner());
            let a = first(&mut hw);
            drop(hw);
            first_done.store(true, Ordering::Release);
            a
        },
        || {
            if first_done.load(Ordering::Acquire) {
                let mut hw = shared.lock().unwrap_or_else(|p| p.into_inner());
                second(&mut hw)
            } else {
                second(side)
            }
        },
    )
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn both_halves_run_once_on_one_or_two_threads() {
        for threads in [1, 2] {
            let pool = rayon::ThreadPoolBuilder::new()
                .num_threads(threads)
                .build()
                .unwrap();
            let mut ws = HalvesWorkspace::default();
            let (a, b) = pool.install(|| join_halves(&mut ws, |_| 2 + 3, |_| "second"));
            assert_eq!((a, b), (5, "second"), "{threads} threads");
        }
    }
}
