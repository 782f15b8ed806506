//! Subnormal floats flushed to zero while network arithmetic runs.
//!
//! Training drives some weights, gradients and Adam moments into the subnormal range, where
//! x86 arithmetic runs many times slower: default DDPG+HER on point_reach had its epochs grow
//! from 2.6 to 4.8 s over 14 epochs, and stay at 2.0–2.9 s with subnormals flushed (same
//! success rates). [`FlushDenormals`] sets the flush-to-zero and denormals-are-zero bits of
//! the current thread's MXCSR and restores them when dropped, so code outside the network
//! passes (Python, MuJoCo) keeps the mode it had. On other architectures it does nothing.

use std::marker::PhantomData;

/// While alive, the current thread treats subnormal `f32`/`f64` inputs and results as zero.
///
/// The mode is the thread's, so the guard is neither `Send` nor `Sync`: dropped on another
/// thread it would write this thread's saved mode into that one's. It stays where it was made:
///
/// ```
/// let guard = gadrl_nn::FlushDenormals::new();
/// // ... network arithmetic on this thread ...
/// drop(guard);
/// ```
///
/// and cannot be moved to another thread:
///
/// ```compile_fail,E0277
/// let guard = gadrl_nn::FlushDenormals::new();
/// std::thread::spawn(move || drop(guard)).join().unwrap();
/// ```
#[must_use = "the mode lasts while the guard lives"]
pub struct FlushDenormals {
    #[cfg(target_arch = "x86_64")]
    saved: u32,
    /// Makes the guard `!Send` and `!Sync` (a raw pointer is neither).
    _thread_bound: PhantomData<*const ()>,
}

/// MXCSR bits: flush to zero (15) and denormals are zero (6).
#[cfg(target_arch = "x86_64")]
const FTZ_DAZ: u32 = (1 << 15) | (1 << 6);

#[cfg(target_arch = "x86_64")]
fn read_mxcsr() -> u32 {
    let mut csr = 0u32;
    // SAFETY: stores the 32-bit MXCSR into a live local; SSE is baseline on x86_64.
    unsafe {
        std::arch::asm!("stmxcsr [{0}]", in(reg) &mut csr, options(nostack, preserves_flags));
    }
    csr
}

#[cfg(target_arch = "x86_64")]
fn write_mxcsr(csr: u32) {
    // SAFETY: loads MXCSR from a live local holding a value read from MXCSR with only the
    // FTZ and DAZ bits changed (both valid on every x86_64 CPU).
    unsafe {
        std::arch::asm!("ldmxcsr [{0}]", in(reg) &csr, options(nostack, preserves_flags, readonly));
    }
}

impl FlushDenormals {
    /// Flushes subnormals on this thread until the guard is dropped.
    pub fn new() -> Self {
        #[cfg(target_arch = "x86_64")]
        {
            let saved = read_mxcsr();
            write_mxcsr(saved | FTZ_DAZ);
            Self {
                saved,
                _thread_bound: PhantomData,
            }
        }
        #[cfg(not(target_arch = "x86_64"))]
        Self {
            _thread_bound: PhantomData,
        }
    }
}

impl Default for FlushDenormals {
    fn default() -> Self {
        Self::new()
    }
}

impl Drop for FlushDenormals {
    fn drop(&mut self) {
        #[cfg(target_arch = "x86_64")]
        write_mxcsr(self.saved);
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// `x · y` computed at run time (not folded by the compiler).
    fn product(x: f32, y: f32) -> f32 {
        std::hint::black_box(x) * std::hint::black_box(y)
    }

    #[test]
    fn subnormal_results_are_zero_inside_the_guard_only() {
        let tiny = f32::MIN_POSITIVE; // the smallest normal
        assert!(product(tiny, 0.5).is_subnormal());
        {
            let _flush = FlushDenormals::new();
            #[cfg(target_arch = "x86_64")]
            assert_eq!(product(tiny, 0.5), 0.0);
            assert_eq!(product(2.0, 3.0), 6.0);
        }
        assert!(product(tiny, 0.5).is_subnormal(), "the mode is restored");
    }
}
