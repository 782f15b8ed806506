#!/usr/bin/env bash
# Every criterion suite of the workspace against a saved baseline, so a regression shows as
# a number ("change: +12.3 %") instead of a feeling.
#
#   ./scripts/bench.sh save [NAME]      # record the baseline (default name: main)
#   ./scripts/bench.sh compare [NAME]   # run again and compare with it
#
# One core, as the README's numbers were measured (RAYON_NUM_THREADS=1, taskset when
# available). The MuJoCo suites run when the `mujoco` feature's Python packages are installed
# (GADRL_BENCH_MUJOCO=1).
set -euo pipefail
cd "$(dirname "$0")/.."
mode="${1:-compare}"
name="${2:-main}"
case "$mode" in
  save) flag=(--save-baseline "$name") ;;
  compare) flag=(--baseline "$name") ;;
  *) echo "usage: $0 save|compare [NAME]" >&2; exit 2 ;;
esac
pin=()
if command -v taskset >/dev/null; then pin=(taskset -c 0); fi
export RAYON_NUM_THREADS=1
suites=(
  "-p gadrl-nn --bench gemm"
  "-p gadrl-ddpg-her --bench ddpg_update"
  "-p gadrl-ppo --bench ppo_update"
  "-p gadrl-a2c --bench a2c_update"
  "-p gadrl-ga --bench ga_generation"
  "-p gadrl --bench env_steps"
)
if [ "${GADRL_BENCH_MUJOCO:-0}" = 1 ]; then
  suites+=("-p gadrl-env-mujoco --bench fetch_step")
fi
for suite in "${suites[@]}"; do
  # shellcheck disable=SC2086
  "${pin[@]}" cargo bench --locked $suite -- "${flag[@]}"
done
