

def add_clumps():
    """Joins lower spheres 2k, 2k + 1 into clump k, appended after the tracer. The clump is
    what NewtonIntegrator moves (MOVE_SPHERE; its members are moved with it), starting at the
    members' velocity with no angular momentum: an aspherical clump is turned from
    state.angMom, not angVel (docs/dimers.md 1.2)."""
    for k in range(N_LOWER // 2):
        clump = O.bodies[O.bodies.clump([2 * k, 2 * k + 1])]
        clump.groupMask = MOVE_SPHERE
        clump.state.vel = (0.0, 0.0, INITIAL_VZ)
        clump.state.angMom = (0.0, 0.0, 0.0)
