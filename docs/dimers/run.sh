#!/bin/sh
# Reruns every check of docs/dimers.md (a few CPU seconds each) in a scratch copy of this directory
# and prints what the document quotes. Usage: sh docs/dimers/run.sh [scratch dir, default /tmp/dimers-rerun]
set -eu
here=$(cd "$(dirname "$0")" && pwd)
out=${1:-/tmp/dimers-rerun}
mkdir -p "$out"; cp -r "$here/liggghts" "$here/yade" "$here/calc" "$out/"
frames() { # the atoms of the last dumped frame of dump file $1
    awk '/ITEM: TIMESTEP/{getline; t=$1; n=0} /ITEM: ATOMS/{h=1; next} /ITEM: NUMBER/{h=0} h{l[n++]="step " t ": " $0} END{for(i=0;i<n;i++) print l[i]}' "$1"
}
cd "$out/liggghts"
L="nice -n 10 liggghts -log none"
echo "== liggghts -h (styles that matter)"; liggghts -h | grep -o -E 'multisphere[a-z/]*|rigid[a-z/]*|spring[a-z/]*|fiber[a-z/]*|superquadric' | sort -u | tr '\n' ' '; echo
echo "== probes"; sh probes.sh
echo "== multisphere_flat"; $L -in multisphere_flat.in > flat.out 2>&1; grep -E 'inserted 1|WARNING' flat.out | sort -u; sed -n '/Step/,/Loop/p' flat.out; frames dump.multisphere_flat
for lf in off on; do for dt in 8e-7 8e-8; do
    echo "== multisphere_tilt lf $lf dt $dt"; $L -var lf $lf -var dt $dt -in multisphere_tilt.in > tilt.out 2>&1; frames dump.multisphere_tilt
    echo "== rigid_tilt lf $lf dt $dt"; $L -var lf $lf -var dt $dt -in rigid_tilt.in > rtilt.out 2>&1; frames dump.rigid_tilt
done; done
echo "== multisphere_place"; $L -in multisphere_place.in > place.out 2>&1; frames dump.multisphere_place
for t2 in 2 3; do echo "== multisphere_two t2 $t2"; $L -var t2 $t2 -in multisphere_two.in > two.out 2>&1 || true; grep -m1 ERROR two.out || frames dump.multisphere_two; rm -f dump.multisphere_two; done
echo "== multisphere_rotor"; $L -in multisphere_rotor.in > rotor.out 2>&1; sed -n '/Step/,/Loop/p' rotor.out; frames dump.multisphere_rotor
for v in "0 0.1" "0.1 0"; do set -- $v
    echo "== multisphere_roll vx $1 vy $2"; $L -var vx $1 -var vy $2 -in multisphere_roll.in > roll.out 2>&1; awk '/ITEM: TIMESTEP/{getline; t=$1} /ITEM: ATOMS/{h=1; next} /ITEM: NUMBER/{h=0} h&&$1==1{print "step " t ": " $0}' dump.multisphere_roll
    echo "-- per-atom id fz tqx tqy tqz at step 5000"; awk '/ITEM: TIMESTEP/{getline; t=$1} /ITEM: ATOMS/{h=1; next} /ITEM: NUMBER/{h=0} h&&t==5000' dump.multisphere_roll_tq
    echo "== rigid_roll vx $1 vy $2"; $L -var vx $1 -var vy $2 -in rigid_roll.in > rroll.out 2>&1; awk '/ITEM: TIMESTEP/{getline; t=$1} /ITEM: ATOMS/{h=1; next} /ITEM: NUMBER/{h=0} h&&$1==1{print "step " t ": " $0}' dump.rigid_roll
done
echo "== sphere_roll"; $L -in sphere_roll.in > sroll.out 2>&1; frames dump.sphere_roll | tail -3
echo "== spring_couple"; $L -in spring_couple.in > spring.out 2>&1; sed -n '/Step/,/Loop/p' spring.out
echo "== tether_addforce"; $L -in tether_addforce.in > tether.out 2>&1; sed -n '/Step/,/Loop/p' tether.out
echo "== tether_control"; $L -in tether_control.in > control.out 2>&1; grep 'Loop time' control.out
cd "$out/yade"
Y="nice -n 10 yade -n -j1 -x"
echo "== yade version"; yade -v 2>&1 | tail -1
echo "== yade classes"; $Y classes.py 2>&1 | grep -E "present|absent|Newton"
for dt in 8e-7 8e-8; do echo "== yade clump_tilt dt $dt"; $Y clump_tilt.py $dt 2>&1 | grep -E '^(clump|contact|dt|member)'; done
for dt in 8e-7 8e-8; do echo "== yade free_rotor dt $dt"; $Y free_rotor.py $dt 2>&1 | grep -E '^(start|end|closed)'; done
echo "== yade tether_pyrunner"; $Y tether_pyrunner.py 2>&1 | grep -E '^(step|wall)'
cd "$out/calc"
echo "== calc"; python3 tilt_ref.py 0.1204; python3 tilt_ref.py 0.1204 clip; python3 rotor.py; python3 rod_exposure.py
