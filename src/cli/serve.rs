//! `gadrl serve DIR`: the live page of a study or tune directory.

use std::path::Path;

use super::CliError;
use crate::input::InputError;

/// Serves `dir` on `bind:port` until the process is stopped (Ctrl-C).
pub fn serve(dir: &Path, bind: &str, port: u16) -> Result<(), CliError> {
    let addr = if bind.contains(':') && !bind.starts_with('[') {
        format!("[{bind}]:{port}")
    } else {
        format!("{bind}:{port}")
    };
    let server = gadrl_serve::Server::bind(dir, &addr).map_err(|e| match e {
        gadrl_serve::ServeError::Bind { .. } => CliError::Run(anyhow::anyhow!(e)),
        other => CliError::Input(InputError(other.to_string())),
    })?;
    eprintln!(
        "serving {} at {} (read-only; Ctrl-C stops)",
        dir.display(),
        server.url()
    );
    server.run();
    Ok(())
}
