//! What a tune searches: an ordered list of parameters. The order is the chromosome layout.

use serde::{Deserialize, Serialize};

use crate::{ConfigError, Hyperparams};

/// How a parameter's range is spread.
#[derive(
    Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize, schemars::JsonSchema,
)]
#[serde(rename_all = "snake_case")]
pub enum Scale {
    /// Evenly in the value.
    #[default]
    Linear,
    /// Evenly in the logarithm (learning rates).
    Log,
}

fn default_bits() -> u32 {
    11
}

/// One searched parameter.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct ParamSpec {
    /// Dotted key path into the agent config, e.g. `gamma` or `her.k`.
    pub key: String,
    /// Lowest value.
    pub low: f64,
    /// Highest value.
    pub high: f64,
    /// Bits of this parameter in a binary genome (default 11, as the paper).
    #[serde(default = "default_bits")]
    pub bits: u32,
    /// Decoded values are rounded to a multiple of this (from `low`); none = no rounding.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub resolution: Option<f64>,
    /// Linear or log spacing.
    #[serde(default)]
    pub scale: Scale,
}

impl ParamSpec {
    /// A linear parameter of `bits` bits with an optional resolution.
    pub fn linear(key: &str, low: f64, high: f64, bits: u32, resolution: Option<f64>) -> Self {
        Self {
            key: key.into(),
            low,
            high,
            bits,
            resolution,
            scale: Scale::Linear,
        }
    }

    /// A log-scaled parameter of `bits` bits.
    pub fn log(key: &str, low: f64, high: f64, bits: u32) -> Self {
        Self {
            key: key.into(),
            low,
            high,
            bits,
            resolution: None,
            scale: Scale::Log,
        }
    }

    /// Checks bounds, bits and resolution.
    pub fn validate(&self) -> Result<(), ConfigError> {
        if self.key.trim().is_empty() {
            return Err(ConfigError::new("key", "must not be empty"));
        }
        if !self.low.is_finite() || !self.high.is_finite() || self.low >= self.high {
            // The bound at fault: a NaN or infinite `low` is `low`'s error.
            let at = if self.low.is_finite() { "high" } else { "low" };
            return Err(ConfigError::new(
                at,
                format!(
                    "`{}` needs finite low < high, got [{}, {}]",
                    self.key, self.low, self.high
                ),
            ));
        }
        if self.scale == Scale::Log && self.low <= 0.0 {
            return Err(ConfigError::new(
                "low",
                format!("`{}` is log-scaled and needs low > 0", self.key),
            ));
        }
        if !(1..=32).contains(&self.bits) {
            return Err(ConfigError::new(
                "bits",
                format!("`{}` needs 1 to 32 bits, got {}", self.key, self.bits),
            ));
        }
        if let Some(r) = self.resolution {
            if !(r > 0.0 && r.is_finite()) {
                return Err(ConfigError::new(
                    "resolution",
                    format!("`{}` needs a resolution > 0, got {r}", self.key),
                ));
            }
        }
        Ok(())
    }

    /// Clamps `value` into [low, high] and rounds it to the resolution.
    pub fn snap(&self, value: f64) -> f64 {
        let v = match self.resolution {
            Some(r) => self.low + ((value - self.low) / r).round() * r,
            None => value,
        };
        // Rounding to a decimal resolution leaves float noise (0.30000000000000004); keep
        // values as a person would write them.
        let v = match self.resolution {
            Some(r) => round_to_decimals(v, decimals_of(r)),
            None => v,
        };
        v.clamp(self.low, self.high)
    }
}

fn decimals_of(resolution: f64) -> i32 {
    (-resolution.log10().floor()).max(0.0) as i32 + 1
}

fn round_to_decimals(v: f64, decimals: i32) -> f64 {
    let f = 10f64.powi(decimals.min(15));
    (v * f).round() / f
}

/// Ordered parameters plus values held fixed during the search.
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SearchSpace {
    /// The searched parameters, in chromosome order.
    pub params: Vec<ParamSpec>,
    /// Values every candidate gets (e.g. `paper4`'s fixed learning rates).
    #[serde(default, skip_serializing_if = "Hyperparams::is_empty")]
    pub fixed: Hyperparams,
}

impl SearchSpace {
    /// A space of `params` with nothing fixed.
    pub fn new(params: Vec<ParamSpec>) -> Self {
        Self {
            params,
            fixed: Hyperparams::new(),
        }
    }

    /// Checks every parameter and that keys are unique.
    pub fn validate(&self) -> Result<(), ConfigError> {
        if self.params.is_empty() {
            return Err(ConfigError::new("", "the search space has no parameters"));
        }
        for (i, p) in self.params.iter().enumerate() {
            p.validate().map_err(|e| e.under(&format!("[{i}]")))?;
            if self.params[..i].iter().any(|q| q.key == p.key) {
                return Err(ConfigError::new(
                    format!("[{i}].key"),
                    format!("`{}` appears twice", p.key),
                ));
            }
        }
        Ok(())
    }

    /// Total genome length in bits.
    pub fn total_bits(&self) -> usize {
        self.params.iter().map(|p| p.bits as usize).sum()
    }

    /// The parameter keys in order.
    pub fn keys(&self) -> Vec<&str> {
        self.params.iter().map(|p| p.key.as_str()).collect()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn snap_rounds_to_resolution_and_clamps() {
        let p = ParamSpec::linear("gamma", 0.0, 0.999, 11, Some(0.001));
        assert_eq!(p.snap(0.12345), 0.123);
        assert_eq!(p.snap(1.7), 0.999);
        assert_eq!(p.snap(-0.2), 0.0);
    }

    #[test]
    fn bad_params_name_their_rule() {
        let mut p = ParamSpec::linear("gamma", 1.0, 0.5, 11, None);
        assert_eq!(p.validate().unwrap_err().path, "high");
        p = ParamSpec::log("lr", 0.0, 1.0, 11);
        assert_eq!(p.validate().unwrap_err().path, "low");
        for low in [f64::NAN, f64::NEG_INFINITY] {
            let q = ParamSpec::linear("gamma", low, 0.99, 4, None);
            assert_eq!(q.validate().unwrap_err().path, "low", "{low}");
        }
        let q = ParamSpec::linear("gamma", 0.9, f64::NAN, 4, None);
        assert_eq!(q.validate().unwrap_err().path, "high");
        p = ParamSpec::linear("x", 0.0, 1.0, 0, None);
        assert_eq!(p.validate().unwrap_err().path, "bits");
        let s = SearchSpace::new(vec![
            ParamSpec::linear("x", 0.0, 1.0, 4, None),
            ParamSpec::linear("x", 0.0, 1.0, 4, None),
        ]);
        assert_eq!(s.validate().unwrap_err().path, "[1].key");
    }
}
