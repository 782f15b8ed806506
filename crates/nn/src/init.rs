//! Weight initialisations: each library the agents reproduce initialises its layers its own
//! way, and learning depends on it.

use nalgebra::DMatrix;
use rand::Rng;
use serde::{Deserialize, Serialize};

/// How an [`crate::Mlp`]'s layers start (`init = { kind = "torch" }`). The field-less kinds
/// are written `Xavier {}` so that a key beside their `kind` is an error, not ignored.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case", tag = "kind", deny_unknown_fields)]
pub enum Init {
    /// Xavier-uniform weights `U(±√(6/(fan_in+fan_out)))`, zero biases (TensorFlow's default,
    /// as OpenAI baselines' HER).
    Xavier {},
    /// PyTorch's `nn.Linear` default: weights and biases `U(±1/√fan_in)` (Stable-Baselines3's
    /// DDPG).
    Torch {},
    /// Orthogonal weights times `hidden_gain` (hidden layers) or `output_gain` (the last
    /// layer), zero biases (Stable-Baselines3's PPO and A2C: √2, and 0.01 for the policy mean
    /// or 1 for the value).
    Orthogonal {
        /// Gain of the hidden layers.
        hidden_gain: f32,
        /// Gain of the output layer.
        output_gain: f32,
    },
}

impl Default for Init {
    fn default() -> Self {
        Init::Xavier {}
    }
}

/// A standard normal draw (Box–Muller; 1 − U keeps the logarithm finite).
pub fn standard_normal(rng: &mut impl Rng) -> f32 {
    let u1: f64 = 1.0 - rng.gen::<f64>();
    let u2: f64 = rng.gen();
    ((-2.0 * u1.ln()).sqrt() * (std::f64::consts::TAU * u2).cos()) as f32
}

impl Init {
    /// The weights (input-major, `fan_in × fan_out`) and biases of one layer; `last` marks
    /// the output layer.
    pub fn layer(
        self,
        fan_in: usize,
        fan_out: usize,
        last: bool,
        rng: &mut impl Rng,
    ) -> (Vec<f32>, Vec<f32>) {
        match self {
            Init::Xavier {} => {
                let a = (6.0 / (fan_in + fan_out) as f32).sqrt();
                let w = (0..fan_in * fan_out)
                    .map(|_| rng.gen_range(-a..=a))
                    .collect();
                (w, vec![0.0; fan_out])
            }
            Init::Torch {} => {
                let a = 1.0 / (fan_in.max(1) as f32).sqrt();
                let w = (0..fan_in * fan_out)
                    .map(|_| rng.gen_range(-a..=a))
                    .collect();
                let b = (0..fan_out).map(|_| rng.gen_range(-a..=a)).collect();
                (w, b)
            }
            Init::Orthogonal {
                hidden_gain,
                output_gain,
            } => {
                let gain = if last { output_gain } else { hidden_gain };
                (orthogonal(fan_in, fan_out, gain, rng), vec![0.0; fan_out])
            }
        }
    }
}

/// A `rows × cols` matrix (row-major) with orthonormal rows or columns, whichever are fewer,
/// times `gain`: the Q of a Gaussian matrix's QR decomposition, signs fixed by R's diagonal
/// so the distribution is uniform (as `torch.nn.init.orthogonal_`).
fn orthogonal(rows: usize, cols: usize, gain: f32, rng: &mut impl Rng) -> Vec<f32> {
    let (tall, short) = (rows.max(cols), rows.min(cols));
    let a = DMatrix::<f64>::from_fn(tall, short, |_, _| f64::from(standard_normal(rng)));
    let qr = a.qr();
    let (mut q, r) = (qr.q(), qr.r());
    for j in 0..short {
        if r[(j, j)] < 0.0 {
            q.column_mut(j).neg_mut();
        }
    }
    let q = if rows >= cols { q } else { q.transpose() };
    let mut out = Vec::with_capacity(rows * cols);
    for i in 0..rows {
        for j in 0..cols {
            out.push(gain * q[(i, j)] as f32);
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::SeedableRng;

    fn gram(w: &[f32], rows: usize, cols: usize, by_columns: bool) -> Vec<f64> {
        let n = if by_columns { cols } else { rows };
        let at = |i: usize, k: usize| {
            let (r, c) = if by_columns { (k, i) } else { (i, k) };
            f64::from(w[r * cols + c])
        };
        let len = if by_columns { rows } else { cols };
        let mut g = vec![0.0; n * n];
        for i in 0..n {
            for j in 0..n {
                g[i * n + j] = (0..len).map(|k| at(i, k) * at(j, k)).sum();
            }
        }
        g
    }

    #[test]
    fn orthogonal_layers_have_orthonormal_columns_or_rows_times_the_gain() {
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(1);
        for (fan_in, fan_out, last) in [(13, 64, false), (64, 4, true), (64, 64, false)] {
            let init = Init::Orthogonal {
                hidden_gain: 2f32.sqrt(),
                output_gain: 0.01,
            };
            let (w, b) = init.layer(fan_in, fan_out, last, &mut rng);
            assert!(b.iter().all(|&x| x == 0.0));
            let gain = if last { 0.01f64 } else { 2f64.sqrt() };
            // Input-major storage: the fewer of rows (inputs) and columns are orthonormal.
            let by_columns = fan_in >= fan_out;
            let n = fan_in.min(fan_out);
            let g = gram(&w, fan_in, fan_out, by_columns);
            for i in 0..n {
                for j in 0..n {
                    let want = if i == j { gain * gain } else { 0.0 };
                    assert!(
                        (g[i * n + j] - want).abs() < 1e-5,
                        "{fan_in}×{fan_out} ({i},{j})"
                    );
                }
            }
        }
    }

    #[test]
    fn a_key_beside_a_field_less_kind_is_an_error() {
        let ok: Init = serde_json::from_str(r#"{"kind": "torch"}"#).unwrap();
        assert_eq!(ok, Init::Torch {});
        let bad = serde_json::from_str::<Init>(r#"{"kind": "torch", "hidden_gain": 1.0}"#);
        assert!(bad.is_err());
    }

    #[test]
    fn torch_and_xavier_bounds() {
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(2);
        let (w, b) = Init::Torch {}.layer(25, 400, false, &mut rng);
        let a = 1.0 / 5.0;
        assert!(w.iter().chain(&b).all(|x| x.abs() <= a));
        assert!(w.iter().any(|x| x.abs() > 0.9 * a) && b.iter().any(|&x| x != 0.0));
        let (w, b) = Init::Xavier {}.layer(10, 6, true, &mut rng);
        let a = (6.0f32 / 16.0).sqrt();
        assert!(w.iter().all(|x| x.abs() <= a) && b.iter().all(|&x| x == 0.0));
    }
}
