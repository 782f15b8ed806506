//! Fake Slurm commands for this crate's tests: shell scripts in a directory of their own,
//! run instead of the real commands by the [`crate::commands::Command`]s of the thread that
//! made them (nothing global changes, so tests run side by side).

use std::path::{Path, PathBuf};

use crate::commands::FAKE_BIN;

/// A directory of fake commands, in use on this thread until dropped. A command without a
/// fake fails (`sh` finds no script).
pub(crate) struct FakeSlurm {
    dir: tempfile::TempDir,
}

impl FakeSlurm {
    pub(crate) fn new() -> Self {
        let dir = tempfile::tempdir().expect("a temporary directory");
        FAKE_BIN.with(|b| *b.borrow_mut() = Some(dir.path().to_path_buf()));
        Self { dir }
    }

    /// The directory, for the scripts' own files (`$F` in a script).
    pub(crate) fn dir(&self) -> &Path {
        self.dir.path()
    }

    /// `name` runs `body` (`sh`; `$F` is [`FakeSlurm::dir`]).
    pub(crate) fn script(&self, name: &str, body: &str) {
        let text = format!("F='{}'\n{body}\n", self.dir().display());
        std::fs::write(self.dir().join(name), text).expect("writing a fake command");
    }

    /// The file `name` in the directory, empty if absent.
    pub(crate) fn read(&self, name: &str) -> String {
        std::fs::read_to_string(self.dir().join(name)).unwrap_or_default()
    }

    /// Path of the file `name` in the directory.
    pub(crate) fn path(&self, name: &str) -> PathBuf {
        self.dir().join(name)
    }
}

impl Drop for FakeSlurm {
    fn drop(&mut self) {
        FAKE_BIN.with(|b| *b.borrow_mut() = None);
    }
}
