//! The config plugins of the rapier tasks: every task takes a reward kind (and any option of
//! its own) and builds its env for a seed, reset once (later resets continue the task's
//! stream, Gymnasium's semantics).

/// Declares a task's config struct `$config` registered as `$name`: field `reward` (default
/// `$reward`) and any task-specific `doc field: Type = default`; `$new(&config, seed)`
/// builds the env.
macro_rules! rapier_task {
    ($config:ident, $name:literal, $reward:expr, $new:expr, $doc:literal
        $(, $fdoc:literal $field:ident : $fty:ty = $fdefault:expr)* $(,)?) => {
        #[doc = $doc]
        #[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
        #[serde(deny_unknown_fields, default)]
        pub struct $config {
            /// The reward kind.
            pub reward: gadrl_core::RewardKind,
            $(
                #[doc = $fdoc]
                pub $field: $fty,
            )*
        }

        impl Default for $config {
            fn default() -> Self {
                Self {
                    reward: $reward,
                    $($field: $fdefault,)*
                }
            }
        }

        #[typetag::serde(name = $name)]
        impl gadrl_core::EnvConfig for $config {
            fn build(&self, seed: u64) -> Result<Box<dyn gadrl_core::Env>, gadrl_core::EnvError> {
                let mut env = ($new)(self, seed).map_err(|e: gadrl_core::EnvError| e)?;
                gadrl_core::Env::reset(&mut env, Some(seed))?;
                Ok(Box::new(env))
            }
        }
    };
}
