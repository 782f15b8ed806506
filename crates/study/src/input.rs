//! Reading config files into typed configs with errors that name the key path.

use std::io::Read;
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

/// The fix for a message about an unknown plugin type that this build lacks: `mujoco.*`
/// tasks are the optional MuJoCo backend. The message lists the types the program links
/// after the unknown one (`expected one of …`); where none of them is a `mujoco.` task, the
/// backend is not in this build (where some are, the name is a typo and the list says so).
pub fn missing_feature_hint(message: &str) -> &'static str {
    const UNKNOWN: &str = "unknown variant `mujoco.";
    let backend_missing = message.find(UNKNOWN).is_some_and(|at| {
        let rest = &message[at + UNKNOWN.len()..];
        !rest.contains("`mujoco.")
    });
    if backend_missing {
        "; the mujoco.* tasks are the MuJoCo backend, not in this build: build with \
         `--features mujoco` (e.g. `cargo run --release --features mujoco -- ...`) after \
         `python3 -m pip install -r python/requirements-mujoco.txt`"
    } else {
        ""
    }
}

/// Parses TOML `text` (from `origin`) into `T`; unknown keys, wrong types and unknown plugin
/// types are errors naming the key path.
pub fn parse_toml<T: DeserializeOwned>(text: &str, origin: &str) -> Result<T, InputError> {
    let de = toml::Deserializer::new(text);
    serde_path_to_error::deserialize(de).map_err(|e| {
        let mut path = e.path().to_string();
        let inner = e.into_inner();
        // An error of the TOML syntax itself (a number out of range) comes before serde knows
        // the key: it is read off the text before the error.
        if path == "." || path.is_empty() {
            if let Some(key) = inner.span().and_then(|s| key_at(text, s.start)) {
                path = key;
            }
        }
        let message = inner.message().trim().to_string();
        let message = format!("{message}{}", missing_feature_hint(&message));
        let location = inner
            .span()
            .map(|s| {
                let start = s.start.min(text.len());
                let before = &text[..start];
                let line = before.matches('\n').count() + 1;
                let column = before.rsplit('\n').next().map_or(0, |l| l.chars().count()) + 1;
                // The text at fault (its span, or at least the token it starts), when it is
                // short enough to read in a message.
                let span = text.get(start..s.end.min(text.len())).unwrap_or_default();
                let token: &str = text[start..]
                    .split(|c: char| c.is_whitespace() || ",]}".contains(c))
                    .next()
                    .unwrap_or_default();
                let at = if token.len() > span.len() {
                    token
                } else {
                    span
                };
                if at.is_empty() || at.len() > 60 || at.contains('\n') {
                    format!(" (line {line}, column {column})")
                } else {
                    format!(" (line {line}, column {column}, at `{at}`)")
                }
            })
            .unwrap_or_default();
        let message = if message.contains("invalid floating-point number") {
            format!("{message}: a number must be a 64-bit float (magnitude at most 1.8e308)")
        } else {
            message
        };
        if path == "." || path.is_empty() {
            InputError(format!("{origin}{location}: {message}"))
        } else {
            InputError(format!("{origin}{location}: `{path}`: {message}"))
        }
    })
}

/// The dotted key whose value starts at byte `start` of TOML `text`: the last table header
/// before it, the keys of the inline tables it sits in, and its own key (`None` where the
/// text there is no `key = value`).
fn key_at(text: &str, start: usize) -> Option<String> {
    let before = text.get(..start)?;
    let line = before.rsplit('\n').next()?;
    let mut keys: Vec<String> = before
        .lines()
        .rev()
        .skip(1)
        .map(str::trim)
        .find(|l| l.starts_with('['))
        .map(|header| {
            header
                .trim_matches(|c| c == '[' || c == ']')
                .trim()
                .to_string()
        })
        .into_iter()
        .filter(|h| !h.is_empty())
        .collect();
    for part in line.split('{') {
        let last = part.rsplit(',').next()?;
        let (key, _) = last.rsplit_once('=')?;
        let key = key.trim().trim_matches('"');
        if key.is_empty() || key.contains(char::is_whitespace) {
            return None;
        }
        keys.push(key.to_string());
    }
    Some(keys.join("."))
}

