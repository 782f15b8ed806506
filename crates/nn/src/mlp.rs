//! A runtime-sized multilayer perceptron: its parameters in flat host buffers (what the
//! native passes, Adam, Polyak averaging and save/load work on), and dfdx tensors of them
//! built on first use by the tensor API (the reference path), dropped when they change.

use std::sync::OnceLock;

use dfdx::prelude::*;
use rand::Rng;
use serde::{Deserialize, Serialize};

use crate::{Device, Init, NnError};

/// A batch of row vectors without a gradient tape.
pub type Batch = Tensor<(usize, usize), f32, Device>;
/// A batch of row vectors recording operations for backpropagation.
pub type Tracked = Tensor<(usize, usize), f32, Device, OwnedTape<f32, Device>>;

/// Hidden-layer nonlinearity.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Activation {
    /// max(0, x).
    #[default]
    Relu,
    /// tanh(x).
    Tanh,
}

/// Fully connected layers `sizes[0] → sizes[1] → … → sizes[n]`, the activation after every
/// layer but the last. Weights are stored input-major (`[fan_in, fan_out]`), so a layer is
/// `x·W + b`.
#[derive(Debug, Clone)]
pub struct Mlp {
    dev: Device,
    sizes: Vec<usize>,
    activation: Activation,
    /// `[w0, b0, w1, b1, …]`: the parameters.
    host: Vec<Vec<f32>>,
    /// dfdx tensors equal to `host`, built when the tensor API first needs them after a
    /// change (training never does, so an update copies nothing into them).
    tensors: OnceLock<Tensors>,
}

/// The parameters as dfdx tensors.
#[derive(Debug, Clone)]
struct Tensors {
    weights: Vec<Tensor<(usize, usize), f32, Device>>,
    biases: Vec<Tensor<(usize,), f32, Device>>,
}

/// An MLP's parameters and layout, for save/load.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct MlpSnapshot {
    /// Layer widths, input first.
    pub sizes: Vec<usize>,
    /// Hidden activation.
    pub activation: Activation,
    /// `[w0, b0, w1, b1, …]`, weights input-major.
    pub params: Vec<Vec<f32>>,
}

impl Mlp {
    /// Xavier-uniform weights (U(±√(6/(fan_in+fan_out)))) and zero biases, from `rng`.
    pub fn new(dev: &Device, sizes: &[usize], activation: Activation, rng: &mut impl Rng) -> Self {
        Self::with_init(dev, sizes, activation, Init::Xavier {}, rng)
    }

    /// Layers initialised by `init`, from `rng`.
    pub fn with_init(
        dev: &Device,
        sizes: &[usize],
        activation: Activation,
        init: Init,
        rng: &mut impl Rng,
    ) -> Self {
        let mut host = Vec::new();
        let layers = sizes.len().saturating_sub(1);
        for (l, pair) in sizes.windows(2).enumerate() {
            let (w, b) = init.layer(pair[0], pair[1], l + 1 == layers, rng);
            host.push(w);
            host.push(b);
        }
        Self {
            dev: dev.clone(),
            sizes: sizes.to_vec(),
            activation,
            host,
            tensors: OnceLock::new(),
        }
    }

    /// The parameters as dfdx tensors (built from the host buffers if they changed).
    fn tensors(&self) -> &Tensors {
        self.tensors.get_or_init(|| {
            let mut t = Tensors {
                weights: Vec::new(),
                biases: Vec::new(),
            };
            for (l, pair) in self.sizes.windows(2).enumerate() {
                let (i, o) = (pair[0], pair[1]);
                t.weights
                    .push(self.dev.tensor_from_vec(self.host[2 * l].clone(), (i, o)));
                t.biases
                    .push(self.dev.tensor_from_vec(self.host[2 * l + 1].clone(), (o,)));
            }
            t
        })
    }

    /// Marks the dfdx tensors stale after the host buffers changed.
    fn params_changed(&mut self) {
        self.tensors = OnceLock::new();
    }

    /// Hidden activation.
    pub fn activation(&self) -> Activation {
        self.activation
    }

    /// Layer widths, input first.
    pub fn sizes(&self) -> &[usize] {
        &self.sizes
    }

    /// Input width.
    pub fn input_dim(&self) -> usize {
        self.sizes[0]
    }

    /// Output width.
    pub fn output_dim(&self) -> usize {
        self.sizes[self.sizes.len() - 1]
    }

    /// The device.
    pub fn device(&self) -> &Device {
        &self.dev
    }

