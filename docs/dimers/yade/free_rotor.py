# YADE 2023.02a: a free rigid dimer (clump of two steel spheres d = 3.2 mm, s = 4.0 mm, axis along x) spinning with
# lab angular velocity (200, 0, 50) rad/s under gravity, no contacts. Closed form (../calc/rotor.py):
# the axis precesses about the fixed L at |L|/I_perp = 64.51 rad/s; after 0.016 s it is (0.70742, 0.66532, 0.23854);
# |L| and E are constant; the centre of mass falls as z0 - g t^2 / 2.
# Run: nice -n 10 yade -n -j1 -x free_rotor.py [dt]
import math, sys
from yade import *
from yade import utils
r = 1.6e-3; s = 4e-3; rho = 7900.0
mat = O.materials.append(ViscElMat(kn=5e6, cn=0, ks=0, cs=0, frictionAngle=0, density=rho))
s1 = utils.sphere((-s/2, 0, 0.1), r, material=mat); s2 = utils.sphere((s/2, 0, 0.1), r, material=mat)
cid = O.bodies.appendClumped([s1, s2])[0]; cl = O.bodies[cid]; ids = list(cl.shape.members.keys())
# NewtonIntegrator's exactAsphericalRot advances state.angMom (lab frame) and derives angVel from it:
# setting angVel alone is overwritten (checked: the clump then does not rotate). Set both.
I = cl.state.inertia; R0 = cl.state.ori.toRotationMatrix(); w0 = Vector3(200, 0, 50)
wb0 = R0.transpose()*w0; cl.state.angMom = R0*Vector3(I[0]*wb0[0], I[1]*wb0[1], I[2]*wb0[2]); cl.state.angVel = w0
O.engines = [ForceResetter(), NewtonIntegrator(damping=0, gravity=(0, 0, -9.81))]
O.dt = float(sys.argv[1]) if len(sys.argv) > 1 else 8e-7
def report(tag):
    st = cl.state; R = st.ori.toRotationMatrix(); I = st.inertia
    wb = R.transpose()*st.angVel; Lb = Vector3(I[0]*wb[0], I[1]*wb[1], I[2]*wb[2]); L = R*Lb
    E = 0.5*sum(I[k]*wb[k]**2 for k in range(3))
    a = O.bodies[ids[1]].state.pos - O.bodies[ids[0]].state.pos; a = a/a.norm()
    print("%s t %.6f: axis %s |L| %.9e L %s E %.9e angMom %s z_com %.9f" % (tag, O.time, tuple(round(x, 6) for x in a), L.norm(), tuple(L), E, tuple(st.angMom), st.pos[2]))
O.run(1, True); report("start")
n = int(round(0.016/O.dt)) - 1
O.run(n, True); report("end  ")
print("closed form z_com %.9f" % (0.1 - 0.5*9.81*O.time**2))
sys.exit(0)