/// The largest config file read (a config is kilobytes; this only stops `/dev/zero`-like
/// input from filling memory).
pub const MAX_CONFIG_BYTES: u64 = 16 * 1024 * 1024;

/// Reads and parses a TOML file: a regular file of at most [`MAX_CONFIG_BYTES`].
pub fn read_toml<T: DeserializeOwned>(path: &Path) -> Result<T, InputError> {
    let cannot = |why: String| InputError(format!("cannot read {}: {why}", path.display()));
    let meta = std::fs::metadata(path).map_err(|e| cannot(e.to_string()))?;
    if !meta.is_file() {
        return Err(cannot("not a regular file".into()));
    }
    if meta.len() > MAX_CONFIG_BYTES {
        return Err(cannot(format!(
            "{} bytes, more than a config may hold ({MAX_CONFIG_BYTES})",
            meta.len()
        )));
    }
    let mut text = String::new();
    // Bounded even if the file grows after the check.
    std::fs::File::open(path)
        .map_err(|e| cannot(e.to_string()))?
        .take(MAX_CONFIG_BYTES + 1)
        .read_to_string(&mut text)
        .map_err(|e| cannot(e.to_string()))?;
    if text.len() as u64 > MAX_CONFIG_BYTES {
        return Err(cannot(format!(
            "more than a config may hold ({MAX_CONFIG_BYTES} bytes)"
        )));
    }
    parse_toml(&text, &path.display().to_string())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_device_or_a_directory_is_refused_as_a_config_without_reading_it() {
        for path in ["/dev/zero", "/tmp"] {
            let p = Path::new(path);
            if !p.exists() {
                continue;
            }
            let e = read_toml::<toml::Value>(p).unwrap_err().to_string();
            assert!(e.contains("not a regular file"), "{path}: {e}");
        }
        let dir = tempfile::tempdir().unwrap();
        let big = dir.path().join("big.toml");
        let f = std::fs::File::create(&big).unwrap();
        f.set_len(MAX_CONFIG_BYTES + 1).unwrap();
        let e = read_toml::<toml::Value>(&big).unwrap_err().to_string();
        assert!(e.contains("more than a config may hold"), "{e}");
    }

    #[test]
    fn an_unknown_mujoco_task_names_the_feature_only_where_it_is_missing() {
        // A build without the backend lists no `mujoco.` type among those it knows.
        let message = "unknown variant `mujoco.fetch_push`, expected one of `point_reach`";
        let hint = missing_feature_hint(message);
        assert!(hint.contains("--features mujoco"), "{hint}");
        // A build with it does: the name is a typo, and the list says so.
        let typo = "unknown variant `mujoco.fetch_psh`, expected one of `mujoco.fetch_push`";
        assert_eq!(missing_feature_hint(typo), "");
        assert_eq!(missing_feature_hint("unknown variant `nope`"), "");
    }

    /// Finding: a number out of f64's range named its line but not its key.
    #[test]
    fn a_number_out_of_range_names_its_key() {
        let text = "[tune]\nname = \"x\"\n\n[objective]\ntype = \"t\"\nbase_epochs = 1e309\n";
        let e = parse_toml::<toml::Value>(text, "t.toml")
            .unwrap_err()
            .to_string();
        assert!(
            e.contains("`objective.base_epochs`") && e.contains("line 6") && e.contains("1.8e308"),
            "{e}"
        );
        let inline = "[[method]]\nagent = { type = \"ddpg_her\", polyak = 1e309 }\n";
        let e = parse_toml::<toml::Value>(inline, "t.toml")
            .unwrap_err()
            .to_string();
        assert!(e.contains("`method.agent.polyak`"), "{e}");
    }
}
