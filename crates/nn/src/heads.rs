//! The computations an actor-critic agent asks of its networks, on packed host rows:
//! forward passes, the deterministic actor head `max_u·tanh(·)`, a squared-error regression
//! step and the deterministic policy gradient through a critic. Callers stay free of any
//! tensor library; every buffer lives in a reused [`HeadWorkspace`].

use crate::{Mlp, NnError, Trace, Workspace};

/// Buffers the heads reuse from call to call.
#[derive(Debug, Clone, Default)]
pub struct HeadWorkspace {
    first: Trace,
    second: Trace,
    ws: Workspace,
    d_out: Vec<f32>,
    d_in: Vec<f32>,
    joined: Vec<f32>,
    actions: Vec<f32>,
}

impl HeadWorkspace {
    /// The mean of the outputs of the last traced forward pass through the first network
    /// (after [`squared_error_gradients`] of a critic: the mean Q of its batch).
    pub fn first_output_mean(&self) -> f32 {
        let out = self.first.output();
        if out.is_empty() {
            0.0
        } else {
            out.iter().sum::<f32>() / out.len() as f32
        }
    }
}

fn check(net: &Mlp, x: &[f32], rows: usize) -> Result<(), NnError> {
    let cols = net.input_dim();
    if x.len() == rows * cols {
        Ok(())
    } else {
        Err(NnError::Shape(format!(
            "{} values for {rows} rows of {cols}",
            x.len()
        )))
    }
}

/// `net(x)` for `rows` packed rows.
pub fn forward(net: &Mlp, x: &[f32], rows: usize) -> Result<Vec<f32>, NnError> {
    let mut out = Vec::new();
    forward_into(net, x, rows, &mut out, &mut HeadWorkspace::default())?;
    Ok(out)
}

/// `net(x)` into `out` (resized; its allocation reused).
pub fn forward_into(
    net: &Mlp,
    x: &[f32],
    rows: usize,
    out: &mut Vec<f32>,
    hw: &mut HeadWorkspace,
) -> Result<(), NnError> {
    check(net, x, rows)?;
    net.forward_traced(x, rows, &mut hw.first);
    out.clear();
    out.extend_from_slice(hw.first.output());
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
    deterministic_action_into(
        actor,
        x,
        rows,
        max_u,
        &mut out,
        &mut HeadWorkspace::default(),
    )?;
    Ok(out)
}

/// The deterministic actor head into `out` (resized; its allocation reused).
pub fn deterministic_action_into(
    actor: &Mlp,
    x: &[f32],
    rows: usize,
    max_u: f32,
    out: &mut Vec<f32>,
    hw: &mut HeadWorkspace,
) -> Result<(), NnError> {
    check(actor, x, rows)?;
    actor.forward_traced(x, rows, &mut hw.first);
    out.clear();
    out.extend_from_slice(hw.first.output());
    crate::elementwise::scaled_tanh(out, max_u);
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
    hw: &mut HeadWorkspace,
) -> Result<f32, NnError> {
    check(net, x, rows)?;
    let outs = net.output_dim();
    if target.len() != rows * outs {
        return Err(NnError::Shape(format!(
            "{} targets for {rows} rows of {outs}",
            target.len()
        )));
    }
    net.forward_traced(x, rows, &mut hw.first);
    let n = (rows * outs) as f32;
    let mut loss = 0.0f32;
    hw.d_out.clear();
    for (&y, &t) in hw.first.output().iter().zip(target) {
        loss += (y - t) * (y - t);
        hw.d_out.push(2.0 * (y - t) / n);
    }
    net.backward(&hw.first, &hw.d_out, Some(grads), None, &mut hw.ws);
    Ok(loss / n)
}

/// The deterministic policy gradient: the gradient, with respect to the actor only, of
/// `−mean critic([tanh(actor(x)), x]) + action_l2·mean(tanh(actor(x))²)` into `grads`;
/// returns the loss. The critic's input is the scaled action `π/max_u = tanh(·)` followed by
/// the actor's input row; the critic's own weight gradients are not computed.
pub fn policy_gradients(
    actor: &Mlp,
    critic: &Mlp,
    x: &[f32],
    rows: usize,
    action_l2: f32,
    grads: &mut [Vec<f32>],
    hw: &mut HeadWorkspace,
) -> Result<f32, NnError> {
    let act = actor.output_dim();
    let width = actor.input_dim();
    if critic.input_dim() != act + width || critic.output_dim() != 1 {
        return Err(NnError::Shape(format!(
            "critic {:?} does not take [action ({act}), actor input ({width})] to one value",
            critic.sizes()
        )));
    }
    check(actor, x, rows)?;
    actor.forward_traced(x, rows, &mut hw.first);
    hw.actions.clear();
    hw.actions.extend_from_slice(hw.first.output());
    crate::elementwise::scaled_tanh(&mut hw.actions, 1.0);
    hw.joined.clear();
    for r in 0..rows {
        hw.joined
            .extend_from_slice(&hw.actions[r * act..(r + 1) * act]);
        hw.joined.extend_from_slice(&x[r * width..(r + 1) * width]);
    }
    critic.forward_traced(&hw.joined, rows, &mut hw.second);
    let q_mean = hw.second.output().iter().sum::<f32>() / rows as f32;
    let penalty_n = (rows * act) as f32;
    let penalty = hw.actions.iter().map(|u| u * u).sum::<f32>() / penalty_n;

    // d(loss)/dQ = −1/rows for every row; back through the critic to its input only.
    hw.d_out.clear();
    hw.d_out.resize(rows, -1.0 / rows as f32);
    critic.backward(&hw.second, &hw.d_out, None, Some(&mut hw.d_in), &mut hw.ws);
    // The action part of the critic's input gradient, plus the penalty's, through tanh.
    hw.d_out.clear();
    for r in 0..rows {
        for j in 0..act {
            let u = hw.actions[r * act + j];
            let du = hw.d_in[r * (act + width) + j] + action_l2 * 2.0 * u / penalty_n;
            hw.d_out.push(du * (1.0 - u * u));
        }
    }
    actor.backward(&hw.first, &hw.d_out, Some(grads), None, &mut hw.ws);
    Ok(-q_mean + action_l2 * penalty)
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
        let loss = policy_gradients(
            &actor,
            &critic,
            &x,
            2,
            0.5,
            &mut g,
            &mut HeadWorkspace::default(),
        )
        .unwrap();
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
        let loss =
            squared_error_gradients(&critic, &x, &y, 2, &mut g, &mut HeadWorkspace::default())
                .unwrap();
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
