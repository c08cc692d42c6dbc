#!/bin/sh
# The sensitivity study of issue 15, one parameter at a time from the s46 preset, 8 runs x 12 s
# recorded per point (2 s settle + 1 s transient each), native engine. Each command creates or
# resumes its sweep directory (a job plan per point; completed chunks are kept), so running this
# script again continues an interrupted study and re-merges what is done. --executor slurm runs
# the chunks as a Slurm array instead.
set -e
cd "$(dirname "$0")/../.."
B=${BILAYER:-target/release/bilayer}
J=${JOBS:-2}
$B sweep s46 --set drive.gamma_kind=rms,peak --runs 8 --duration 12 \
    --out reference/sensitivity/gamma_kind --jobs "$J"
$B sweep s46 --set contact.tangential_law=viscous_coulomb,sliding --runs 8 --duration 12 \
    --out reference/sensitivity/tangential_law --jobs "$J"
$B sweep s46 --zip --set contact.lower_lower.friction=0,0.1,0.5 \
    --set contact.lower_tracer.friction=0,0.1,0.5 --set contact.lower_plate.friction=0,0.1,0.5 \
    --set contact.tracer_plate.friction=0,0.1,0.5 --set contact.lower_wall.friction=0,0.1,0.5 \
    --set contact.tracer_wall.friction=0,0.1,0.5 --set contact.tracer_floor.friction=0,0.1,0.5 \
    --runs 8 --duration 12 --out reference/sensitivity/friction --jobs "$J"
$B sweep s46 --set lower_layer.arrangement.count=28,40,56,34 --runs 8 --duration 12 \
    --out reference/sensitivity/coverage --jobs "$J"
$B sweep s46 --set drive.gamma_kind=peak --set contact.tangential_law=viscous_coulomb,sliding \
    --runs 8 --duration 12 --out reference/sensitivity/peak_tangential --jobs "$J"
# The decisive point (Gamma as the peak acceleration) at paper-grade length for s46, then
# s52, ph and fz, and its LIGGGHTS cross-check.
$B sweep s46 --set drive.gamma_kind=peak --runs 16 --duration 24 \
    --out reference/sensitivity/peak_s46_16x24 --jobs "$J"
$B sweep s52 --set drive.gamma_kind=peak --runs 8 --duration 12 \
    --out reference/sensitivity/peak_s52 --jobs "$J"
$B sweep ph --set drive.gamma_kind=peak --runs 8 --duration 12 \
    --out reference/sensitivity/peak_ph --jobs "$J"
$B sweep fz --set drive.gamma_kind=peak --runs 8 --duration 12 \
    --out reference/sensitivity/peak_fz --jobs "$J"
$B sweep s46 --code liggghts --set drive.gamma_kind=peak --runs 8 --duration 12 \
    --out reference/sensitivity/peak_s46_liggghts --jobs "$J"
$B sweep s46 --set contact.lower_tracer.restitution=0.5,0.9 --runs 8 --duration 12 \
    --out reference/sensitivity/tracer_restitution --jobs "$J"
$B sweep s46 --set contact.collision_time=0.00001,0.00005,0.0001 --runs 8 --duration 12 \
    --out reference/sensitivity/collision_time --jobs "$J"
# Friction one pair group at a time (the all-pairs sweep above moves every group together):
# lower-lower, lower-plate (and side wall), the tracer's contacts with spheres, plate and wall;
# then the virtual floor's friction and restitution alone.
$B sweep s46 --set contact.lower_lower.friction=0,0.1,0.5 --runs 8 --duration 12 \
    --out reference/sensitivity/friction_lower_lower --jobs "$J"
$B sweep s46 --zip --set contact.lower_plate.friction=0,0.1,0.5 \
    --set contact.lower_wall.friction=0,0.1,0.5 --runs 8 --duration 12 \
    --out reference/sensitivity/friction_lower_plate --jobs "$J"
$B sweep s46 --zip --set contact.lower_tracer.friction=0,0.1,0.5 \
    --set contact.tracer_plate.friction=0,0.1,0.5 --set contact.tracer_wall.friction=0,0.1,0.5 \
    --runs 8 --duration 12 --out reference/sensitivity/friction_tracer --jobs "$J"
