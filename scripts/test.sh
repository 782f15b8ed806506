#!/usr/bin/env bash
# The whole test suite, as CI runs it: every crate, every feature, the committed lock file.
# Later backends that need Python (the `mujoco` feature) install their pinned packages here.
set -euo pipefail
cd "$(dirname "$0")/.."
cargo test --workspace --all-features --locked
