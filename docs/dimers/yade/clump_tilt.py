# YADE 2023.02a: rigid dimer as a clump (O.bodies.appendClumped) of two steel spheres d = 3.2 mm at s = 4.0 mm,
# axis 30 deg from horizontal, lower sphere touching the plane z = 0 at t = 0, falling at 0.1204 m/s,
# frictionless, k_n = 2.5e6 N/m, c_n = 9.395 N s/m (YADE's ViscEl law clips attraction).
# Run: nice -n 10 yade -n -j1 -x clump_tilt.py [dt]   (dt 8e-7, the default, or 8e-8)
# The kn, cn given to each material combine in series (k1 k2 / (k1 + k2)): the contact prints them.
import math, sys
from yade import *
from yade import utils
r = 1.6e-3; s = 4e-3; th = math.radians(30); rho = 7900.0
mat = O.materials.append(ViscElMat(kn=5e6, cn=2*9.395, ks=0, cs=0, frictionAngle=0, density=rho))
wmat = O.materials.append(ViscElMat(kn=5e6, cn=2*9.395, ks=0, cs=0, frictionAngle=0, density=rho))
c = Vector3(0, 0, s/2*math.sin(th) + r)
u = Vector3(math.cos(th), 0, math.sin(th))
s1 = utils.sphere(c - u*s/2, r, material=mat)
s2 = utils.sphere(c + u*s/2, r, material=mat)
cid = O.bodies.appendClumped([s1, s2])[0]
cl = O.bodies[cid]
w = O.bodies.append(utils.wall((0, 0, 0), axis=2, sense=1, material=wmat))
O.bodies[w].state.mass = 1e3
m1 = rho*4/3*math.pi*r**3
Ip = 2*(0.4*m1*r*r + m1*(s/2)**2); Ia = 2*0.4*m1*r*r
print("clump mass %.8e (exact %.8e); principal inertia %s (exact axial %.6e, perp %.6e)" % (cl.state.mass, 2*m1, cl.state.inertia, Ia, Ip))
print("clump orientation (quaternion) %s; body-frame axis of the members:" % (cl.state.ori,), [cl.state.ori.conjugate()*(O.bodies[i].state.pos - cl.state.pos) for i in cl.shape.members.keys()])
cl.state.vel = Vector3(0, 0, -0.1204)
O.engines = [
    ForceResetter(),
    InsertionSortCollider([Bo1_Sphere_Aabb(), Bo1_Wall_Aabb()], verletDist=2e-4),
    InteractionLoop([Ig2_Sphere_Sphere_ScGeom(), Ig2_Wall_Sphere_ScGeom()],
                    [Ip2_ViscElMat_ViscElMat_ViscElPhys()], [Law2_ScGeom_ViscElPhys_Basic()]),
    NewtonIntegrator(damping=0, gravity=(0, 0, -9.81)),
]
O.dt = float(sys.argv[1]) if len(sys.argv) > 1 else 8e-7
n = int(round(6e-5/O.dt))
O.run(1, True)
for i in O.interactions:
    print("contact %d-%d kn %.6e cn %.6e" % (i.id1, i.id2, i.phys.kn, i.phys.cn))
O.run(n, True)
print("dt %.1e, after %d steps: clump vz %.6f m/s, angVel %s rad/s" % (O.dt, n+1, cl.state.vel[2], cl.state.angVel))
# Are the members' own velocities kept (the harness records instantaneous velocities besides positions)?
for i in cl.shape.members.keys():
    b = O.bodies[i].state
    print("member %d vel %s; clump vel + angVel x (pos - clump pos) %s" % (i, b.vel, cl.state.vel + cl.state.angVel.cross(b.pos - cl.state.pos)))
sys.exit(0)