$B sweep s46 --set contact.tracer_floor.friction=0,0.1,0.5 --runs 8 --duration 12 \
    --out reference/sensitivity/floor_friction --jobs "$J"
$B sweep s46 --set contact.tracer_floor.restitution=0.5,0.9 --runs 8 --duration 12 \
    --out reference/sensitivity/floor_restitution --jobs "$J"
# The decisive point at paper-grade length for s52 and ph.
$B sweep s52 --set drive.gamma_kind=peak --runs 16 --duration 24 \
    --out reference/sensitivity/peak_s52_16x24 --jobs "$J"
$B sweep ph --set drive.gamma_kind=peak --runs 16 --duration 24 \
    --out reference/sensitivity/peak_ph_16x24 --jobs "$J"
# The coverage curve in one figure: the coverage sweep's N = 28, 34, 40, 56 again (the same
# scenes and seeds, so the same bits; resumed from coverage/'s plans where they are on disk)
# with N = 46 and 52 in the s46 cell.
$B sweep s46 --set lower_layer.arrangement.count=28,34,40,46,52,56 --runs 8 --duration 12 \
    --out reference/sensitivity/coverage_curve --jobs "$J"
# Rotation off (contact.rotation = false: every angular velocity stays zero, friction acts on
# the centres; LIGGGHTS fix nve, YADE blockedDOFs "XYZ").
$B sweep s46 --set contact.rotation=false --runs 8 --duration 12 \
    --out reference/sensitivity/rotation --jobs "$J"
# The decisive point's LIGGGHTS cross-check for s52, ph and fz (s46: peak_s46_liggghts above).
$B sweep s52 --code liggghts --set drive.gamma_kind=peak --runs 8 --duration 12 \
    --out reference/sensitivity/peak_s52_liggghts --jobs "$J"
$B sweep fz --code liggghts --set drive.gamma_kind=peak --runs 8 --duration 12 \
    --out reference/sensitivity/peak_fz_liggghts --jobs "$J"
$B sweep ph --code liggghts --set drive.gamma_kind=peak --runs 8 --duration 12 \
    --out reference/sensitivity/peak_ph_liggghts --jobs "$J"
# The one-at-a-time points that sat 2-3 sigma from s46 at 8 x 12 s, again at paper-grade
# length (16 x 24 s): the tracer's own friction at 0 and 0.1, lower-lower friction 0.1, and
# t_c = 1e-5 s; and fz's decisive point at 80 x 24 s (its tracer F scatters most).
$B sweep s46 --zip --set contact.lower_tracer.friction=0,0.1 \
    --set contact.tracer_plate.friction=0,0.1 --set contact.tracer_wall.friction=0,0.1 \
    --runs 16 --duration 24 --out reference/sensitivity/friction_tracer_16x24 --jobs "$J"
$B sweep s46 --set contact.lower_lower.friction=0.1 --runs 16 --duration 24 \
    --out reference/sensitivity/friction_lower_lower_16x24 --jobs "$J"
$B sweep s46 --set contact.collision_time=0.00001 --runs 16 --duration 24 \
    --out reference/sensitivity/collision_time_16x24 --jobs "$J"
$B sweep fz --set drive.gamma_kind=peak --runs 80 --duration 24 \
    --out reference/sensitivity/peak_fz_80x24 --jobs "$J"
# The promising combination those reruns point to: peak Gamma with the tracer's own friction
# at 0 and 0.1 (16 x 24 s).
$B sweep s46 --zip --set drive.gamma_kind=peak,peak --set contact.lower_tracer.friction=0,0.1 \
    --set contact.tracer_plate.friction=0,0.1 --set contact.tracer_wall.friction=0,0.1 \
    --runs 16 --duration 24 --out reference/sensitivity/peak_friction_tracer_16x24 --jobs "$J"
# Its LIGGGHTS cross-check (peak Gamma, frictionless tracer), 8 x 12 s.
$B sweep s46 --code liggghts --set drive.gamma_kind=peak --set contact.lower_tracer.friction=0 \
    --set contact.tracer_plate.friction=0 --set contact.tracer_wall.friction=0 --runs 8 \
    --duration 12 --out reference/sensitivity/peak_friction_tracer_liggghts --jobs "$J"
