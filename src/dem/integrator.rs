//! Velocity Verlet in the kick-drift-kick form LAMMPS and LIGGGHTS use (`fix nve/sphere`):
//!   v += dt/2 (F/m + g);  w += dt/2 T/I;  x += dt v;  forces(x, v);  v += dt/2 (F/m + g); ...
//! The velocity-dependent dashpot therefore sees the half-step velocity, as in those codes.
//! Between two steps whose state is not looked at, the closing half kick of one step and the
//! opening half kick of the next are fused into one kick of dt (same force, same gravity), and
//! that kick is fused with the wall contacts before it and the drift after it: one pass over
//! the particles per step besides the pair loop ([`walls_and_kick`]).

use super::boundary::Boundary;
use super::forces::{wall_contacts, Diagnostics, ForceParams, Load, Sphere, WallHistory, WallSlot};
use super::state::Particles;
use super::walls::PlateState;
use crate::contact::normal::NormalLaw;
use crate::contact::tangential::TangentialLaw;
use nalgebra::Vector3;

/// What a kick saw: the largest speed squared, and whether some speed left the bound.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct KickReport {
    /// Largest |v|^2 of a mobile particle after the kick (m^2/s^2).
    pub max_speed2: f64,
    /// True when some speed is NaN or not below the bound.
    pub runaway: bool,
}

impl KickReport {
    /// The report of two kicks together.
    pub fn merged(self, other: KickReport) -> KickReport {
        KickReport {
            max_speed2: self.max_speed2.max(other.max_speed2),
            runaway: self.runaway || other.runaway,
        }
    }
}

/// The largest speed and the runaway test of a kick, accumulated particle by particle.
#[derive(Debug, Clone, Copy)]
struct SpeedWatch {
    limit2: f64,
    report: KickReport,
}

impl SpeedWatch {
    fn new(v_max: f64) -> Self {
        SpeedWatch {
            limit2: v_max * v_max,
            report: KickReport {
                max_speed2: 0.0,
                runaway: false,
            },
        }
    }

    #[inline(always)]
    fn see(&mut self, v: &Vector3<f64>) {
        let v2 = v.norm_squared();
        // Written so that a NaN speed counts as a runaway.
        #[allow(clippy::neg_cmp_op_on_partial_ord)]
        let outside = !(v2 < self.limit2);
        self.report.runaway |= outside;
        // A plain compare (one maxsd), not f64::max, whose NaN handling lengthens the chain
        // carried from particle to particle; a NaN speed is caught as a runaway above.
        if v2 > self.report.max_speed2 {
            self.report.max_speed2 = v2;
        }
    }
}

/// One particle's kick over `dt_kick` (s): v += dt_kick (F/m) + dt_kick g_z along z (`g` is
/// dt_kick g_z, m/s), and, when `rotate` (a constant after inlining), w += dt_kick T/I.
#[allow(clippy::too_many_arguments)]
#[inline(always)]
fn kick_one(
    v: &mut Vector3<f64>,
    w: &mut Vector3<f64>,
    load: &Load,
    inv_m: f64,
    inv_i: f64,
    dt_kick: f64,
    g: f64,
    rotate: bool,
) {
    let (f, a) = (&load.force, inv_m * dt_kick);
    v.x += a * f.x;
    v.y += a * f.y;
    v.z += a * f.z + g;
    if rotate {
        *w += load.torque * (inv_i * dt_kick);
    }
}

/// The opening half kick of a run of steps fused with the first drift: each mobile particle is
/// kicked over `dt_kick` (s) by the force and torque the last step left (gravity `gravity_z`
/// (m/s^2) along z; rotation when `rotate`), moved over `dt` (s) and wrapped, and its force and
/// torque are zeroed for the next step's pairs. Speeds are checked against `v_max` (m/s).
/// `spheres` are the mobile particles stepped: all of them (`first_mobile..n`) for plain
/// Verlet, the awake ones in closed-form free flight ([`super::free_flight`]).
#[allow(clippy::too_many_arguments)]
pub fn kick_and_drift<B: Boundary, I: IntoIterator<Item = usize>>(
    p: &mut Particles,
    spheres: I,
    dt_kick: f64,
    dt: f64,
    gravity_z: f64,
    v_max: f64,
    rotate: bool,
    boundary: &B,
) -> KickReport {
    let mut watch = SpeedWatch::new(v_max);
    let g = dt_kick * gravity_z;
    // Every array sliced to the same length n, so the indexing below carries no bounds check.
    let n = p.pos.len();
    let (pos, vel, omega) = (&mut p.pos[..n], &mut p.vel[..n], &mut p.omega[..n]);
    let (force, torque) = (&mut p.force[..n], &mut p.torque[..n]);
    let (inv_mass, inv_inertia) = (&p.inv_mass[..n], &p.inv_inertia[..n]);
    for i in spheres {
        // One check that lets every index below go unchecked.
        assert!(i < n, "sphere {i} of {n}");
        let load = Load {
            force: force[i],
            torque: torque[i],
        };
        // Kicked and moved in registers and stored once: reading back a vector just stored
        // in parts would stall on store forwarding.
        let (mut v, mut w, mut x) = (vel[i], omega[i], pos[i]);
        kick_one(
            &mut v,
            &mut w,
            &load,
            inv_mass[i],
            inv_inertia[i],
            dt_kick,
            g,
            rotate,
        );
        watch.see(&v);
        x += v * dt;
        boundary.wrap(&mut x);
        (vel[i], omega[i], pos[i]) = (v, w, x);
        force[i] = Vector3::zeros();
        torque[i] = Vector3::zeros();
    }
    watch.report
}

