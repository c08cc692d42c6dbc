# ---- The impacts; everything above this line is data. ----
import math
import sys

from yade import *  # noqa: F401,F403 (yade -x provides these; imported for clarity)
from yade import utils


def sphere(center, radius, mass, material, fixed):
    """A sphere of the given mass (its density is set so YADE's inertia is 2/5 m r^2)."""
    density = mass / (4.0 / 3.0 * math.pi * radius ** 3)
    O.materials[material].density = density
    body = utils.sphere(center, radius, material=material, fixed=fixed)
    body.state.mass = mass
    return body


def build(impact):
    """Body 2 (id 0: sphere, Wall or facet, its surface at z = 0) and sphere 1 (id 1) above it,
    moving down at vn and along +x at vt, reaching x = 0 as it touches; no gravity."""
    O.reset()
    O.dt = impact["dt"]
    mat1 = O.materials.append(ViscElMat(density=1000.0))
    mat2 = O.materials.append(ViscElMat(density=1000.0))

    def match(key):
        return MatchMaker(matches=[(mat1, mat2, impact[key])])

    r1, r2 = impact["r1"], impact["r2"]
    if impact["body2"] == "sphere":
        O.bodies.append(sphere((0, 0, -r2), r2, impact["m2"], mat2, impact["fixed2"]))
    elif impact["body2"] == "wall":
        O.bodies.append(utils.wall(0.0, axis=2, sense=1, material=mat2))
    else:
        size = 20.0 * r1
        O.bodies.append(utils.facet([(-size, -size, 0), (size, -size, 0), (0, size, 0)], material=mat2))
    if impact["body2"] != "sphere":
        O.bodies[0].state.mass = impact["m2"]
    # Start behind by the tangential drift of the approach, so the centres align at contact:
    # the impact is then head-on along z whatever v_t.
    x0 = -impact["vt"] * r1 * GAP / impact["vn"]
    O.bodies.append(sphere((x0, 0, r1 * (1.0 + GAP)), r1, impact["m1"], mat1, False))
    O.bodies[1].state.vel = (impact["vt"], 0, -impact["vn"])
    if not impact["rotation"]:
        # contact.rotation = false: angular velocities stay at their zero whatever the torque.
        for body in O.bodies:
            if body.dynamic:
                body.state.blockedDOFs = "XYZ"
    O.engines = [
        ForceResetter(),
        InsertionSortCollider([Bo1_Sphere_Aabb(), Bo1_Facet_Aabb(), Bo1_Wall_Aabb()]),
        InteractionLoop(
            [Ig2_Sphere_Sphere_ScGeom(), Ig2_Facet_Sphere_ScGeom(), Ig2_Wall_Sphere_ScGeom()],
            [Ip2_ViscElMat_ViscElMat_ViscElPhys(tc=match("tc"), en=match("en"), et=match("et"),
                                                 frictAngle=match("fa"))],
            [Law2_ScGeom_ViscElPhys_Basic()]),
        NewtonIntegrator(damping=0.0, gravity=(0, 0, 0)),
    ]


def gap(impact):
    """Distance between the surfaces (m); negative while they overlap."""
    p1 = O.bodies[1].state.pos
    if impact["body2"] == "sphere":
        return (p1 - O.bodies[0].state.pos).norm() - impact["r1"] - impact["r2"]
    return p1[2] - impact["r1"]


def run(k, impact):
    build(impact)
    limit = int(math.ceil((impact["r1"] * GAP / impact["vn"] + 20.0 * impact["tc"]) / impact["dt"]))
    touched, clear, phys_printed = False, 0, False
    for _ in range(limit):
        O.step()
        g = gap(impact)
        if O.interactions.has(0, 1) and O.interactions[0, 1].isReal and not phys_printed:
            p = O.interactions[0, 1].phys
            print("IMPACT_PHYS %d %.17g %.17g %.17g %.17g %.17g" % (k, p.kn, p.cn, p.ks, p.cs, p.tangensOfFrictionAngle))
            phys_printed = True
        s1, s2 = O.bodies[1].state, O.bodies[0].state
        values = [O.iter, O.time, g, O.forces.f(1)[2]] + list(s1.vel) + list(s1.angVel) + list(s2.vel) + list(s2.angVel)
        print("IMPACT_ROW %d " % k + " ".join("%.17g" % v for v in values))
        touched = touched or g < 0
        clear = clear + 1 if (touched and g > 0) else 0
        if clear >= 3:
            break


for k, impact in enumerate(IMPACTS):
    run(k, impact)
print("BILAYER_DONE impacts=%d" % len(IMPACTS))
sys.stdout.flush()
sys.exit(0)
