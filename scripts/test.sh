#!/usr/bin/env bash
# The whole test suite, as CI runs it: the MuJoCo backend's pinned Python packages, then
# every crate with every feature against the committed lock file.
set -euo pipefail
cd "$(dirname "$0")/.."
"${GADRL_PYTHON:-python3}" -m pip install --quiet --disable-pip-version-check -r python/requirements-mujoco.txt
cargo test --workspace --all-features --locked
