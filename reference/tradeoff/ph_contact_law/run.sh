#!/bin/bash
# Which part of the contact law makes ph's lower layer depend on the time step: the preset and
# eight variants, each at n = t_c/dt = 25 and 100, 4 runs x 6 s (about 45 CPU-min in all).
# Run from the repository root; the same binary gives these directories bit for bit.
set -euo pipefail
B=${B:-target/release/bilayer}
OUT=${OUT:-reference/tradeoff/ph_contact_law}
variant() {
    local name=$1
    shift
    for n in 25 100; do
        "$B" run ph --runs 4 --duration 6 --threads 1 --set time.steps_per_collision=$n "$@" \
            --out "$OUT/${name}_$n" --quiet
    done
}
variant base
variant matched --set time.integrator=velocity_verlet_matched
variant nofric --set contact.lower_lower.friction=0 --set contact.lower_plate.friction=0
variant ell09 --set contact.lower_lower.restitution=0.9
variant attr --set contact.normal_force=attractive
variant norot --set contact.rotation=false
variant total --set contact.coulomb_test=total_force
variant viscous --set contact.tangential_law=viscous_coulomb
variant notdamp --set contact.tangential_damping_ratio=0
# LIGGGHTS at the same point of the Coulomb-respecting law it can express (YADE cannot).
"$B" run ph --code liggghts --runs 4 --duration 6 --set time.steps_per_collision=25 \
    --set contact.tangential_damping_ratio=0 --out "$OUT/liggghts_notdamp_25" --quiet
