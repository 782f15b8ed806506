#!/usr/bin/env bash
# The whole test suite, as CI runs it: the MuJoCo backend's pinned Python packages, a
# one-node Slurm cluster for the cluster executor's tests (scripts/slurm-local.sh: Debian's
# slurm-wlm and munge, installed if missing; needs root or sudo), then every crate with
# every feature against the committed lock file. The cluster is stopped at the end.
#
# GADRL_SKIP_SLURM=1 runs without the cluster (the Slurm tests then say they did not run).
set -euo pipefail
cd "$(dirname "$0")/.."
"${GADRL_PYTHON:-python3}" -m pip install --quiet --disable-pip-version-check -r python/requirements-mujoco.txt

if [ "${GADRL_SKIP_SLURM:-0}" != 1 ]; then
  as_root=""
  if [ "$(id -u)" != 0 ]; then
    as_root="sudo -n"
  fi
  # A cluster that was already running is left running.
  if ! pgrep -x slurmctld >/dev/null; then
    $as_root ./scripts/slurm-local.sh start
    trap '$as_root ./scripts/slurm-local.sh stop || true' EXIT
  fi
  export GADRL_SLURM_TESTS=1
fi
cargo test --workspace --all-features --locked
