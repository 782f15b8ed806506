//! What the native door and Aubo simulations of this repository's MJCF models share: the
//! substeps of an env step, MuJoCo's errors as env errors, and objects looked up by name.

use gadrl_core::EnvError;

use super::NativeError;

/// Physics steps per env step (both models).
pub(super) const SUBSTEPS: usize = 20;

/// A MuJoCo failure as a backend error.
pub(super) fn backend(e: NativeError) -> EnvError {
    EnvError::Backend(e.to_string())
}

/// The index `found` of the `what` named `name`, or the error that the model has none.
pub(super) fn named(found: Option<usize>, what: &str, name: &str) -> Result<usize, EnvError> {
    found.ok_or_else(|| EnvError::Backend(format!("the model has no {what} `{name}`")))
}
