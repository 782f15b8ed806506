//! The hot path without a tensor library: MLP forward and backward on the flat parameter
//! buffers, over `matrixmultiply`'s sgemm, with every intermediate in a reused
//! [`Workspace`] — no allocation per update once the workspace has grown. The dfdx path in
//! [`Mlp::forward`](crate::Mlp::forward) is the reference these are tested against.

use crate::{Activation, Mlp};

/// A row-major matrix operand: data, rows, columns, and whether to use its transpose.
#[derive(Clone, Copy)]
struct Operand<'a> {
    data: &'a [f32],
    rows: usize,
    cols: usize,
    transposed: bool,
}

impl<'a> Operand<'a> {
    fn plain(data: &'a [f32], rows: usize, cols: usize) -> Self {
        Self {
            data,
            rows,
            cols,
            transposed: false,
        }
    }
    fn t(data: &'a [f32], rows: usize, cols: usize) -> Self {
        Self {
            data,
            rows,
            cols,
            transposed: true,
        }
    }
    /// (rows, cols) as used, and (row stride, column stride) into `data`.
    fn used(&self) -> (usize, usize, isize, isize) {
        if self.transposed {
            (self.cols, self.rows, 1, self.cols as isize)
        } else {
            (self.rows, self.cols, self.cols as isize, 1)
        }
    }
}

/// `c = a·b` (or `c += a·b` with `accumulate`); `c` is row-major `m × n`.
fn matmul(a: Operand, b: Operand, c: &mut [f32], accumulate: bool) {
    let (m, k, rsa, csa) = a.used();
    let (k2, n, rsb, csb) = b.used();
    assert!(
        k == k2 && c.len() == m * n,
        "matmul shapes {m}×{k} · {k2}×{n} into {}",
        c.len()
    );
    assert!(a.data.len() >= a.rows * a.cols && b.data.len() >= b.rows * b.cols);
    if m == 0 || n == 0 {
        return;
    }
    let beta = if accumulate { 1.0 } else { 0.0 };
    // SAFETY: the asserts above bound every index sgemm forms from these strides:
    // a is m×k with strides (rsa, csa) inside a.data, b is k×n inside b.data, c is m×n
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

/// Activations of one forward pass, kept for the backward pass.
#[derive(Debug, Clone, Default)]
pub struct Trace {
    /// `acts[0]` = input, `acts[l]` = output of layer l (after its activation, except the last).
    acts: Vec<Vec<f32>>,
    rows: usize,
}

impl Trace {
    /// The network's output of the last forward pass.
    pub fn output(&self) -> &[f32] {
        self.acts.last().map_or(&[], Vec::as_slice)
    }
}

/// Reused buffers for forward and backward passes.
#[derive(Debug, Clone, Default)]
pub struct Workspace {
    delta: Vec<f32>,
    prev: Vec<f32>,
}

impl Mlp {
    /// Forward pass on packed rows, keeping the activations in `trace`.
    ///
    /// # Panics
    /// If `x` does not hold `rows` rows of the input width (the [`heads`](crate::heads)
    /// check this and return [`NnError::Shape`](crate::NnError::Shape) instead).
    pub fn forward_traced(&self, x: &[f32], rows: usize, trace: &mut Trace) {
        let _flush = crate::FlushDenormals::new();
        let sizes = self.sizes();
        assert_eq!(
            x.len(),
            rows * sizes[0],
            "input of {} values for {rows} rows",
            x.len()
        );
        let layers = sizes.len() - 1;
        trace.acts.resize_with(layers + 1, Vec::new);
        trace.rows = rows;
        trace.acts[0].clear();
        trace.acts[0].extend_from_slice(x);
        let params = self.params();
        for l in 0..layers {
            let (i, o) = (sizes[l], sizes[l + 1]);
            let (head, tail) = trace.acts.split_at_mut(l + 1);
            let (input, out) = (&head[l], &mut tail[0]);
            out.resize(rows * o, 0.0);
            let bias = &params[2 * l + 1];
            for row in out.chunks_exact_mut(o) {
                row.copy_from_slice(bias);
            }
            matmul(
                Operand::plain(input, rows, i),
                Operand::plain(&params[2 * l], i, o),
                out,
                true,
            );
            if l + 1 < layers {
                match self.activation() {
                    Activation::Relu => out.iter_mut().for_each(|v| *v = v.max(0.0)),
                    Activation::Tanh => out.iter_mut().for_each(|v| *v = v.tanh()),
                }
            }
        }
    }

    /// Backward pass from `d_out` (gradient of the loss with respect to the last forward
    /// pass's output). Writes parameter gradients into `grads` when given, and the gradient
    /// with respect to the input into `d_input` when given.
    ///
    /// # Panics
    /// If `d_out` or `grads` do not match the network and the trace's rows.
    pub fn backward(
        &self,
        trace: &Trace,
        d_out: &[f32],
        mut grads: Option<&mut [Vec<f32>]>,
        d_input: Option<&mut Vec<f32>>,
        ws: &mut Workspace,
    ) {
        let _flush = crate::FlushDenormals::new();
        let sizes = self.sizes();
        let layers = sizes.len() - 1;
        let rows = trace.rows;
        let params = self.params();
        ws.delta.clear();
        ws.delta.extend_from_slice(d_out);
        let want_input = d_input.is_some();
        for l in (0..layers).rev() {
            let (i, o) = (sizes[l], sizes[l + 1]);
            if let Some(g) = grads.as_deref_mut() {
                let (gw, rest) = g[2 * l..].split_at_mut(1);
                matmul(
                    Operand::t(&trace.acts[l], rows, i),
                    Operand::plain(&ws.delta, rows, o),
                    &mut gw[0],
                    false,
                );
                let gb = &mut rest[0];
                gb.iter_mut().for_each(|v| *v = 0.0);
                for row in ws.delta.chunks_exact(o) {
                    gb.iter_mut().zip(row).for_each(|(g, d)| *g += d);
                }
            }
            if l == 0 && !want_input {
                break;
            }
            // Gradient into this layer's input, then through the previous activation.
            ws.prev.resize(rows * i, 0.0);
            matmul(
                Operand::plain(&ws.delta, rows, o),
                Operand::t(&params[2 * l], i, o),
                &mut ws.prev,
                false,
            );
            if l > 0 {
                let act = &trace.acts[l];
                match self.activation() {
                    Activation::Relu => ws.prev.iter_mut().zip(act).for_each(|(d, &a)| {
                        if a <= 0.0 {
                            *d = 0.0;
                        }
                    }),
                    Activation::Tanh => ws
                        .prev
                        .iter_mut()
                        .zip(act)
                        .for_each(|(d, &a)| *d *= 1.0 - a * a),
                }
            }
            std::mem::swap(&mut ws.delta, &mut ws.prev);
        }
        if let Some(d) = d_input {
            d.clear();
            d.extend_from_slice(&ws.delta);
        }
    }
}
