//! The modelled tasks the GA examples tune, and how a chosen set is judged.

use gadrl_core::{Hyperparams, ObjectiveContext};
use gadrl_ga::{SyntheticEpochs, SyntheticEpochsConfig};

/// A model of "epochs to the target" and the tune's epoch cap on it.
pub struct Model {
    pub name: &'static str,
    pub config: SyntheticEpochsConfig,
    pub cap: u32,
}

/// `smooth` (the default synthetic model, cap 50: most candidates reach the target), `plateau`
/// (12 epochs at the optimum, 45 more per unit of squared distance, cap 30: few do), and the
/// plateau with a seed's jitter of ±6 and ±12 epochs.
pub fn models() -> Vec<Model> {
    let plateau = |noise| SyntheticEpochsConfig {
        base_epochs: 12.0,
        epochs_per_unit: 45.0,
        noise,
        ..SyntheticEpochsConfig::default()
    };
    vec![
        Model {
            name: "smooth",
            config: SyntheticEpochsConfig::default(),
            cap: 50,
        },
        Model {
            name: "plateau",
            config: plateau(1.0),
            cap: 30,
        },
        Model {
            name: "noisy plateau (±6)",
            config: plateau(6.0),
            cap: 30,
        },
        Model {
            name: "noisier plateau (±12)",
            config: plateau(12.0),
            cap: 30,
        },
    ]
}

/// A set's epochs on the noise-free model: the cap + 1 where it never reaches the target.
pub fn noise_free_epochs(model: &Model, context: &ObjectiveContext, hp: &Hyperparams) -> f64 {
    let exact = SyntheticEpochs::noise_free(&model.config, context);
    match exact.epochs_needed(hp, 0) {
        Ok(e) if e <= model.cap => f64::from(e),
        _ => f64::from(model.cap + 1),
    }
}
