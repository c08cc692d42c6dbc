# YADE 2023.02a: a loose dimer as two free spheres (steel, d = 3.2 mm) and a one-sided penalty spring
# T = k_c (r - L) for r > L = d + play = 4.8 mm, applied every step by a PyRunner between InteractionLoop and
# NewtonIntegrator (O.forces.addF). Centres start 4.7 mm apart, separating at 0.05 m/s; no gravity, no walls.
# Also times the engine: the same run with N_EXTRA idle copies of the tether per step (a 23-dimer cell's cost).
# Run: nice -n 10 yade -n -j1 -x tether_pyrunner.py
import math, sys, time
from yade import *
from yade import utils
r = 1.6e-3; L = 4.8e-3; KC = 2.5e6
mat = O.materials.append(ViscElMat(kn=5e6, cn=2*8.159, ks=0, cs=0, frictionAngle=0, density=7900.0))
a = O.bodies.append(utils.sphere((-2.35e-3, 0, 0), r, material=mat))
b = O.bodies.append(utils.sphere((2.35e-3, 0, 0), r, material=mat))
O.bodies[a].state.vel = Vector3(-0.025, 0, 0); O.bodies[b].state.vel = Vector3(0.025, 0, 0)
PAIRS = [(a, b)]
def tether():
    for i, j in PAIRS:
        si, sj = O.bodies[i].state, O.bodies[j].state
        d = sj.pos - si.pos; dist = d.norm()
        if dist > L:
            f = d*(KC*(dist - L)/dist)
            O.forces.addF(i, f); O.forces.addF(j, -f)
O.engines = [
    ForceResetter(),
    InsertionSortCollider([Bo1_Sphere_Aabb()], verletDist=2e-4),
    InteractionLoop([Ig2_Sphere_Sphere_ScGeom()], [Ip2_ViscElMat_ViscElMat_ViscElPhys()], [Law2_ScGeom_ViscElPhys_Basic()]),
    PyRunner(command='tether()', iterPeriod=1, label='tetherEngine'),
    NewtonIntegrator(damping=0, gravity=(0, 0, 0)),
]
O.dt = 8e-7
def sep():
    d = O.bodies[b].state.pos - O.bodies[a].state.pos
    return d.norm(), (O.bodies[b].state.vel - O.bodies[a].state.vel).dot(d/d.norm())
for k in range(12):
    O.run(250, True); print("step %5d r %.8f m  v_rel %.8f m/s" % (O.iter, *sep()))
# timing: 2000 steps with the tether for 1 pair, then with 23 pairs (22 far-apart idle copies), then without
def timed(n):
    t0 = time.time(); O.run(n, True); return (time.time() - t0)/n*1e6
t1 = timed(2000)
for k in range(22):
    p = O.bodies.append(utils.sphere((0, 0.01*(k+1), 0), r, material=mat)); q = O.bodies.append(utils.sphere((4.0e-3, 0.01*(k+1), 0), r, material=mat))
    PAIRS.append((p, q))
t23 = timed(2000)
O.engines = [e for e in O.engines if e.label != 'tetherEngine']
t0 = timed(2000)
print("wall time per step (us): 1 tether %.1f, 23 tethers %.1f, no tether (47 spheres) %.1f" % (t1, t23, t0))
sys.exit(0)
