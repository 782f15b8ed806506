//! Records the git commit the binary is built from (`GADRL_GIT_COMMIT`, empty outside a git
//! checkout) and whether tracked files differed from it (`GADRL_GIT_DIRTY`), so a study's
//! `sessions.jsonl` can say which code produced it (`provenance::Build`). The checkout is
//! the workspace's, two folders up.

use std::path::Path;
use std::process::Command;

fn git(args: &[&str]) -> Option<String> {
    let out = Command::new("git").args(args).output().ok()?;
    out.status
        .success()
        .then(|| String::from_utf8_lossy(&out.stdout).trim().to_string())
}

fn main() {
    let commit = git(&["rev-parse", "HEAD"]).unwrap_or_default();
    let dirty = git(&["status", "--porcelain", "--untracked-files=no"])
        .map(|s| !s.is_empty())
        .unwrap_or(false);
    println!("cargo:rustc-env=GADRL_GIT_COMMIT={commit}");
    println!("cargo:rustc-env=GADRL_GIT_DIRTY={dirty}");
    // Rerun when the commit moves or a source changes (cargo scans directories' mtimes).
    let root = Path::new("../..");
    for path in [
        ".git/HEAD",
        ".git/index",
        "src",
        "crates",
        "Cargo.toml",
        "configs",
    ] {
        let path = root.join(path);
        if path.exists() {
            println!("cargo:rerun-if-changed={}", path.display());
        }
    }
}
