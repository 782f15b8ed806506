//! Where a MuJoCo task's step runs: the config field `bridge`, and the error for a bridge this
//! build lacks.

/// Where a MuJoCo task's step runs.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Bridge {
    /// MuJoCo's C library stepped from Rust (the default): no interpreter in the step.
    #[default]
    Native,
    /// The Gymnasium-Robotics env (for Fetch) or this crate's simulator module (door, Aubo)
    /// in the embedded Python: the reference. Needs this crate's cargo feature `python`.
    Python,
}

impl Bridge {
    /// Whether this build can run the bridge: the Python one needs the cargo feature
    /// `python` (on by default).
    pub fn is_available(self) -> bool {
        match self {
            Bridge::Native => true,
            Bridge::Python => cfg!(feature = "python"),
        }
    }
}

/// The config error (at `bridge`) for `bridge = "python"` in a build without the cargo feature
/// `python`: it names the feature.
#[cfg(not(feature = "python"))]
pub(crate) fn python_missing() -> gadrl_core::ConfigError {
    gadrl_core::ConfigError::new(
        "bridge",
        "the Python bridge needs gadrl-env-mujoco's cargo feature `python` (on by default), \
         which this build was compiled without: build with the feature, or use \
         `bridge = \"native\"`",
    )
}
