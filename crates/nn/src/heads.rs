//! The computations an actor-critic agent asks of its networks, on packed host rows:
//! forward passes, the deterministic actor head `max_u·tanh(·)`, a squared-error regression
//! step and the deterministic policy gradient through a critic. Callers stay free of dfdx.

use dfdx::prelude::*;

use crate::{Mlp, NnError};

/// The one copy dfdx requires: a tensor owns its storage.
fn rows_of(
    net: &Mlp,
    x: &[f32],
    rows: usize,
) -> Result<Tensor<(usize, usize), f32, crate::Device>, NnError> {
    let cols = net.input_dim();
    if x.len() != rows * cols {
        return Err(NnError::Shape(format!(
            "{} values for {rows} rows of {cols}",
            x.len()
        )));
    }
    Ok(net.device().tensor_from_vec(x.to_vec(), (rows, cols)))
}

/// `net(x)` for `rows` packed rows.
pub fn forward(net: &Mlp, x: &[f32], rows: usize) -> Result<Vec<f32>, NnError> {
    let mut out = Vec::new();
    forward_into(net, x, rows, &mut out)?;
    Ok(out)
}

/// `net(x)` into `out` (resized; its allocation reused).
pub fn forward_into(net: &Mlp, x: &[f32], rows: usize, out: &mut Vec<f32>) -> Result<(), NnError> {
    let y = net.forward(rows_of(net, x, rows)?);
    out.resize(rows * net.output_dim(), 0.0);
    y.copy_into(out);
    Ok(())
}

/// The deterministic actor head: `max_u·tanh(actor(x))`.
pub fn deterministic_action(
    actor: &Mlp,
    x: &[f32],
    rows: usize,
    max_u: f32,
) -> Result<Vec<f32>, NnError> {
    let mut out = Vec::new();
    deterministic_action_into(actor, x, rows, max_u, &mut out)?;
    Ok(out)
}

/// The deterministic actor head into `out` (resized; its allocation reused).
pub fn deterministic_action_into(
    actor: &Mlp,
    x: &[f32],
    rows: usize,
    max_u: f32,
    out: &mut Vec<f32>,
) -> Result<(), NnError> {
    let u = actor.forward(rows_of(actor, x, rows)?).tanh() * max_u;
    out.resize(rows * actor.output_dim(), 0.0);
    u.copy_into(out);
    Ok(())
}

/// Gradient of `mean((net(x) − target)²)` into `grads` (shaped as the parameters); returns
/// the loss. `target` holds one value per output per row.
pub fn squared_error_gradients(
    net: &Mlp,
    x: &[f32],
    target: &[f32],
    rows: usize,
    grads: &mut [Vec<f32>],
) -> Result<f32, NnError> {
    let x = rows_of(net, x, rows)?;
    let outs = net.output_dim();
    if target.len() != rows * outs {
        return Err(NnError::Shape(format!(
            "{} targets for {rows} rows of {outs}",
            target.len()
        )));
    }
    let y = net.device().tensor_from_vec(target.to_vec(), (rows, outs));
    let loss = (net.forward(x.leaky_traced()) - y)
        .square()
        .mean::<Rank0, _>();
    let value = loss.retaped::<NoneTape>().array();
    net.gradients_into(&loss.backward(), grads);
    Ok(value)
}

