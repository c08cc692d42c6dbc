#!/usr/bin/env bash
# Regenerates the paper-ordering measurements of this folder (native engine): the four presets
# (2 seeds x 60 s recorded each) and three s46 sensitivity variants (2 seeds x 30 s).
#     bash reference/paper_ordering/run.sh     (from anywhere; ~15 min on 2 free cores)
set -euo pipefail
cd "$(dirname "$0")"
cargo build --release --quiet
bin=../../target/release/bilayer
measure() { # scene duration
  local name; name=$(basename "$1" .toml)
  "$bin" run "$1" --runs 2 --duration "$2" --out "results/$name" > "results/$name.table.tmp"
  mv "results/$name.table.tmp" "results/$name/table.txt"
}
mkdir -p results
for scene in s46 s52 ph fz; do measure "$scene" 60; done
for scene in scenes/s46_mu0.toml scenes/s46_tc1e-4.toml scenes/s46_elastic_floor.toml; do measure "$scene" 30; done
