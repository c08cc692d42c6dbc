//! Velocity Verlet in the kick-drift-kick form LAMMPS and LIGGGHTS use (`fix nve/sphere`):
//!   v += dt/2 (F/m + g);  w += dt/2 T/I;  x += dt v;  forces(x, v);  v += dt/2 (F/m + g); ...
//! The velocity-dependent dashpot therefore sees the half-step velocity, as in those codes.
//! Between two steps whose state is not looked at, the closing half kick of one step and the
//! opening half kick of the next are fused into one kick of dt (same force, same gravity).

use super::boundary::Boundary;
use super::state::Particles;
use super::vec3::{axpy, norm2};

/// What a kick saw: the largest speed squared, and whether some speed left the bound.
#[derive(Debug, Clone, Copy)]
pub struct KickReport {
    /// Largest |v|^2 of a mobile particle after the kick (m^2/s^2).
    pub max_speed2: f64,
    /// True when some speed is NaN or not below the bound.
    pub runaway: bool,
}

/// Kicks the mobile particles over `dt_kick` (s): velocities by F/m + gravity `gravity_z`
/// (m/s^2) along z, and, when `rotate` (a constant after inlining), angular velocities by T/I. Speeds are checked against
/// `v_max` (m/s).
#[inline(always)]
pub fn kick(
    p: &mut Particles,
    dt_kick: f64,
    gravity_z: f64,
    v_max: f64,
    rotate: bool,
) -> KickReport {
    let m = p.first_mobile;
    let limit = v_max * v_max;
    let mut max_speed2 = 0.0f64;
    let mut runaway = false;
    let g = dt_kick * gravity_z;
    for ((v, f), &inv_m) in p.vel[m..]
        .iter_mut()
        .zip(&p.force[m..])
        .zip(&p.inv_mass[m..])
    {
        let a = inv_m * dt_kick;
        v[0] += a * f[0];
        v[1] += a * f[1];
        v[2] += a * f[2] + g;
        let v2 = norm2(*v);
        // Written so that a NaN speed counts as a runaway.
        #[allow(clippy::neg_cmp_op_on_partial_ord)]
        let outside = !(v2 < limit);
        runaway |= outside;
        max_speed2 = max_speed2.max(v2);
    }
    if rotate {
        for ((w, t), &inv_i) in p.omega[m..]
            .iter_mut()
            .zip(&p.torque[m..])
            .zip(&p.inv_inertia[m..])
        {
            axpy(w, inv_i * dt_kick, *t);
        }
    }
    KickReport {
        max_speed2,
        runaway,
    }
}

/// Moves the mobile particles over `dt` (s) and wraps them into the cell.
#[inline(always)]
pub fn drift<B: Boundary>(p: &mut Particles, dt: f64, boundary: &B) {
    let m = p.first_mobile;
    for (x, v) in p.pos[m..].iter_mut().zip(&p.vel[m..]) {
        axpy(x, dt, *v);
        boundary.wrap(x);
    }
}

/// The first mobile particle whose speed is NaN or not below `v_max` (m/s).
pub fn runaway_particle(p: &Particles, v_max: f64) -> Option<usize> {
    let limit = v_max * v_max;
    #[allow(clippy::neg_cmp_op_on_partial_ord)] // a NaN speed is a runaway
    p.mobile().find(|&i| !(norm2(p.vel[i]) < limit))
}
