#!/usr/bin/env bash
# Installs what the tests need -- the Debian packages of LIGGGHTS, YADE, Slurm (with munge) and
# Chromium (the report is rendered headless)
# -- starts a one-node Slurm cluster (ci/slurm.sh, stopped on exit) and runs the whole suite,
# live cross-code and Slurm tests included. Run from anywhere, as root or with sudo:
#     bash ci/test.sh
# With CI set (as here), a test that needs LIGGGHTS, YADE or Slurm fails when it is missing
# instead of skipping.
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
cargo test --locked
