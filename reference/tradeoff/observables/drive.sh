#!/bin/bash
# The observable trade's plans, resumable: a re-run skips every finished chunk.
#   reference/tradeoff/observables/drive.sh [PLAN_ROOT] [BILAYER]
# PLAN_ROOT (default out/tradeoff-plans/plans) holds one plan per scene variant; the scene
# files beside this script are the presets with time.steps_per_collision and time.integrator
# changed. Then:
#   bilayer tradeoff --reference ROOT/s46-vv-100 --plans ROOT/s46-* --out reference/tradeoff/observables
set -e
here="$(cd "$(dirname "$0")" && pwd)"
root="${1:-out/tradeoff-plans/plans}"
bin="${2:-target/release/bilayer}"
mkdir -p "$root"
for sc in s46 ph; do for p in vv-100 vv-25 or-10 vv-10 or-25 vv-50; do
  d="$root/$sc-$p"
  [ -f "$d/plan.json" ] || "$bin" jobs plan "$here/$sc-$p.toml" --out "$d" --chunks 8 --duration 6
  cut -d' ' -f1 /proc/loadavg >> "$d/load.txt"
  "$bin" jobs run "$d" --jobs 1
  cut -d' ' -f1 /proc/loadavg >> "$d/load.txt"
done; done