    /// Sizes of the parameter buffers, `[w0, b0, w1, b1, …]`.
    pub fn param_sizes(&self) -> Vec<usize> {
        self.host.iter().map(Vec::len).collect()
    }

    /// The parameters, `[w0, b0, w1, b1, …]`.
    pub fn params(&self) -> &[Vec<f32>] {
        &self.host
    }

    /// Zeroed buffers shaped like the parameters (for gradients).
    pub fn zeros_like_params(&self) -> Vec<Vec<f32>> {
        self.host.iter().map(|p| vec![0.0; p.len()]).collect()
    }

    /// A tape-free batch from `rows` row vectors packed in `data`.
    pub fn batch(&self, data: Vec<f32>, rows: usize) -> Result<Batch, NnError> {
        let cols = self.input_dim();
        if data.len() != rows * cols {
            return Err(NnError::Shape(format!(
                "{} values for {rows} rows of {cols}",
                data.len()
            )));
        }
        Ok(self.dev.tensor_from_vec(data, (rows, cols)))
    }

    /// The network's output for `x`, recording on `x`'s tape if it has one.
    pub fn forward<T>(
        &self,
        x: Tensor<(usize, usize), f32, Device, T>,
    ) -> Tensor<(usize, usize), f32, Device, T>
    where
        T: Tape<f32, Device> + Merge<NoneTape>,
    {
        let t = self.tensors();
        let last = t.weights.len() - 1;
        let mut h = x;
        for (l, (w, b)) in t.weights.iter().zip(&t.biases).enumerate() {
            let rows = h.shape().0;
            let out = w.shape().1;
            let bias = b.clone().broadcast_like::<_, Axis<0>>(&(rows, out));
            h = h.matmul(w.clone()) + bias;
            if l < last {
                h = match self.activation {
                    Activation::Relu => h.relu(),
                    Activation::Tanh => h.tanh(),
                };
            }
        }
        h
    }

    /// Copies this network's parameter gradients out of `grads` (from a [`Mlp::forward`]
    /// since the parameters last changed) into `out`.
    pub fn gradients_into(&self, grads: &Gradients<f32, Device>, out: &mut [Vec<f32>]) {
        let t = self.tensors();
        for (l, (w, b)) in t.weights.iter().zip(&t.biases).enumerate() {
            grads.get(w).copy_into(&mut out[2 * l]);
            grads.get(b).copy_into(&mut out[2 * l + 1]);
        }
    }

    /// Changes the parameters through `f` (on the host buffers).
    pub fn update_params(&mut self, f: impl FnOnce(&mut [Vec<f32>])) {
        f(&mut self.host);
        self.params_changed();
    }

    /// `self ← polyak·self + (1 − polyak)·main` (the target-network update).
    pub fn polyak_update(&mut self, main: &Mlp, polyak: f32) {
        let _flush = crate::FlushDenormals::new();
        for (t, m) in self.host.iter_mut().zip(&main.host) {
            crate::elementwise::polyak(t, m, polyak);
        }
        self.params_changed();
    }

    /// Copies `main`'s parameters (same layout) into this network.
    pub fn copy_params_from(&mut self, main: &Mlp) {
        self.polyak_update(main, 0.0);
    }

    /// Whether every parameter is finite.
    pub fn is_finite(&self) -> bool {
        self.host.iter().all(|b| crate::elementwise::all_finite(b))
    }

    /// Parameters and layout.
    pub fn snapshot(&self) -> MlpSnapshot {
        MlpSnapshot {
            sizes: self.sizes.clone(),
            activation: self.activation,
            params: self.host.clone(),
        }
    }

