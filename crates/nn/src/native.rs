//! The hot path without a tensor library: MLP forward and backward on the flat parameter
//! buffers, over the [`gemm`](crate::gemm) layer, with every intermediate in a reused
//! [`Workspace`] — no allocation per update once the workspace has grown. The dfdx path in
//! [`Mlp::forward`](crate::Mlp::forward) is the reference these are tested against.

use crate::gemm::{matmul, Operand};
use crate::{Activation, Mlp};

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
                    Activation::Tanh => crate::elementwise::scaled_tanh(out, 1.0),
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
        if let Some(g) = grads.as_deref_mut() {
            column_sums(&ws.delta, sizes[layers], &mut g[2 * layers - 1]);
        }
        for l in (0..layers).rev() {
            let (i, o) = (sizes[l], sizes[l + 1]);
            if let Some(g) = grads.as_deref_mut() {
                matmul(
                    Operand::t(&trace.acts[l], rows, i),
                    Operand::plain(&ws.delta, rows, o),
                    &mut g[2 * l],
                    false,
                );
            }
            if l == 0 && !want_input {
                break;
            }
            // Gradient into this layer's input, then through the previous activation (whose
            // layer's bias gradient is summed in the same pass).
            ws.prev.resize(rows * i, 0.0);
            matmul(
                Operand::plain(&ws.delta, rows, o),
                Operand::t(&params[2 * l], i, o),
                &mut ws.prev,
                false,
            );
            if l > 0 {
                let bias_grad = grads.as_deref_mut().map(|g| g[2 * l - 1].as_mut_slice());
                activation_backward(
                    self.activation(),
                    &mut ws.prev,
                    &trace.acts[l],
                    i,
                    bias_grad,
                );
            }
            std::mem::swap(&mut ws.delta, &mut ws.prev);
        }
        if let Some(d) = d_input {
            d.clear();
            d.extend_from_slice(&ws.delta);
        }
    }
}

/// `sums[j] = Σ_rows d[row][j]` (the bias gradient of a layer from its output gradient).
fn column_sums(d: &[f32], width: usize, sums: &mut [f32]) {
    sums.iter_mut().for_each(|v| *v = 0.0);
    for row in d.chunks_exact(width) {
        sums.iter_mut().zip(row).for_each(|(s, &x)| *s += x);
    }
}

/// `d ← d·f′` through a hidden activation, from its outputs `a` (ReLU: 0 where `a ≤ 0`;
/// tanh: `1 − a²`), and, when given, the column sums of the result into `bias_grad` in the
/// same pass. Branch-free per element, so it vectorises (a data-dependent branch here cost a
/// fifth of an update in mispredictions).
fn activation_backward(
    activation: Activation,
    d: &mut [f32],
    a: &[f32],
    width: usize,
    bias_grad: Option<&mut [f32]>,
) {
    fn pass(
        d: &mut [f32],
        a: &[f32],
        width: usize,
        sums: Option<&mut [f32]>,
        f: impl Fn(f32, f32) -> f32,
    ) {
        let rows = d.chunks_exact_mut(width).zip(a.chunks_exact(width));
        match sums {
            Some(sums) => {
                sums.iter_mut().for_each(|v| *v = 0.0);
                for (dr, ar) in rows {
                    for ((x, &y), s) in dr.iter_mut().zip(ar).zip(sums.iter_mut()) {
                        *x = f(*x, y);
                        *s += *x;
                    }
                }
            }
            None => {
                for (dr, ar) in rows {
                    dr.iter_mut().zip(ar).for_each(|(x, &y)| *x = f(*x, y));
                }
            }
        }
    }
    match activation {
        Activation::Relu => pass(
            d,
            a,
            width,
            bias_grad,
            |x, y| if y <= 0.0 { 0.0 } else { x },
        ),
        Activation::Tanh => pass(d, a, width, bias_grad, |x, y| x * (1.0 - y * y)),
    }
}
