//! The config plugins of the MuJoCo tasks: every task takes a reward kind and the Python
//! interpreter, builds its env for a seed (seeding the task's stream once; later resets
//! continue it, Gymnasium's semantics) and checks the bridge when validated.

/// What a task needs beyond the Python packages before anything runs: the native library
/// for a task on the native bridge (checked once, before any file is written).
pub(crate) trait BridgeCheck {
    /// Checks that the task's bridge can run; the error names `bridge`.
    fn check_bridge(&self, _python: &str) -> Result<(), gadrl_core::ConfigError> {
        Ok(())
    }
}

/// Declares a task's config struct `$config` registered as `$name`: fields `reward`
/// (default `$reward`), `python`, and any task-specific `doc field: Type = default`;
/// `$new(reward, python, &config)` builds the env (boxed).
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
                    $($field: $fdefault,)*
                }
            }
        }

        #[typetag::serde(name = $name)]
        impl gadrl_core::EnvConfig for $config {
            fn build(&self, seed: u64) -> Result<Box<dyn gadrl_core::Env>, gadrl_core::EnvError> {
                let python = $crate::python::interpreter(self.python.as_deref());
                let mut env: Box<dyn gadrl_core::Env> = ($new)(self.reward, python.as_str(), self)?;
                env.reset(Some(seed))?;
                Ok(env)
            }

            fn validate(&self) -> Result<(), gadrl_core::ConfigError> {
                let python = $crate::python::interpreter(self.python.as_deref());
                $crate::python::ensure_ready(&python)
                    .map_err(|e| gadrl_core::ConfigError::new("python", e))?;
                $crate::config::BridgeCheck::check_bridge(self, &python)
            }
        }
    };
}