    /// Loads saved parameters; the layout must match.
    pub fn restore(&mut self, s: &MlpSnapshot) -> Result<(), NnError> {
        if s.sizes != self.sizes || s.activation != self.activation {
            return Err(NnError::Shape(format!(
                "network {:?} ({:?}), saved {:?} ({:?})",
                self.sizes, self.activation, s.sizes, s.activation
            )));
        }
        if s.params
            .iter()
            .map(Vec::len)
            .ne(self.host.iter().map(Vec::len))
        {
            return Err(NnError::Shape(
                "saved parameter buffers of other sizes".into(),
            ));
        }
        self.host.clone_from(&s.params);
        self.params_changed();
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::SeedableRng;

    fn net(sizes: &[usize]) -> Mlp {
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(0);
        Mlp::new(&Device::default(), sizes, Activation::Relu, &mut rng)
    }

    #[test]
    fn forward_equals_a_hand_computation() {
        let mut m = net(&[2, 2, 1]);
        m.update_params(|p| {
            p[0].copy_from_slice(&[1.0, -1.0, 2.0, 0.5]); // W0 = [[1, -1], [2, 0.5]]
            p[1].copy_from_slice(&[0.0, 1.0]);
            p[2].copy_from_slice(&[3.0, -2.0]);
            p[3].copy_from_slice(&[0.25]);
        });
        let x = m.batch(vec![1.0, 1.0, -1.0, 0.0], 2).unwrap();
        let y = m.forward(x).as_vec();
        // row 1: h = relu([3, 0.5]) → 3·3 − 2·0.5 + 0.25 = 8.25
        // row 2: h = relu([-1, 2]) = [0, 2] → −4 + 0.25 = −3.75
        assert_eq!(y, vec![8.25, -3.75]);
        // The tensor path follows every later change of the parameters.
        m.update_params(|p| p[3][0] = 1.25);
        let x = m.batch(vec![1.0, 1.0, -1.0, 0.0], 2).unwrap();
        assert_eq!(m.forward(x).as_vec(), vec![9.25, -2.75]);
        let target = m.clone();
        let mut other = net(&[2, 2, 1]);
        other.copy_params_from(&target);
        let x = other.batch(vec![1.0, 1.0], 1).unwrap();
        assert_eq!(other.forward(x).as_vec(), vec![9.25]);
    }

    #[test]
    fn gradients_match_finite_differences() {
        let mut m = net(&[3, 4, 2]);
        m.update_params(|p| p[1].iter_mut().for_each(|b| *b = 0.1));
        let data = vec![0.3, -0.2, 0.5, -0.7, 0.1, 0.9];
        let loss_of = |m: &Mlp| -> f32 {
            let y = m.forward(m.batch(data.clone(), 2).unwrap());
            y.square().mean::<Rank0, _>().array()
        };
        let x = m.batch(data.clone(), 2).unwrap();
        let grads = m
            .forward(x.leaky_traced())
            .square()
            .mean::<Rank0, _>()
            .backward();
        let mut g = m.zeros_like_params();
        m.gradients_into(&grads, &mut g);
        for (buf, idx) in [(0usize, 5usize), (1, 2), (2, 3), (3, 1)] {
            let h = 1e-2;
            let mut plus = m.clone();
            plus.update_params(|p| p[buf][idx] += h);
            let mut minus = m.clone();
            minus.update_params(|p| p[buf][idx] -= h);
            let numeric = (loss_of(&plus) - loss_of(&minus)) / (2.0 * h);
            assert!(
                (numeric - g[buf][idx]).abs() < 1e-3,
                "param {buf}[{idx}]: {numeric} vs {}",
                g[buf][idx]
            );
        }
    }

    #[test]
    fn polyak_update_equals_its_formula() {
        let mut target = net(&[2, 3, 1]);
        let mut main = net(&[2, 3, 1]);
        main.update_params(|p| p.iter_mut().flatten().for_each(|x| *x = 1.0));
        target.update_params(|p| p.iter_mut().flatten().for_each(|x| *x = -1.0));
        target.polyak_update(&main, 0.95);
        assert!(target
            .params()
            .iter()
            .flatten()
            .all(|&x| (x - (-0.95 + 0.05)).abs() < 1e-6));
        // and the tensors follow the host buffers
        let y = target
            .forward(target.batch(vec![0.0, 0.0], 1).unwrap())
            .as_vec();
        assert!((y[0] - (-0.9 + 3.0 * 0.0)).abs() < 1e-6, "{y:?}");
    }

    #[test]
    fn xavier_bounds_and_zero_biases() {
        let m = net(&[25, 256, 1]);
        let a = (6.0f32 / (25.0 + 256.0)).sqrt();
        assert!(m.params()[0].iter().all(|w| w.abs() <= a));
        assert!(m.params()[0].iter().any(|w| w.abs() > 0.9 * a));
        assert!(m.params()[1].iter().all(|&b| b == 0.0));
    }

    #[test]
    fn snapshot_restores_and_checks_layout() {
        let a = net(&[2, 3, 1]);
        let mut b = net(&[2, 3, 1]);
        b.update_params(|p| p.iter_mut().flatten().for_each(|x| *x = 0.0));
        b.restore(&a.snapshot()).unwrap();
        assert_eq!(a.params(), b.params());
        assert!(net(&[2, 4, 1]).restore(&a.snapshot()).is_err());
    }
}
