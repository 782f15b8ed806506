//! What this crate's optimizers do alike, once: the RNG each seeds from the tune's seed and
//! its own name, the budget each checks, and its state written to and read from the JSON
//! `state.json` holds (a state that does not read back is [`OptimizerError::State`]).

use gadrl_core::{ConfigError, Encoding, Genome, Hyperparams, OptimizerError, SearchSpace};
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use serde::de::DeserializeOwned;
use serde::Serialize;

/// The RNG of the optimizer `name` (`"ga"`, `"tpe"`…) in a tune seeded `seed`: its own
/// stream ([`gadrl_core::seeds::derive_seed`]), so two optimizers of one seed draw apart.
pub(crate) fn seeded_rng(seed: u64, name: &str) -> ChaCha8Rng {
    ChaCha8Rng::seed_from_u64(gadrl_core::seeds::derive_seed(seed, name, 0))
}

/// Checks a budget of `evaluations` candidates: `1..=`[`crate::MAX_EVALUATIONS`].
pub(crate) fn check_evaluations(evaluations: usize) -> Result<(), ConfigError> {
    ConfigError::count("evaluations", evaluations as u64, crate::MAX_EVALUATIONS)
}

/// An optimizer's state as JSON, for [`gadrl_core::Optimizer::save_state`].
pub(crate) fn save_state<S: Serialize>(state: &S) -> Result<serde_json::Value, OptimizerError> {
    serde_json::to_value(state).map_err(|e| OptimizerError::State(e.to_string()))
}

/// An optimizer's state read back from [`save_state`]'s JSON, for
/// [`gadrl_core::Optimizer::load_state`] (which then checks it fits the optimizer).
pub(crate) fn load_state<S: DeserializeOwned>(
    state: serde_json::Value,
) -> Result<S, OptimizerError> {
    serde_json::from_value(state).map_err(|e| OptimizerError::State(e.to_string()))
}

/// The context's initial sets ([`gadrl_core::OptimizerContext::initial`]) as genomes of
/// `encoding`, at most `budget` of them (more is a config error naming `initial` and `what`
/// the budget is).
pub(crate) fn initial_genomes(
    encoding: &dyn Encoding,
    initial: &[Hyperparams],
    budget: usize,
    what: &str,
) -> Result<Vec<Genome>, OptimizerError> {
    check_initial(initial.len(), budget, what)?;
    Ok(initial
        .iter()
        .map(|hp| encoding.encode(hp))
        .collect::<Result<_, _>>()?)
}

/// The context's initial sets as unit-cube points of `space` ([`crate::unit_cube`]), at
/// most `budget` of them.
pub(crate) fn initial_points(
    space: &SearchSpace,
    initial: &[Hyperparams],
    budget: usize,
    what: &str,
) -> Result<Vec<Vec<f64>>, OptimizerError> {
    check_initial(initial.len(), budget, what)?;
    initial
        .iter()
        .map(|hp| crate::unit_cube::encode_unit(space, hp))
        .collect()
}

fn check_initial(n: usize, budget: usize, what: &str) -> Result<(), OptimizerError> {
    if n > budget {
        return Err(ConfigError::new(
            "initial",
            format!("{n} initial sets do not fit in {what} of {budget}"),
        )
        .into());
    }
    Ok(())
}
