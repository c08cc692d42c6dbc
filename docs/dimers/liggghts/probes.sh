#!/bin/sh
# Which styles for a two-sphere body or a tether does the Debian LIGGGHTS 3.8.0 accept? Each probe is a
# few lines after the two spheres of two_spheres.inc; prints the deck's first ERROR line, or
# "accepted". Run from this directory: sh probes.sh
set -u
probe() { # $1 = atom style, then the deck's lines
    style=$1; shift
    tmp=$(mktemp -d)
    sed "s/^atom_style granular/atom_style $style/" box.inc > "$tmp/box.inc"
    cp two_spheres.inc materials.inc "$tmp/"
    {
        echo "variable mu index 0.3"; echo "variable lf index on"; echo "variable dt index 8e-7"
        echo "variable half index 2.0e-3"
        echo "include two_spheres.inc"; echo "include materials.inc"
        for line in "$@"; do echo "$line"; done
    } > "$tmp/in.probe"
    out=$(cd "$tmp" && nice -n 10 liggghts -in in.probe -log none 2>&1)
    err=$(echo "$out" | grep -m1 ERROR)
    echo "atom_style $style | $* -> ${err:-accepted}"
    rm -rf "$tmp"
}
probe granular "bond_style harmonic"
probe "hybrid granular bond" "run 0"
probe "hybrid granular molecular" "bond_style harmonic"
for b in fene "table linear 100" quartic nonlinear morse harmonic/shift/cut zero gran; do
    probe "hybrid granular molecular" "bond_style $b"
done
probe granular "fix r all rigid/small molecule"
probe granular "fix g all gravity 9.81 vector 0 0 -1" "fix r all rigid group 1 all" "run 1000"
probe granular "fix r all multisphere/break"
