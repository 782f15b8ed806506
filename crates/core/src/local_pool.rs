//! Runs a batch of jobs in parallel and hands each result back as it finishes.

use std::panic::{catch_unwind, AssertUnwindSafe};
use std::sync::mpsc;

/// An in-process pool (the study's final runs, the local tune executor). Jobs run as tasks of rayon's global pool — the pool the network
/// code's matmuls run on too — so N parallel evaluations never become 2N busy threads. Size
/// that pool once at start-up (`rayon::ThreadPoolBuilder::build_global`).
#[derive(Debug, Clone, Copy)]
pub struct LocalPool {
    parallel: bool,
}

impl LocalPool {
    /// Jobs one after the other on the calling thread (deterministic timing, no threads).
    pub fn sequential() -> Self {
        Self { parallel: false }
    }

    /// Jobs as tasks of rayon's global pool.
    pub fn parallel() -> Self {
        Self { parallel: true }
    }

    /// Runs `work` on every job; `on_done(i, result)` is called on the calling thread as each
    /// job finishes, in finishing order. A panicking job yields `Err(message)`.
    pub fn run<J, R>(
        &self,
        jobs: &[J],
        work: impl Fn(&J) -> R + Sync,
        mut on_done: impl FnMut(usize, Result<R, String>),
    ) where
        J: Sync,
        R: Send,
    {
        let guarded = |job: &J| catch_unwind(AssertUnwindSafe(|| work(job))).map_err(panic_text);
        if !self.parallel || jobs.len() <= 1 || rayon::current_num_threads() <= 1 {
            for (i, job) in jobs.iter().enumerate() {
                on_done(i, guarded(job));
            }
            return;
        }
        let (tx, rx) = mpsc::channel();
        std::thread::scope(|scope| {
            scope.spawn(|| {
                rayon::scope(|s| {
                    for (i, job) in jobs.iter().enumerate() {
                        let tx = tx.clone();
                        let guarded = &guarded;
                        s.spawn(move |_| {
                            // The receiver outlives every sender: it drains them all below.
                            let _ = tx.send((i, guarded(job)));
                        });
                    }
                });
                drop(tx);
            });
            for (i, result) in rx.iter() {
                on_done(i, result);
            }
        });
    }
}

pub(crate) fn panic_text(payload: Box<dyn std::any::Any + Send>) -> String {
    if let Some(s) = payload.downcast_ref::<&str>() {
        format!("panic: {s}")
    } else if let Some(s) = payload.downcast_ref::<String>() {
        format!("panic: {s}")
    } else {
        "panic".to_string()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_job_reports_once_and_panics_become_errors() {
        for exec in [LocalPool::sequential(), LocalPool::parallel()] {
            let jobs: Vec<u32> = (0..16).collect();
            let mut seen = [0; 16];
            exec.run(
                &jobs,
                |j| {
                    if *j == 3 {
                        panic!("three");
                    }
                    j * 2
                },
                |i, r| {
                    seen[i] += 1;
                    match r {
                        Ok(v) => assert_eq!(v, jobs[i] * 2),
                        Err(m) => assert!(i == 3 && m.contains("three")),
                    }
                },
            );
            assert!(seen.iter().all(|n| *n == 1));
        }
    }
}
