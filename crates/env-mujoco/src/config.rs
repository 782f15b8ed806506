//! The config plugins of the MuJoCo tasks: every task takes a reward kind, the Python
//! interpreter and the bridge, builds its env for a seed (seeding the task's stream once; later
//! resets continue it, Gymnasium's semantics) and checks the bridge when validated.

/// Declares a task's config struct `$config` registered as `$name`: fields `reward`
/// (default `$reward`), `python`, `bridge` (default native), and any task-specific
/// `doc field: Type = default`;
/// `$new(reward, python, &config)` builds the env.
macro_rules! mujoco_task {
    ($config:ident, $name:literal, $reward:expr, $new:expr, $doc:literal
        $(, $fdoc:literal $field:ident : $fty:ty = $fdefault:expr)* $(,)?) => {
        #[doc = $doc]
        #[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
        #[serde(deny_unknown_fields, default)]
        pub struct $config {
            /// The reward kind.
            pub reward: gadrl_core::RewardKind,
            /// The Python interpreter whose packages to use (default `$GADRL_PYTHON`, else
            /// `python3`).
            pub python: Option<String>,
            /// Where the step runs: `native` (MuJoCo's C library from Rust, the default) or
            /// `python` (through the interpreter, the reference; cargo feature `python`).
            pub bridge: $crate::Bridge,
            $(
                #[doc = $fdoc]
                pub $field: $fty,
            )*
        }

        impl Default for $config {
            fn default() -> Self {
                Self {
                    reward: $reward,
                    python: None,
                    bridge: $crate::Bridge::default(),
                    $($field: $fdefault,)*
                }
            }
        }

        #[typetag::serde(name = $name)]
        impl gadrl_core::EnvConfig for $config {
            fn build(&self, seed: u64) -> Result<Box<dyn gadrl_core::Env>, gadrl_core::EnvError> {
                let python = $crate::python::interpreter(self.python.as_deref());
                let mut env: Box<dyn gadrl_core::Env> =
                    Box::new(($new)(self.reward, python.as_str(), self)?);
                env.reset(Some(seed))?;
                Ok(env)
            }

            fn validate(&self) -> Result<(), gadrl_core::ConfigError> {
                let python = $crate::python::interpreter(self.python.as_deref());
                $crate::config::check_bridge(self.bridge, &python, $name.starts_with("mujoco.fetch"))
            }
        }
    };
}

/// Checks that the bridge can run with the interpreter `python`. The Python bridge needs the
/// cargo feature `python` and the pinned packages in the embedded interpreter. The native
/// bridge needs the pinned packages (checked by running `python`, never embedding it),
/// MuJoCo's library (the pinned version) and, for Fetch (`fetch_models`), gymnasium-robotics'
/// models.
pub(crate) fn check_bridge(
    bridge: crate::Bridge,
    python: &str,
    fetch_models: bool,
) -> Result<(), gadrl_core::ConfigError> {
    let bad_python = |e: String| gadrl_core::ConfigError::new("python", e);
    match bridge {
        #[cfg(feature = "python")]
        crate::Bridge::Python => crate::python::ensure_ready(python).map_err(bad_python),
        #[cfg(not(feature = "python"))]
        crate::Bridge::Python => Err(crate::bridge::python_missing()),
        crate::Bridge::Native => {
            crate::python::check_packages(python).map_err(bad_python)?;
            let bad = |e: crate::native::NativeError| {
                gadrl_core::ConfigError::new("bridge", format!("native: {e}"))
            };
            crate::native::Library::get(python).map_err(bad)?;
            if fetch_models {
                crate::native::fetch_assets(python).map_err(bad)?;
            }
            Ok(())
        }
    }
}