/// The deterministic policy gradient: the gradient, with respect to the actor only, of
/// `−mean critic([tanh(actor(x)), x]) + action_l2·mean(tanh(actor(x))²)` into `grads`;
/// returns the loss. The critic's input is the scaled action `π/max_u = tanh(·)` followed by
/// the actor's input row.
pub fn policy_gradients(
    actor: &Mlp,
    critic: &Mlp,
    x: &[f32],
    rows: usize,
    action_l2: f32,
    grads: &mut [Vec<f32>],
) -> Result<f32, NnError> {
    let act = actor.output_dim();
    if critic.input_dim() != act + actor.input_dim() || critic.output_dim() != 1 {
        return Err(NnError::Shape(format!(
            "critic {:?} does not take [action ({act}), actor input ({})] to one value",
            critic.sizes(),
            actor.input_dim()
        )));
    }
    let x = rows_of(actor, x, rows)?;
    let scaled = actor.forward(x.clone().leaky_traced()).tanh();
    // π/max_u feeds both the critic and the penalty: split the tape so both paths reach it.
    let (scaled, tape) = scaled.split_tape();
    let q = critic.forward((scaled.clone().put_tape(tape), x).concat_along(Axis::<1>));
    let penalty = scaled.leaky_traced().square().mean::<Rank0, _>() * action_l2;
    let loss = q.mean::<Rank0, _>().negate() + penalty;
    let value = loss.retaped::<NoneTape>().array();
    actor.gradients_into(&loss.backward(), grads);
    Ok(value)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::{Activation, Device};
    use rand::SeedableRng;

    fn nets() -> (Mlp, Mlp) {
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(3);
        let dev = Device::default();
        let actor = Mlp::new(&dev, &[3, 5, 2], Activation::Relu, &mut rng);
        let mut critic = Mlp::new(&dev, &[5, 6, 1], Activation::Relu, &mut rng);
        critic.update_params(|p| p[1].iter_mut().for_each(|b| *b = 0.05));
        (actor, critic)
    }

    fn actor_loss(actor: &Mlp, critic: &Mlp, x: &[f32], rows: usize, l2: f32) -> f32 {
        let u = deterministic_action(actor, x, rows, 1.0).unwrap();
        let a = actor.output_dim();
        let d = actor.input_dim();
        let mut xq = Vec::new();
        for r in 0..rows {
            xq.extend_from_slice(&u[r * a..(r + 1) * a]);
            xq.extend_from_slice(&x[r * d..(r + 1) * d]);
        }
        let q = forward(critic, &xq, rows).unwrap();
        let mean_q = q.iter().sum::<f32>() / rows as f32;
        let pen = u.iter().map(|v| v * v).sum::<f32>() / u.len() as f32;
        -mean_q + l2 * pen
    }

    #[test]
    fn policy_gradients_match_finite_differences() {
        let (actor, critic) = nets();
        let x = [0.2, -0.4, 0.7, -0.1, 0.3, 0.5];
        let mut g = actor.zeros_like_params();
        let loss = policy_gradients(&actor, &critic, &x, 2, 0.5, &mut g).unwrap();
        assert!((loss - actor_loss(&actor, &critic, &x, 2, 0.5)).abs() < 1e-5);
        let h = 1e-2;
        for (buf, idx) in [(0usize, 4usize), (0, 11), (1, 2), (2, 3), (3, 1)] {
            let mut plus = actor.clone();
            plus.update_params(|p| p[buf][idx] += h);
            let mut minus = actor.clone();
            minus.update_params(|p| p[buf][idx] -= h);
            let numeric = (actor_loss(&plus, &critic, &x, 2, 0.5)
                - actor_loss(&minus, &critic, &x, 2, 0.5))
                / (2.0 * h);
            assert!(
                (numeric - g[buf][idx]).abs() < 2e-3,
                "actor {buf}[{idx}]: {numeric} vs {}",
                g[buf][idx]
            );
        }
    }

    #[test]
    fn squared_error_gradients_match_finite_differences() {
        let (_, critic) = nets();
        let x = [0.2, -0.4, 0.7, -0.1, 0.3, 0.5, 0.1, 0.0, -0.3, 0.9];
        let y = [-1.0, 0.5];
        let loss_of = |c: &Mlp| {
            let q = forward(c, &x, 2).unwrap();
            q.iter()
                .zip(&y)
                .map(|(q, y)| (q - y) * (q - y))
                .sum::<f32>()
                / 2.0
        };
        let mut g = critic.zeros_like_params();
        let loss = squared_error_gradients(&critic, &x, &y, 2, &mut g).unwrap();
        assert!((loss - loss_of(&critic)).abs() < 1e-5);
        let h = 1e-2;
        for (buf, idx) in [(0usize, 7usize), (1, 3), (2, 5), (3, 0)] {
            let mut plus = critic.clone();
            plus.update_params(|p| p[buf][idx] += h);
            let mut minus = critic.clone();
            minus.update_params(|p| p[buf][idx] -= h);
            let numeric = (loss_of(&plus) - loss_of(&minus)) / (2.0 * h);
            assert!(
                (numeric - g[buf][idx]).abs() < 2e-3,
                "critic {buf}[{idx}]: {numeric} vs {}",
                g[buf][idx]
            );
        }
    }
}
