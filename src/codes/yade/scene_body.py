# ---- The simulation; everything above this line is the scene's data. ----
import math
import sys
import time

from yade import *  # noqa: F401,F403 (yade -x provides these; imported for clarity)
from yade import utils

OMEGA = 2.0 * math.pi * FREQUENCY

# Collision masks (Body.groupMask bits). Two bodies become a (potential) interaction when their
# masks share a bit, unless the masks are equal and share a bit with AVOID_SELF. Only the pairs
# with a contact to compute get one: sphere-sphere, sphere-plate, sphere-side wall and
# tracer-floor. Wall-wall, facet-facet and (frozen layer) kinematic sphere-sphere or
# sphere-wall pairs would only be iterated over every step.
SPHERES, PLATE, SIDE, FLOOR = 1, 2, 4, 8  # what a body touches
MOVE_PLATE, MOVE_FLOOR, MOVE_SPHERE = 16, 32, 64  # NewtonIntegrator moves these (NEWTON_MASK)
SELF_PLATE, SELF_SIDE, SELF_FLOOR, SELF_FROZEN = 128, 256, 512, 1024  # never touch themselves
AVOID_SELF = SELF_PLATE | SELF_SIDE | SELF_FLOOR | SELF_FROZEN
NEWTON_MASK = MOVE_PLATE | MOVE_FLOOR | MOVE_SPHERE
MASK_LOWER = (SPHERES | MOVE_SPHERE | SELF_FROZEN) if FROZEN else (SPHERES | PLATE | SIDE | MOVE_SPHERE)
MASK_TRACER = SPHERES | PLATE | SIDE | FLOOR | MOVE_SPHERE
MASK_PLATE = PLATE | MOVE_PLATE | SELF_PLATE
# The side wall gets the plate's velocity but is not moved: a vertical wall translated
# vertically is the same surface (the spheres stay inside its full-width band), and a contact
# sees the wall only through its surface and its velocity.
MASK_SIDE = SIDE | SELF_SIDE
MASK_FLOOR = FLOOR | MOVE_FLOOR | SELF_FLOOR


def plate_z(t):
    """Plate height z_p(t) = A sin(w t + phase) (m, lab frame)."""
    return AMPLITUDE * math.sin(OMEGA * t + PHASE)


def plate_vz(t):
    """Plate velocity dz_p/dt (m/s)."""
    return AMPLITUDE * OMEGA * math.cos(OMEGA * t + PHASE)


def make_materials():
    """One ViscElMat per kind of body; contact constants come from the MatchMakers."""
    densities = {"lower": LOWER_DENSITY, "tracer": TRACER_DENSITY,
                 "plate": 1000.0, "wall": 1000.0, "floor": 1000.0}
    return {name: O.materials.append(ViscElMat(density=rho, label=name))
            for name, rho in densities.items()}


def match_maker(mats, column):
    """A MatchMaker giving column `column` of PAIRS to each pair of materials."""
    return MatchMaker(matches=[(mats[row[0]], mats[row[1]], row[column]) for row in PAIRS])


def add_spheres(mats):
    """Lower spheres (ids 0..N_LOWER-1) then the tracer, at rest in the scene's frame."""
    for i, (x, y, z) in enumerate(POSITIONS):
        lower = i < N_LOWER
        radius = LOWER_RADIUS if lower else TRACER_RADIUS
        density = LOWER_DENSITY if lower else TRACER_DENSITY
        body = utils.sphere((x, y, z + Z_OFFSET), radius,
                            material=mats["lower" if lower else "tracer"],
                            mask=MASK_LOWER if lower else MASK_TRACER,
                            fixed=lower and FROZEN)
        body.state.mass = density * 4.0 / 3.0 * math.pi * radius ** 3
        body.state.vel = (0.0, 0.0, INITIAL_VZ)
        if O.bodies.append(body) != i:
            raise RuntimeError("sphere %d did not get YADE id %d" % (i, i))


def add_kinematic(body):
    """Appends a wall body with the large mass that makes m_eff the sphere's mass."""
    body.state.mass = WALL_MASS
    return O.bodies.append(body)


def add_plane(height, mask, mat):
    """A horizontal plane at `height` above the plate: an infinite Wall in a closed cell, a
    tiling of facets (each under half the period) in a periodic one."""
    z = plate_z(0.0) + height + Z_OFFSET
    if PERIODIC is None:
        return [add_kinematic(utils.wall(z, axis=2, sense=1, material=mat, mask=mask))]
    lx, ly = PERIODIC
    ids = []
    for i in range(PLANE_TILES):
        for j in range(PLANE_TILES):
            x0, x1 = i * lx / PLANE_TILES, (i + 1) * lx / PLANE_TILES
            y0, y1 = j * ly / PLANE_TILES, (j + 1) * ly / PLANE_TILES
            for tri in (((x0, y0), (x1, y0), (x1, y1)), ((x0, y0), (x1, y1), (x0, y1))):
                facet = utils.facet([(x, y, z) for x, y in tri], material=mat, mask=mask)
                ids.append(add_kinematic(facet))
    return ids


