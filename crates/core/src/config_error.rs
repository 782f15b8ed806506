use std::fmt;

/// A configuration value that parsed but breaks a rule: names the key path and the rule.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub struct ConfigError {
    /// Dotted key path of the offending value, e.g. `tune.optimizer.population`.
    pub path: String,
    /// What was expected.
    pub message: String,
}

impl ConfigError {
    /// An error at `path` saying `message`.
    pub fn new(path: impl Into<String>, message: impl Into<String>) -> Self {
        Self {
            path: path.into(),
            message: message.into(),
        }
    }

    /// Checks a count against its bounds, `1..=max`: sizes are checked before anything is
    /// allocated from them (a `population = 2^40` is an error, not an allocation abort).
    pub fn count(path: &str, value: u64, max: u64) -> Result<(), ConfigError> {
        if value == 0 {
            Err(ConfigError::new(path, "must be at least 1"))
        } else if value > max {
            Err(ConfigError::new(
                path,
                format!("must be at most {max}, got {value}"),
            ))
        } else {
            Ok(())
        }
    }

    /// The same error with `prefix.` put in front of its path (for nested configs).
    pub fn under(mut self, prefix: &str) -> Self {
        self.path = if self.path.is_empty() {
            prefix.to_string()
        } else {
            format!("{prefix}.{}", self.path)
        };
        self
    }
}

impl fmt::Display for ConfigError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "`{}`: {}", self.path, self.message)
    }
}
