//! The program the array tasks run (`gadrl evaluate DIR --index I`).

use std::ffi::{OsStr, OsString};
use std::path::{Path, PathBuf};

use gadrl_core::ExecutorError;

/// What is said when no `gadrl` program is found.
const NOT_FOUND: &str =
    "the Slurm executor runs array tasks with the gadrl program; set GADRL_BIN or put gadrl on PATH";

/// The `gadrl` program array tasks run, given the program of this process (`current`): that
/// program when it is `gadrl`, else `$GADRL_BIN`, else `gadrl` on `PATH`. This process is
/// not `gadrl` when it is embedded (the Python package: the interpreter), and its program
/// would fail every task; none found is an error, before anything is submitted.
pub fn task_program(current: &Path) -> Result<PathBuf, ExecutorError> {
    choose(
        current,
        std::env::var_os("GADRL_BIN"),
        std::env::var_os("PATH"),
    )
}

fn is_executable(path: &Path) -> bool {
    use std::os::unix::fs::PermissionsExt;
    path.metadata()
        .is_ok_and(|m| m.is_file() && m.permissions().mode() & 0o111 != 0)
}

fn not_found(message: String) -> ExecutorError {
    ExecutorError::Command {
        command: "gadrl evaluate".into(),
        message,
    }
}

/// [`task_program`] with the environment's `GADRL_BIN` and `PATH` given.
fn choose(
    current: &Path,
    gadrl_bin: Option<OsString>,
    path: Option<OsString>,
) -> Result<PathBuf, ExecutorError> {
    if current.file_name() == Some(OsStr::new("gadrl")) {
        return Ok(current.to_path_buf());
    }
    // The tasks run elsewhere (another node, another directory): an absolute path.
    if let Some(bin) = gadrl_bin.filter(|b| !b.is_empty()) {
        let bin = PathBuf::from(bin);
        return match bin.canonicalize() {
            Ok(found) if is_executable(&found) => Ok(found),
            _ => Err(not_found(format!(
                "{NOT_FOUND} (GADRL_BIN is {}, which is not an executable file)",
                bin.display()
            ))),
        };
    }
    let on_path = path.as_deref().and_then(|paths| {
        std::env::split_paths(paths)
            .map(|dir| dir.join("gadrl"))
            .find(|p| is_executable(p))
    });
    match on_path.map(|p| p.canonicalize()) {
        Some(Ok(found)) => Ok(found),
        _ => Err(not_found(format!(
            "{NOT_FOUND} (this process is {}, not gadrl)",
            current.display()
        ))),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn executable(dir: &Path, name: &str) -> PathBuf {
        use std::os::unix::fs::PermissionsExt;
        std::fs::create_dir_all(dir).unwrap();
        let path = dir.join(name);
        std::fs::write(&path, "#!/bin/sh\n").unwrap();
        std::fs::set_permissions(&path, std::fs::Permissions::from_mode(0o755)).unwrap();
        path.canonicalize().unwrap()
    }

    /// Before, the executor ran `current_exe()` in every task: from Python, `python3
    /// evaluate DIR`, failing each one.
    #[test]
    fn tasks_run_gadrl_even_when_this_process_is_an_interpreter() {
        let dir = tempfile::tempdir().unwrap();
        let python = executable(&dir.path().join("py"), "python3");
        let on_path = executable(&dir.path().join("bin"), "gadrl");
        let pinned = executable(&dir.path().join("opt"), "gadrl-0.1");
        let path =
            || Some(std::env::join_paths([dir.path().join("py"), dir.path().join("bin")]).unwrap());
        // This process is gadrl: itself, whatever the environment says.
        let gadrl = Path::new("/opt/gadrl/bin/gadrl");
        assert_eq!(
            choose(gadrl, Some(pinned.clone().into()), path()).unwrap(),
            gadrl
        );
        // An interpreter: GADRL_BIN first, then PATH.
        assert_eq!(
            choose(&python, Some(pinned.clone().into()), path()).unwrap(),
            pinned
        );
        assert_eq!(choose(&python, None, path()).unwrap(), on_path);
        assert_eq!(
            choose(&python, Some(OsString::new()), path()).unwrap(),
            on_path
        );
        // Neither: refused, saying what to do.
        let e = choose(&python, None, Some(dir.path().join("py").into())).unwrap_err();
        assert!(e.to_string().contains(NOT_FOUND), "{e}");
        assert!(e.to_string().contains("python3"), "{e}");
        let e = choose(&python, Some(dir.path().join("nothing").into()), path()).unwrap_err();
        assert!(e.to_string().contains("GADRL_BIN is"), "{e}");
        // A file without its executable bit is not a program.
        let plain = dir.path().join("plain");
        std::fs::create_dir_all(&plain).unwrap();
        std::fs::write(plain.join("gadrl"), "").unwrap();
        assert!(choose(&python, None, Some(plain.into())).is_err());
    }
}
