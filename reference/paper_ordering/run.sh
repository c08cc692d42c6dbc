#!/usr/bin/env bash
# Regenerates the paper-ordering measurements of this folder (native engine): the four presets
# and three s46 sensitivity variants, 4 independent seeds x 60 s recorded each.
#     bash reference/paper_ordering/run.sh     (from the repository root; ~20 min on 2 cores)
set -euo pipefail
cd "$(dirname "$0")"
cargo build --release --quiet
bin=../../target/release/bilayer
for scene in s46 s52 ph fz scenes/s46_mu0.toml scenes/s46_tc1e-4.toml scenes/s46_elastic_floor.toml; do
  name=$(basename "$scene" .toml)
  "$bin" run "$scene" --runs 4 --duration 60 --out "results/$name" > "results-$name.txt.tmp"
  mv "results-$name.txt.tmp" "results/$name/table.txt"
done
