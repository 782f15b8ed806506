//! Reading config files into typed configs with errors that name the key path.

use std::path::Path;

use serde::de::DeserializeOwned;

/// Bad input: the CLI prints it and exits with status 2, before anything is written.
#[derive(Debug, thiserror::Error)]
#[error("{0}")]
pub struct InputError(pub String);

impl From<gadrl_core::ConfigError> for InputError {
    fn from(e: gadrl_core::ConfigError) -> Self {
        InputError(format!("invalid config: {e}"))
    }
}

/// Parses TOML `text` (from `origin`) into `T`; unknown keys, wrong types and unknown plugin
/// types are errors naming the key path.
pub fn parse_toml<T: DeserializeOwned>(text: &str, origin: &str) -> Result<T, InputError> {
    let de = toml::Deserializer::new(text);
    serde_path_to_error::deserialize(de).map_err(|e| {
        let path = e.path().to_string();
        let inner = e.into_inner();
        let message = inner.message().trim().to_string();
        let location = inner
            .span()
            .map(|s| {
                let line = text[..s.start.min(text.len())].matches('\n').count() + 1;
                format!(" (line {line})")
            })
            .unwrap_or_default();
        if path == "." || path.is_empty() {
            InputError(format!("{origin}{location}: {message}"))
        } else {
            InputError(format!("{origin}{location}: `{path}`: {message}"))
        }
    })
}

/// Reads and parses a TOML file.
pub fn read_toml<T: DeserializeOwned>(path: &Path) -> Result<T, InputError> {
    let text = std::fs::read_to_string(path)
        .map_err(|e| InputError(format!("cannot read {}: {e}", path.display())))?;
    parse_toml(&text, &path.display().to_string())
}
