//! Velocity Verlet in the kick-drift-kick form LAMMPS and LIGGGHTS use (`fix nve/sphere`):
//!   v += dt/2 (F/m + g);  w += dt/2 T/I;  x += dt v;  forces(x, v);  v += dt/2 (F/m + g); ...
//! The velocity-dependent dashpot therefore sees the half-step velocity, as in those codes.

use super::boundary::Boundary;
use super::state::Particles;
use super::vec3::{axpy, norm2};

/// Half a kick to the mobile particles: gravity `gravity_z` (m/s^2) plus the stored forces
/// and, when `rotate`, torques, over `half_dt` (s).
#[inline]
pub fn half_kick(p: &mut Particles, half_dt: f64, gravity_z: f64, rotate: bool) {
    for i in p.mobile() {
        let a = p.inv_mass[i] * half_dt;
        axpy(&mut p.vel[i], a, p.force[i]);
        p.vel[i][2] += half_dt * gravity_z;
        if rotate {
            let b = p.inv_inertia[i] * half_dt;
            axpy(&mut p.omega[i], b, p.torque[i]);
        }
    }
}

/// Moves the mobile particles over `dt` (s) and wraps them into the cell.
#[inline]
pub fn drift<B: Boundary>(p: &mut Particles, dt: f64, boundary: &B) {
    for i in p.mobile() {
        let v = p.vel[i];
        axpy(&mut p.pos[i], dt, v);
        boundary.wrap(&mut p.pos[i]);
    }
}

/// The second half kick, which also watches for a blow-up: returns the first mobile particle
/// whose new speed is not finite and below `v_max` (m/s). (A non-finite spin or position
/// reaches the velocity within a step through the contact forces.)
#[inline]
pub fn closing_kick(
    p: &mut Particles,
    half_dt: f64,
    gravity_z: f64,
    rotate: bool,
    v_max: f64,
) -> Option<usize> {
    half_kick(p, half_dt, gravity_z, rotate);
    let limit = v_max * v_max;
    p.mobile().find(|&i| !(norm2(p.vel[i]) < limit))
}
