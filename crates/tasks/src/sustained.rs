//! Sustained commands: action sequences that hold or slowly vary a displacement for many
//! steps — what a learning agent does and uniform random actions (which average to no motion)
//! never do. A backend that imitates another's arm is measured on these as well as on random
//! and expert actions: they carry the gripper along the table, past its edge and to the arm's
//! reach.
//!
//! A sequence is a pure function of its seed; the seed also picks its shape ([`Shape`]), so
//! any range of seeds covers every shape.

use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

/// How a sustained sequence moves.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Shape {
    /// One displacement held for the whole run.
    Hold,
    /// A straight ramp from one displacement to another.
    Ramp,
    /// Each axis a slow sine (periods of 20 to 60 steps).
    Sine,
    /// Pressed down on the table while moved across it (and past its edge).
    PressAndSlide,
    /// Raised to the arm's reach, then moved sideways and out.
    Raise,
    /// Holds of 8 to 20 steps each, one after another.
    Segments,
}

impl Shape {
    /// Every shape, in the order seeds pick them (`seed % 6`).
    pub const ALL: [Shape; 6] = [
        Shape::Hold,
        Shape::Ramp,
        Shape::Sine,
        Shape::PressAndSlide,
        Shape::Raise,
        Shape::Segments,
    ];

    /// The shape a seed's sequence has.
    pub fn of_seed(seed: u64) -> Shape {
        Self::ALL[(seed % Self::ALL.len() as u64) as usize]
    }
}

/// Mixed into the seed (the bytes of "sustain").
const SALT: u64 = 0x0073_7573_7461_696e;

/// A signed magnitude in `lo..=hi` (either sign).
fn signed(rng: &mut ChaCha8Rng, lo: f32, hi: f32) -> f32 {
    let m = rng.gen_range(lo..=hi);
    if rng.gen_bool(0.5) {
        m
    } else {
        -m
    }
}

/// A displacement command: each of the three axes in −1..1, the largest at least 0.4.
fn displacement(rng: &mut ChaCha8Rng) -> [f32; 3] {
    let mut a: [f32; 3] = std::array::from_fn(|_| rng.gen_range(-1.0f32..=1.0));
    let largest = a.iter().fold(0.0f32, |m, x| m.max(x.abs()));
    if largest < 0.4 {
        let k = rng.gen_range(0..3);
        a[k] = signed(rng, 0.4, 1.0);
    }
    a
}

/// `steps` actions of `dim` components (the first three a displacement, a fourth the
/// fingers' command, held per segment) for `seed`, in −1..1.
pub fn actions(seed: u64, steps: usize, dim: usize) -> Vec<Vec<f32>> {
    // Salted, so a sustained run's stream is not the random-action run's of the same seed.
    let mut rng = ChaCha8Rng::seed_from_u64(seed ^ SALT);
    let shape = Shape::of_seed(seed);
    let mut finger = rng.gen_range(-1.0f32..=1.0);
    let moves: Vec<[f32; 3]> = match shape {
        Shape::Hold => vec![displacement(&mut rng); steps],
        Shape::Ramp => {
            let (a, b) = (displacement(&mut rng), displacement(&mut rng));
            let n = steps.max(2) - 1;
            (0..steps)
                .map(|t| {
                    let s = t as f32 / n as f32;
                    std::array::from_fn(|k| a[k] + s * (b[k] - a[k]))
                })
                .collect()
        }
        Shape::Sine => {
            let amp = displacement(&mut rng);
            let period: [f32; 3] = std::array::from_fn(|_| rng.gen_range(20.0f32..=60.0));
            let phase: [f32; 3] =
                std::array::from_fn(|_| rng.gen_range(0.0..std::f32::consts::TAU));
            (0..steps)
                .map(|t| {
                    std::array::from_fn(|k| {
                        amp[k] * (std::f32::consts::TAU * t as f32 / period[k] + phase[k]).sin()
                    })
                })
                .collect()
        }
        Shape::PressAndSlide => {
            let a = [
                signed(&mut rng, 0.3, 1.0),
                signed(&mut rng, 0.3, 1.0),
                -rng.gen_range(0.5f32..=1.0),
            ];
            vec![a; steps]
        }
        Shape::Raise => {
            let up = [
                signed(&mut rng, 0.0, 0.3),
                signed(&mut rng, 0.0, 0.3),
                rng.gen_range(0.6f32..=1.0),
            ];
            let out = [signed(&mut rng, 0.5, 1.0), signed(&mut rng, 0.5, 1.0), 0.3];
            let switch = steps / 2;
            (0..steps)
                .map(|t| if t < switch { up } else { out })
                .collect()
        }
        Shape::Segments => {
            let mut out = Vec::with_capacity(steps);
            while out.len() < steps {
                let len = rng.gen_range(8..=20usize).min(steps - out.len());
                out.extend(std::iter::repeat_n(displacement(&mut rng), len));
            }
            out
        }
    };
    moves
        .into_iter()
        .enumerate()
        .map(|(t, m)| {
            if t % 10 == 0 && t > 0 && shape == Shape::Segments {
                finger = rng.gen_range(-1.0f32..=1.0);
            }
            (0..dim)
                .map(|k| match k {
                    0..=2 => m[k].clamp(-1.0, 1.0),
                    3 => finger,
                    _ => 0.0,
                })
                .collect()
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_sequence_is_its_seeds_and_stays_in_bounds() {
        for seed in 0..60 {
            let a = actions(seed, 50, 4);
            assert_eq!(a, actions(seed, 50, 4));
            assert_eq!(a.len(), 50);
            assert!(a.iter().flatten().all(|x| (-1.0..=1.0).contains(x)));
            assert_ne!(a, actions(seed + 6, 50, 4), "seed {seed}");
        }
    }

    #[test]
    fn each_shape_sustains_a_motion() {
        for seed in 0..60u64 {
            let a = actions(seed, 50, 4);
            let shape = Shape::of_seed(seed);
            // The mean displacement over the first 8 steps is far from zero (uniform random
            // actions average to nothing); a sine may start at a crossing, so it is left out.
            let mean: f32 = (0..3)
                .map(|k| (a[..8].iter().map(|s| s[k]).sum::<f32>() / 8.0).abs())
                .fold(0.0, f32::max);
            assert!(
                shape == Shape::Sine || mean >= 0.3,
                "seed {seed} ({shape:?}): {mean}"
            );
            match shape {
                Shape::Hold => assert!(a.iter().all(|s| s == &a[0])),
                Shape::PressAndSlide => {
                    assert!(
                        a.iter().all(|s| s == &a[0]) && a[0][2] <= -0.5,
                        "{:?}",
                        a[0]
                    )
                }
                Shape::Raise => assert!(a[0][2] >= 0.6 && a[49][2] == 0.3, "{:?}", a[0]),
                _ => {}
            }
        }
    }
}
