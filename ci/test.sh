#!/usr/bin/env bash
# Installs what the tests need -- the Debian packages of LIGGGHTS, YADE, Slurm (with munge) and
# Chromium (the report is rendered headless)
# -- starts a one-node Slurm cluster (ci/slurm.sh, stopped on exit) and runs the whole suite,
# live cross-code and Slurm tests included. Run from anywhere, as root or with sudo:
#     bash ci/test.sh
# The tests that need LIGGGHTS, YADE, Slurm, mpirun, cmark or Chromium are #[ignore]d with the
# reason (a plain `cargo test` lists them as ignored); this script runs them with
# --include-ignored, and with CI set (as here) such a test fails when its program is missing.
# Each part of the suite runs on its own and its wall time is printed, then a table of all:
# the unit tests, the binary's tests, the doc tests and each top-level module of tests/main.rs.
set -euo pipefail
cd "$(dirname "$0")/.."

sudo_if_needed() {
  if [ "$(id -u)" -eq 0 ]; then "$@"; else sudo "$@"; fi
}

PATH="$PATH:/usr/sbin"
missing=0
for bin in liggghts yade sbatch slurmctld slurmd munged chromium cmark; do
  command -v "$bin" >/dev/null 2>&1 || missing=1
done
if [ "$missing" -eq 1 ]; then
  echo "== installing liggghts, yade, slurm, chromium and cmark (Debian packages)"
  sudo_if_needed apt-get update -q
  sudo_if_needed env DEBIAN_FRONTEND=noninteractive apt-get install -y -q liggghts yade \
    slurmctld slurmd slurm-client munge chromium cmark
fi
if ! command -v cargo >/dev/null 2>&1; then
  echo "cargo not found: install the Rust toolchain (https://rustup.rs), then rerun" >&2
  exit 1
fi
echo "== $(liggghts -log none -help 2>/dev/null | grep -m1 -i 'LIGGGHTS' || echo liggghts) | yade $(dpkg-query -W -f='${Version}' yade 2>/dev/null)"

echo "== starting a one-node Slurm cluster (ci/slurm.sh)"
export BILAYER_SLURM_DIR="${BILAYER_SLURM_DIR:-/tmp/bilayer-slurm}"
trap 'sudo_if_needed env BILAYER_SLURM_DIR="$BILAYER_SLURM_DIR" bash ci/slurm.sh stop' EXIT
eval "$(sudo_if_needed env BILAYER_SLURM_DIR="$BILAYER_SLURM_DIR" bash ci/slurm.sh start)"
export SLURM_CONF

export CI="${CI:-true}"
cargo test --locked --no-run

timings=()
failed=()
# Runs `cargo test --locked ARGS... -- --include-ignored [FILTER...]` as the part NAME, timing it.
timed_part() {
  local name="$1"
  shift
  local args=() start tenths shown
  while [ "$#" -gt 0 ] && [ "$1" != "--" ]; do args+=("$1"); shift; done
  shift
  echo "== $name"
  start=${EPOCHREALTIME/./}
  if ! cargo test --locked "${args[@]}" -- --include-ignored "$@"; then failed+=("$name"); fi
  tenths=$(((${EPOCHREALTIME/./} - start) / 100000))
  shown="$((tenths / 10)).$((tenths % 10)) s"
  timings+=("$(printf '%9s  %s' "$shown" "$name")")
  echo "== $name: $shown"
}

timed_part "unit tests (src/)" --lib --
timed_part "binary's unit tests" --bins --
timed_part "doc tests" --doc --
# Every test of tests/main.rs belongs to exactly one top-level module: its names are passed
# with --exact, so a test of `stats` is not run again under a module whose name it contains.
listed=$(cargo test --locked --test main -- --list --include-ignored 2>/dev/null |
  sed -n 's/: test$//p')
for module in $(sed -n 's/^mod \([a-z0-9_]*\);$/\1/p' tests/main.rs); do
  mapfile -t names < <(grep "^$module::" <<<"$listed" || true)
  [ "${#names[@]}" -eq 0 ] && continue
  timed_part "tests/main.rs $module:: (${#names[@]} tests)" --test main -- --exact "${names[@]}"
done

echo "== wall time per part of the suite"
printf '%s\n' "${timings[@]}"
if [ "${#failed[@]}" -gt 0 ]; then
  echo "== failed: ${failed[*]}" >&2
  exit 1
fi
