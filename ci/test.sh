#!/usr/bin/env bash
# Installs what the tests need -- the Debian packages of LIGGGHTS and YADE -- and runs the
# whole suite, live cross-code tests included. Run from anywhere, as root or with sudo:
#     bash ci/test.sh
# With CI set (as here), a test that needs LIGGGHTS or YADE fails when the binary is missing
# instead of skipping.
set -euo pipefail
cd "$(dirname "$0")/.."

sudo_if_needed() {
  if [ "$(id -u)" -eq 0 ]; then "$@"; else sudo "$@"; fi
}

if ! command -v liggghts >/dev/null 2>&1 || ! command -v yade >/dev/null 2>&1; then
  echo "== installing liggghts and yade (Debian packages)"
  sudo_if_needed apt-get update -q
  sudo_if_needed env DEBIAN_FRONTEND=noninteractive apt-get install -y -q liggghts yade
fi
if ! command -v cargo >/dev/null 2>&1; then
  echo "cargo not found: install the Rust toolchain (https://rustup.rs), then rerun" >&2
  exit 1
fi
echo "== $(liggghts -help 2>/dev/null | grep -m1 -i 'LIGGGHTS' || echo liggghts) | yade $(dpkg-query -W -f='${Version}' yade 2>/dev/null)"

export CI="${CI:-true}"
cargo test --locked
