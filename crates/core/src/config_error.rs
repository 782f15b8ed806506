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

    /// Checks that `value` lies in `[low, high]` (so it is finite too).
    pub fn within(path: &str, value: f64, low: f64, high: f64) -> Result<(), ConfigError> {
        if (low..=high).contains(&value) {
            Ok(())
        } else {
            Err(ConfigError::new(
                path,
                format!("must be in [{low}, {high}], got {value}"),
            ))
        }
    }

    /// Checks that `value` is finite and > 0.
    pub fn positive(path: &str, value: f64) -> Result<(), ConfigError> {
        if value > 0.0 && value.is_finite() {
            Ok(())
        } else {
            Err(ConfigError::new(
                path,
                format!("must be > 0 and finite, got {value}"),
            ))
        }
    }

    /// Checks that `value` is finite and ≥ 0.
    pub fn non_negative(path: &str, value: f64) -> Result<(), ConfigError> {
        if value >= 0.0 && value.is_finite() {
            Ok(())
        } else {
            Err(ConfigError::new(
                path,
                format!("must be ≥ 0 and finite, got {value}"),
            ))
        }
    }

    /// Checks hidden-layer widths: `1..=max_layers` layers of `1..=max_width` units.
    pub fn layers(
        path: &str,
        hidden: &[usize],
        max_layers: usize,
        max_width: usize,
    ) -> Result<(), ConfigError> {
        if hidden.is_empty() || hidden.contains(&0) {
            return Err(ConfigError::new(
                path,
                "needs at least one layer, each at least 1 wide",
            ));
        }
        if hidden.len() > max_layers || hidden.iter().any(|&w| w > max_width) {
            return Err(ConfigError::new(
                path,
                format!("at most {max_layers} layers of at most {max_width} units"),
            ));
        }
        Ok(())
    }

    /// The same error with `prefix.` put in front of its path (for nested configs).
    pub fn under(mut self, prefix: &str) -> Self {
        self.path = if self.path.is_empty() {
            prefix.to_string()
        } else if self.path.starts_with('[') {
            // An index joins its list without a dot: `space[0].low`.
            format!("{prefix}{}", self.path)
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