/// What the per-particle pass does after adding the wall contacts to the pair forces.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Pass {
    /// Keep the total force and torque (the initial state of a run).
    WallsOnly,
    /// Kick, keep the total force and torque for the next opening kick (the closing half kick).
    Close,
    /// Kick, drift and zero the force and torque for the next step (between two steps).
    Continue,
}

/// One pass over the mobile particles: each one's wall contacts (plate, side wall, floor) are
/// added to the pair force and torque of the step, then, as `pass` says, it is kicked over
/// `dt_kick` (s) (gravity `plate.gravity_z`), drifted over `dt` (s) and its force zeroed.
/// Speeds are checked against `v_max` (m/s). Fusing the walls with the kick reads each
/// particle once per step instead of four times. `spheres` as in [`kick_and_drift`].
#[allow(clippy::too_many_arguments)]
#[inline(always)]
pub fn walls_and_kick<
    N: NormalLaw,
    T: TangentialLaw,
    B: Boundary,
    I: IntoIterator<Item = usize>,
>(
    p: &mut Particles,
    spheres: I,
    walls: &mut WallHistory,
    params: &ForceParams<N, T>,
    boundary: &B,
    plate: PlateState,
    (dt_kick, dt): (f64, f64),
    v_max: f64,
    diag: &mut Diagnostics,
    pass: Pass,
) -> KickReport {
    let mut watch = SpeedWatch::new(v_max);
    let g = dt_kick * plate.gravity_z;
    // Every array sliced to the same length n, so the indexing below carries no bounds check.
    let n = p.pos.len();
    let (pos, vel, omega) = (&mut p.pos[..n], &mut p.vel[..n], &mut p.omega[..n]);
    let (force, torque) = (&mut p.force[..n], &mut p.torque[..n]);
    let (radius, species) = (&p.radius[..n], &p.species[..n]);
    let (inv_mass, inv_inertia) = (&p.inv_mass[..n], &p.inv_inertia[..n]);
    let (plate_xi, side_xi) = (&mut walls.plate[..n], &mut walls.side[..n]);
    let floor_xi = &mut walls.floor[..n];
    let faces_xi = &mut walls.faces[..];
    for i in spheres {
        // One check that lets every index below go unchecked.
        assert!(i < n, "sphere {i} of {n}");
        let sphere = Sphere {
            index: i,
            pos: pos[i],
            vel: vel[i],
            omega: omega[i],
            radius: radius[i],
            species: species[i],
        };
        let mut load = Load {
            force: force[i],
            torque: torque[i],
        };
        let mut slot = WallSlot {
            plate: &mut plate_xi[i],
            side: &mut side_xi[i],
            floor: &mut floor_xi[i],
            faces: faces_xi.get_mut(i),
        };
        wall_contacts::<N, T, B>(
            &sphere, &mut slot, params, boundary, plate, dt, diag, &mut load,
        );
        if pass == Pass::WallsOnly {
            force[i] = load.force;
            torque[i] = load.torque;
            continue;
        }
        // Kicked and moved in registers and stored once: reading back a vector just stored
        // in parts would stall on store forwarding.
        let (mut v, mut w, mut x) = (sphere.vel, sphere.omega, sphere.pos);
        let (inv_m, inv_i) = (inv_mass[i], inv_inertia[i]);
        kick_one(&mut v, &mut w, &load, inv_m, inv_i, dt_kick, g, T::ACTIVE);
        watch.see(&v);
        if pass == Pass::Close {
            force[i] = load.force;
            torque[i] = load.torque;
        } else {
            x += v * dt;
            boundary.wrap(&mut x);
            force[i] = Vector3::zeros();
            torque[i] = Vector3::zeros();
        }
        (vel[i], omega[i], pos[i]) = (v, w, x);
    }
    watch.report
}

/// The first mobile particle whose speed is NaN or not below `v_max` (m/s).
pub fn runaway_particle(p: &Particles, v_max: f64) -> Option<usize> {
    let limit = v_max * v_max;
    #[allow(clippy::neg_cmp_op_on_partial_ord)] // a NaN speed is a runaway
    p.mobile().find(|&i| !(p.vel[i].norm_squared() < limit))
}
