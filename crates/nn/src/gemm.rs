//! The one matrix product of the native passes, on row-major operands, so agents never see
//! which library computes it.
//!
//! [`matmul`] runs faer, which selects AVX-512 or AVX2 micro-kernels at run time and keeps its
//! packing buffers per thread (an update allocates nothing). On every product shape of a DDPG
//! update it is 1.2–14× faster than matrixmultiply, the kernel it replaced, except one: the
//! weight gradient of a 4-wide output layer (`aᵀ·b`, `b` 256 × 4), where matrixmultiply is
//! ≈ 9 µs faster — 0.07 % of an update, not worth a second path that allocates its packing
//! buffers on every call. [`matmul_with`] runs either, for the benchmark
//! (`cargo bench -p gadrl-nn --bench gemm`) and for testing one against the other.

use faer::linalg::matmul::matmul as faer_matmul;
use faer::{Accum, MatMut, MatRef, Par};

/// A row-major matrix operand: `rows × cols` values, used as stored or transposed.
#[derive(Debug, Clone, Copy)]
pub struct Operand<'a> {
    data: &'a [f32],
    rows: usize,
    cols: usize,
    transposed: bool,
}

impl<'a> Operand<'a> {
    /// The `rows × cols` matrix stored row-major in `data`, used as stored or, with
    /// `transposed`, as its transpose.
    ///
    /// # Panics
    /// If `rows · cols` overflows `usize` (no slice holds that many values), or `data` holds
    /// fewer than `rows · cols` values.
    pub fn new(data: &'a [f32], rows: usize, cols: usize, transposed: bool) -> Self {
        // Checked: a wrapped product would pass the length check with a short `data`, and the
        // kernels index `rows × cols` values through raw strides.
        let Some(len) = rows.checked_mul(cols) else {
            panic!("a {rows}×{cols} operand: rows · cols overflows usize");
        };
        assert!(
            data.len() >= len,
            "{} values for a {rows}×{cols} operand",
            data.len()
        );
        Self {
            data,
            rows,
            cols,
            transposed,
        }
    }

    /// The `rows × cols` matrix stored row-major in `data`.
    ///
    /// # Panics
    /// As [`Operand::new`].
    pub fn plain(data: &'a [f32], rows: usize, cols: usize) -> Self {
        Self::new(data, rows, cols, false)
    }

    /// The transpose of the `rows × cols` matrix stored row-major in `data`.
    ///
    /// # Panics
    /// As [`Operand::new`].
    pub fn t(data: &'a [f32], rows: usize, cols: usize) -> Self {
        Self::new(data, rows, cols, true)
    }

    /// (rows, cols) as used.
    fn shape(&self) -> (usize, usize) {
        if self.transposed {
            (self.cols, self.rows)
        } else {
            (self.rows, self.cols)
        }
    }

    /// (row stride, column stride) into `data`, as used.
    fn strides(&self) -> (isize, isize) {
        if self.transposed {
            (1, self.cols as isize)
        } else {
            (self.cols as isize, 1)
        }
    }

    fn faer(&self) -> MatRef<'a, f32> {
        let stored =
            MatRef::from_row_major_slice(&self.data[..self.rows * self.cols], self.rows, self.cols);
        if self.transposed {
            stored.transpose()
        } else {
            stored
        }
    }
}

/// The library that computes a product.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Kernel {
    /// faer's matmul, single-threaded (what [`matmul`] runs).
    Faer,
    /// matrixmultiply's sgemm (AVX2/FMA or AVX-512 micro-kernels, by run-time detection).
    MatrixMultiply,
}

/// `c = a·b`, or `c += a·b` with `accumulate`; `c` is row-major `m × n`.
///
/// # Panics
/// If the shapes do not agree.
pub fn matmul(a: Operand, b: Operand, c: &mut [f32], accumulate: bool) {
    matmul_with(Kernel::Faer, a, b, c, accumulate);
}

/// [`matmul`] on a given kernel (for benchmarks and for testing one kernel against the
/// other).
///
/// # Panics
/// If the shapes do not agree (`m · n` overflowing `usize` included).
pub fn matmul_with(kernel: Kernel, a: Operand, b: Operand, c: &mut [f32], accumulate: bool) {
    let (m, k) = a.shape();
    let (k2, n) = b.shape();
    // Checked: with k = 0 both operands are empty whatever m and n are, and a wrapped m · n
    // would let sgemm write m × n values into a short `c`.
    assert!(
        k == k2 && m.checked_mul(n) == Some(c.len()),
        "matmul shapes {m}×{k} · {k2}×{n} into {}",
        c.len()
    );
    if m == 0 || n == 0 {
        return;
    }
    match kernel {
        Kernel::Faer => {
            let accum = if accumulate {
                Accum::Add
            } else {
                Accum::Replace
            };
            let dst = MatMut::from_row_major_slice_mut(c, m, n);
            faer_matmul(dst, accum, a.faer(), b.faer(), 1.0f32, Par::Seq);
            clear_upper_vector_state();
        }
        Kernel::MatrixMultiply => {
            let ((rsa, csa), (rsb, csb)) = (a.strides(), b.strides());
            let beta = if accumulate { 1.0 } else { 0.0 };
            // SAFETY: the constructors and the assert above bound every index sgemm forms
            // from these strides: a is m×k inside a.data, b is k×n inside b.data, c is m×n
            // row-major and exclusively borrowed.
            unsafe {
                matrixmultiply::sgemm(
                    m,
                    k,
                    n,
                    1.0,
                    a.data.as_ptr(),
                    rsa,
                    csa,
                    b.data.as_ptr(),
                    rsb,
                    csb,
                    beta,
                    c.as_mut_ptr(),
                    n as isize,
                    1,
                );
            }
        }
    }
}

