#!/usr/bin/env bash
# The whole test suite, as CI runs it: the MuJoCo backend's pinned Python packages (in a
# virtual environment under target/, or into $GADRL_PYTHON), a
# one-node Slurm cluster for the cluster executor's tests (scripts/slurm-local.sh: Debian's
# slurm-wlm and munge, installed if missing; needs root or sudo), then every crate with
# every feature against the committed lock file, then the Python package (python/: built
# by maturin from what that build compiled, installed into the same interpreter, tested with
# pytest). The cluster is stopped at the end.
#
# GADRL_SKIP_SLURM=1 runs without the cluster (the Slurm tests then say they did not run).
# A headless Chromium is installed the same way if missing, for the browser test of `gadrl
# serve`'s page.
set -euo pipefail
cd "$(dirname "$0")/.."

# The MuJoCo packages go into a virtual environment of our own (a stock Debian or Ubuntu
# Python refuses `pip install` outside one: PEP 668), unless $GADRL_PYTHON names the
# interpreter to install them into. The backend then adopts that interpreter's sys.path.
if [ -z "${GADRL_PYTHON:-}" ]; then
  venv="target/gadrl-test-venv"
  if [ ! -x "$venv/bin/python" ]; then
    if ! python3 -m venv "$venv" 2>/dev/null; then
      # Debian ships venv's ensurepip separately (python3-venv).
      rm -rf "$venv"
      root=""
      [ "$(id -u)" != 0 ] && root="sudo -n"
      echo "python3 -m venv failed; installing python3-venv with apt-get" >&2
      $root apt-get update -qq && $root apt-get install -y -qq python3-venv >/dev/null
      python3 -m venv "$venv"
    fi
  fi
  export GADRL_PYTHON="$PWD/$venv/bin/python"
fi
"$GADRL_PYTHON" -m pip install --quiet --disable-pip-version-check -r python/requirements-mujoco.txt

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
# A headless Chromium (Debian's chromium-headless-shell) for the test that opens `gadrl
# serve`'s page in a real browser; GADRL_BROWSER_TESTS=1 makes that test require it.
# GADRL_SKIP_BROWSER=1 runs without (the test then says it did not run).
if [ "${GADRL_SKIP_BROWSER:-0}" != 1 ]; then
  if ! command -v chromium-headless-shell >/dev/null && ! command -v chromium >/dev/null; then
    root=""
    [ "$(id -u)" != 0 ] && root="sudo -n"
    echo "installing chromium-headless-shell with apt-get (for the browser test)" >&2
    $root apt-get update -qq && $root apt-get install -y -qq chromium-headless-shell >/dev/null
  fi
  export GADRL_BROWSER_TESTS=1
fi
# The dev profile, not test: Cargo keeps a workspace crate's test-profile build apart from its
# dev one, so under `test` maturin's build below (dev) compiled every workspace crate a second
# time. Cargo.toml gives the two profiles the same settings.
cargo test --workspace --all-features --locked --profile dev
# The MuJoCo backend without its Python bridge (cargo feature `python`): it builds without
# pyo3, and a config asking for the bridge is an error naming the feature.
cargo test -p gadrl-env-mujoco --no-default-features --locked --profile dev --test native_without_python

# The Python package. maturin builds it with the profile the tests used (dev), so only pyo3
# (with the stable ABI), the facade (without the MuJoCo backend) and the module compile again.
"$GADRL_PYTHON" -m pip install --quiet --disable-pip-version-check -r python/requirements-test.txt
rm -rf target/wheels
"$GADRL_PYTHON" -m maturin build --quiet --manifest-path python/Cargo.toml --locked \
  --interpreter "$GADRL_PYTHON" --out target/wheels
"$GADRL_PYTHON" -m pip install --quiet --disable-pip-version-check --force-reinstall --no-deps \
  target/wheels/gadrl-*.whl
# From the repository root, so `import gadrl` is the installed wheel, not python/gadrl/.
"$GADRL_PYTHON" -m pytest -q -p no:cacheprovider python/tests