def add_side_wall(mat):
    """The cylinder as SIDE_FACES flat faces tangent to the circle of radius CELL_RADIUS.
    Each face is one tall triangle, twice the face width at its base, so that its width is
    at least the face width up to WALL_HEIGHT above its base: no shared edges inside the band.
    The faces are not moved (MASK_SIDE), so the base is a lower radius below the plate's
    lowest position: every sphere stays inside the band whatever the phase."""
    half_width = CELL_RADIUS * math.tan(math.pi / SIDE_FACES)
    z0 = -AMPLITUDE - LOWER_RADIUS + Z_OFFSET
    ids = []
    for k in range(SIDE_FACES):
        a = 2.0 * math.pi * k / SIDE_FACES
        cx, cy = CELL_RADIUS * math.cos(a), CELL_RADIUS * math.sin(a)
        tx, ty = -math.sin(a), math.cos(a)
        base = 2.0 * half_width
        vertices = [(cx - base * tx, cy - base * ty, z0), (cx + base * tx, cy + base * ty, z0),
                    (cx, cy, z0 + 2.0 * WALL_HEIGHT)]
        ids.append(add_kinematic(utils.facet(vertices, material=mat, mask=MASK_SIDE)))
    return ids


def build():
    """Bodies and engines; returns the id of the plate body used as the frame reference."""
    O.dt = DT
    if PERIODIC is not None:
        O.periodic = True
        O.cell.setBox(PERIODIC[0], PERIODIC[1], CELL_HEIGHT)
    mats = make_materials()
    add_spheres(mats)
    plate = add_plane(0.0, MASK_PLATE, mats["plate"])
    moving = list(plate)
    if CELL_RADIUS is not None:
        moving += add_side_wall(mats["wall"])
    if FLOOR_OFFSET is not None:
        moving += add_plane(FLOOR_OFFSET, MASK_FLOOR, mats["floor"])
    if FROZEN:
        moving += list(range(N_LOWER))
    O.engines = [
        ForceResetter(),
        InsertionSortCollider([Bo1_Sphere_Aabb(), Bo1_Facet_Aabb(), Bo1_Wall_Aabb()],
                              verletDist=VERLET_DIST, avoidSelfInteractionMask=AVOID_SELF),
        InteractionLoop(
            [Ig2_Sphere_Sphere_ScGeom(), Ig2_Facet_Sphere_ScGeom(), Ig2_Wall_Sphere_ScGeom()],
            [Ip2_ViscElMat_ViscElMat_ViscElPhys(
                tc=match_maker(mats, 2), en=match_maker(mats, 3), et=match_maker(mats, 4),
                frictAngle=match_maker(mats, 5))],
            [Law2_ScGeom_ViscElPhys_Basic()]),
        # v = -A w sin(w t + fi) evaluated at mid-step (t + dt/2): z = A sin(w t + phase).
        HarmonicMotionEngine(A=(0, 0, AMPLITUDE), f=(0, 0, FREQUENCY),
                             fi=(0, 0, PHASE - math.pi / 2 + OMEGA * DT / 2), ids=moving),
        NewtonIntegrator(damping=0.0, gravity=(0, 0, -GRAVITY), mask=NEWTON_MASK),
    ]
    return plate[0]


def record(out):
    """One camera frame: a row per particle, positions (m) and velocities (m/s). In the plate
    frame z and vz are relative to the plate: z_p(t), and the mid-step velocity the drive gives
    it (the same leapfrog time as the spheres' velocities)."""
    z_ref, vz_ref = Z_OFFSET, 0.0
    if PLATE_FRAME:
        z_ref, vz_ref = Z_OFFSET + plate_z(O.time), plate_vz(O.time - DT / 2)
    rows = []
    for i in range(len(POSITIONS)):
        state = O.bodies[i].state
        p, v = state.pos, state.vel
        rows.append("%d,%.17g,%d,%.17g,%.17g,%.17g,%.17g,%.17g,%.17g" % (
            O.iter, O.time, i, p[0], p[1], p[2] - z_ref, v[0], v[1], v[2] - vz_ref))
    out.write("\n".join(rows) + "\n")


def main():
    started = time.time()
    plate = build()
    if UNRECORDED_STEPS > 0:
        O.run(UNRECORDED_STEPS, True)
    with open(FRAMES_FILE, "w") as out:
        out.write("step,time,id,x,y,z,vx,vy,vz\n")
        sample_started, sample_first = time.time(), O.iter
        record(out)
        for _ in range(SAMPLE_INTERVALS):
            O.run(FRAME_STRIDE, True)
            record(out)
        sample_wall = time.time() - sample_started
    plate_error = O.bodies[plate].state.pos[2] - Z_OFFSET - plate_z(O.time)
    print("BILAYER_TIMING sample_wall_s=%.6f sample_steps=%d total_wall_s=%.6f total_steps=%d"
          % (sample_wall, O.iter - sample_first, time.time() - started, O.iter))
    print("BILAYER_DONE frames=%d plate_error_m=%.3e" % (SAMPLE_INTERVALS + 1, plate_error))
    sys.stdout.flush()


main()
sys.exit(0)