/// `vzeroupper` after faer's AVX kernels, which return with the upper halves of the vector
/// registers dirty: the scalar SSE code that follows (libm's `tanhf`, for one) otherwise runs
/// with a false dependency on them — PPO's update ran 1.8× slower without this.
fn clear_upper_vector_state() {
    #[cfg(target_arch = "x86_64")]
    if std::arch::is_x86_feature_detected!("avx") {
        // SAFETY: AVX is present (checked above); vzeroupper only zeroes upper vector halves,
        // which hold nothing live between Rust statements.
        unsafe { zeroupper() }
    }
}

#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx")]
unsafe fn zeroupper() {
    std::arch::x86_64::_mm256_zeroupper();
}

#[cfg(test)]
mod tests {
    use super::*;

    fn values(n: usize, seed: usize) -> Vec<f32> {
        (0..n)
            .map(|i| ((i * 7919 + seed * 104_729) % 1009) as f32 / 1009.0 - 0.5)
            .collect()
    }

    /// The product by the definition, in f64.
    fn reference(a: &Operand, b: &Operand) -> Vec<f64> {
        let ((m, k), (_, n)) = (a.shape(), b.shape());
        let ((rsa, csa), (rsb, csb)) = (a.strides(), b.strides());
        let at = |i: usize, j: usize| f64::from(a.data[i * rsa as usize + j * csa as usize]);
        let bt = |i: usize, j: usize| f64::from(b.data[i * rsb as usize + j * csb as usize]);
        let mut c = vec![0.0; m * n];
        for i in 0..m {
            for j in 0..n {
                c[i * n + j] = (0..k).map(|p| at(i, p) * bt(p, j)).sum();
            }
        }
        c
    }

    /// Every product shape of a DDPG(+HER) update on Fetch (batch 256, 3×256, inputs 28 and
    /// 32, outputs 4 and 1), and an acting row: both kernels, replacing and accumulating,
    /// agree with the f64 product to 1e-5 of the operands' scale.
    #[test]
    fn both_kernels_compute_every_update_shape() {
        // (m, k, n, a transposed, b transposed) as used.
        let shapes = [
            (256, 28, 256, false, false),
            (256, 32, 256, false, false),
            (256, 256, 256, false, false),
            (256, 256, 4, false, false),
            (256, 256, 1, false, false),
            (1, 28, 256, false, false),
            (28, 256, 256, true, false),
            (256, 256, 256, true, false),
            (256, 256, 4, true, false),
            (256, 256, 1, true, false),
            (256, 256, 256, false, true),
            (256, 4, 256, false, true),
            (256, 1, 256, false, true),
            (256, 256, 32, false, true),
            (3, 5, 2, true, true),
        ];
        for (m, k, n, ta, tb) in shapes {
            let (a_data, b_data) = (values(m * k, 1), values(k * n, 2));
            let a = Operand::new(&a_data, if ta { k } else { m }, if ta { m } else { k }, ta);
            let b = Operand::new(&b_data, if tb { n } else { k }, if tb { k } else { n }, tb);
            let want = reference(&a, &b);
            let bound = 1e-5 * k as f64 * 0.25;
            for kernel in [Kernel::Faer, Kernel::MatrixMultiply] {
                let mut c = vec![0.0; m * n];
                matmul_with(kernel, a, b, &mut c, false);
                let mut acc = vec![1.0; m * n];
                matmul_with(kernel, a, b, &mut acc, true);
                for i in 0..m * n {
                    let (got, added) = (f64::from(c[i]), f64::from(acc[i]) - 1.0);
                    assert!(
                        (got - want[i]).abs() <= bound && (added - want[i]).abs() <= bound,
                        "{kernel:?} {m}×{k}·{k}×{n} (ta {ta}, tb {tb}) at {i}: {got} / {added} vs {}",
                        want[i]
                    );
                }
            }
        }
    }

    /// `rows · cols` past `usize` is refused, not wrapped (to 0 here, which a short slice
    /// would pass in release builds).
    #[test]
    #[should_panic(expected = "rows · cols overflows usize")]
    fn an_operand_whose_size_overflows_usize_panics_with_the_shape() {
        let _ = Operand::t(&[], usize::MAX / 2 + 1, 2);
    }

    /// Two empty operands (k = 0) whose product m × n overflows `usize`: refused before
    /// sgemm would write m × n values into `c`.
    #[test]
    #[should_panic(expected = "matmul shapes")]
    fn a_product_whose_size_overflows_usize_panics_with_the_shapes() {
        let (m, n) = (1usize << 33, 1usize << 31);
        let mut c = vec![0.0; 0];
        matmul_with(
            Kernel::MatrixMultiply,
            Operand::plain(&[], m, 0),
            Operand::plain(&[], 0, n),
            &mut c,
            false,
        );
    }

    #[test]
    #[should_panic(expected = "matmul shapes")]
    fn mismatched_shapes_panic_with_the_shapes() {
        let (a, b) = (vec![0.0; 6], vec![0.0; 6]);
        let mut c = vec![0.0; 4];
        matmul(
            Operand::plain(&a, 2, 3),
            Operand::plain(&b, 2, 3),
            &mut c,
            false,
        );
    }
}
