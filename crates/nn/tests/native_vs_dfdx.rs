//! The native passes (the `gemm` layer's kernels, the fused activation backward) against dfdx's
//! autodiff: on the shapes a Fetch DDPG update runs (batch 256, 3×256 hidden, inputs 28 for the
//! actor and 32 for the critic, outputs 4 and 1), on a tanh network and on a tiny one, to 1e-5
//! of each buffer's scale.

use dfdx::prelude::*;
use gadrl_nn::{Activation, Device, Mlp, Workspace};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

/// |a − b| ≤ 1e-5 · max(|b|, 1e-3) over the buffer, element by element.
fn assert_close(what: &str, a: &[f32], b: &[f32]) {
    assert_eq!(a.len(), b.len(), "{what}: lengths");
    let scale = b.iter().fold(1e-3f32, |m, x| m.max(x.abs()));
    for (i, (x, y)) in a.iter().zip(b).enumerate() {
        assert!(
            (x - y).abs() <= 1e-5 * scale,
            "{what}[{i}]: native {x} vs dfdx {y} (scale {scale})"
        );
    }
}

fn check(sizes: &[usize], rows: usize, activation: Activation, seed: u64) {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let net = Mlp::new(&Device::default(), sizes, activation, &mut rng);
    let x: Vec<f32> = (0..rows * sizes[0])
        .map(|_| rng.gen_range(-2.0..2.0))
        .collect();
    let mut trace = gadrl_nn::Trace::default();
    net.forward_traced(&x, rows, &mut trace);
    let input = net.batch(x.clone(), rows).expect("shape");
    let reference = net.forward(input.clone());
    assert_close("forward", trace.output(), &reference.as_vec());

    // Gradients of mean(output²) both ways.
    let n = trace.output().len() as f32;
    let d_out: Vec<f32> = trace.output().iter().map(|y| 2.0 * y / n).collect();
    let mut native = net.zeros_like_params();
    let mut d_in = Vec::new();
    net.backward(
        &trace,
        &d_out,
        Some(&mut native),
        Some(&mut d_in),
        &mut Workspace::default(),
    );
    let grads = net
        .forward(input.clone().leaky_traced())
        .square()
        .mean::<Rank0, _>()
        .backward();
    let mut auto = net.zeros_like_params();
    net.gradients_into(&grads, &mut auto);
    for (l, (a, b)) in native.iter().zip(&auto).enumerate() {
        assert_close(
            &format!("{sizes:?} {activation:?} parameter buffer {l}"),
            a,
            b,
        );
    }
    assert_close("input gradient", &d_in, &grads.get(&input).as_vec());

    // Weights only (the critic step), and input only (the actor step through the critic).
    let mut weights_only = net.zeros_like_params();
    let mut ws = Workspace::default();
    net.backward(&trace, &d_out, Some(&mut weights_only), None, &mut ws);
    assert_eq!(weights_only, native, "weights without the input gradient");
    let mut input_only = Vec::new();
    net.backward(&trace, &d_out, None, Some(&mut input_only), &mut ws);
    assert_eq!(input_only, d_in, "the input gradient without weights");
}

#[test]
fn fetch_actor_and_critic_passes_equal_dfdx() {
    check(&[28, 256, 256, 256, 4], 256, Activation::Relu, 1);
    check(&[32, 256, 256, 256, 1], 256, Activation::Relu, 2);
}

#[test]
fn tanh_and_tiny_networks_equal_dfdx() {
    check(&[28, 64, 64, 4], 256, Activation::Tanh, 3);
    check(&[5, 6, 1], 3, Activation::Relu, 4);
    check(&[3, 5, 2], 1, Activation::Tanh, 5);
}
