//! Contact forces of one step: sphere pairs, then walls (plate, side wall, virtual floor).
//!
//! Sign conventions: for a pair (i, j) the unit normal n points from j to i, the overlap is
//! delta = r_i + r_j - |x_i - x_j| > 0 in contact, and the relative velocity of the contact
//! points is v_rel = v_i - v_j - (a_i w_i + a_j w_j) x n with lever arms a = r - delta/2; the
//! force on i is F = F_n n + F_t, on j it is -F, and both torques are -a n x F_t. A wall is
//! body j with infinite mass, lever arm 0 and the wall's velocity.

use super::boundary::Boundary;
use super::neighbours::NeighbourList;
use super::state::{Particles, TRACER};
use super::vec3::{add, axpy, cross, dot, scale, sub, V3};
use super::walls::PlateState;
use crate::contact::normal::NormalLaw;
use crate::contact::tangential::TangentialLaw;
use crate::contact::PairParams;

/// Coefficients of one kind of contact as the force loop reads them (SI).
#[derive(Debug, Clone, Copy, Default)]
pub struct Coefficients {
    /// k_n (N/m).
    pub kn: f64,
    /// gamma_n (N s/m).
    pub gamma_n: f64,
    /// k_t (N/m).
    pub kt: f64,
    /// gamma_t (N s/m).
    pub gamma_t: f64,
    /// mu.
    pub mu: f64,
    /// Effective mass m_eff (kg).
    pub m_eff: f64,
}

impl Coefficients {
    /// The coefficients law `N` uses at step `dt` (s) for a pair's physical parameters; the
    /// tangential ones keep their ratios to the normal ones.
    pub fn for_step<N: NormalLaw>(p: &PairParams, dt: f64) -> Self {
        let (kn, gamma_n) = N::step_coefficients(p.kn, p.gamma_n, p.m_eff, dt);
        let kt = if p.kn > 0.0 { p.kt * kn / p.kn } else { p.kt };
        let gamma_t = if p.gamma_n > 0.0 {
            p.gamma_t * gamma_n / p.gamma_n
        } else {
            p.gamma_t
        };
        Coefficients {
            kn,
            gamma_n,
            kt,
            gamma_t,
            mu: p.mu,
            m_eff: p.m_eff,
        }
    }
}

/// Every coefficient the loop needs, indexed by species.
#[derive(Debug, Clone, Copy)]
pub struct ForceParams {
    /// Sphere pairs by species_i + species_j: [lower-lower, lower-tracer].
    pub pair: [Coefficients; 2],
    /// Plate contacts by species.
    pub plate: [Coefficients; 2],
    /// Side-wall contacts by species.
    pub side: [Coefficients; 2],
    /// Tracer-floor contact and the floor's height above the plate (m), if enabled.
    pub floor: Option<(Coefficients, f64)>,
}

/// Tangential history of each particle's wall contacts (m).
#[derive(Debug, Clone)]
pub struct WallHistory {
    /// With the plate.
    pub plate: Vec<V3>,
    /// With the side wall.
    pub side: Vec<V3>,
    /// With the virtual floor.
    pub floor: Vec<V3>,
}

impl WallHistory {
    /// Zero history for `n` particles.
    pub fn new(n: usize) -> Self {
        WallHistory {
            plate: vec![[0.0; 3]; n],
            side: vec![[0.0; 3]; n],
            floor: vec![[0.0; 3]; n],
        }
    }
}

/// The first overlap beyond the physical bound, kept to report a blow-up.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct OverlapFault {
    /// Particle (scene order).
    pub particle: usize,
    /// The other particle, or None for a wall.
    pub other: Option<usize>,
    /// Overlap / radius of `particle`.
    pub ratio: f64,
}

/// What the loop observed: the largest overlap and the first fault.
#[derive(Debug, Clone, Copy, Default)]
pub struct Diagnostics {
    /// Largest overlap / smaller radius seen so far.
    pub max_overlap_ratio: f64,
    /// Overlap / radius beyond which a contact is a blow-up.
    pub overlap_limit: f64,
    /// The first contact past the limit.
    pub fault: Option<OverlapFault>,
}

/// Force on body 1 and its tangential part, from the normal, overlap and contact velocity.
#[inline(always)]
fn contact<N: NormalLaw, T: TangentialLaw>(
    c: &Coefficients,
    n: V3,
    delta: f64,
    v_rel: V3,
    xi: &mut V3,
    dt: f64,
) -> (V3, V3) {
    let vn = dot(v_rel, n);
    let f_n = N::force(c.kn, c.gamma_n, c.m_eff, delta, -vn, dt);
    let mut f = scale(n, f_n);
    if !T::ACTIVE {
        return (f, [0.0; 3]);
    }
    let v_t = sub(v_rel, scale(n, vn));
    let f_t = T::force(c.kt, c.gamma_t, c.mu, f_n, c.m_eff, n, v_t, xi, dt);
    f = add(f, f_t);
    (f, f_t)
}

/// Zeroes and accumulates all contact forces and torques of the mobile particles.
#[allow(clippy::too_many_arguments)]
pub fn compute<N: NormalLaw, T: TangentialLaw, B: Boundary>(
    p: &mut Particles,
    list: &mut NeighbourList,
    walls: &mut WallHistory,
    params: &ForceParams,
    boundary: &B,
    plate: PlateState,
    dt: f64,
    diag: &mut Diagnostics,
) {
    for i in p.mobile() {
        p.force[i] = [0.0; 3];
        p.torque[i] = [0.0; 3];
    }
    mobile_pairs::<N, T, B>(p, list, params, boundary, dt, diag);
    frozen_pairs::<N, T, B>(p, list, params, boundary, plate, dt, diag);
    wall_contacts::<N, T, B>(p, walls, params, boundary, plate, dt, diag);
}

/// Unit normal (from j to i) and overlap (m) of spheres at separation `d` (m) whose radii sum
/// to `contact` (m), if they are within `lookahead` (m) of touching.
#[inline(always)]
fn sphere_overlap(d: V3, contact: f64, lookahead: f64) -> Option<(V3, f64)> {
    let dist2 = dot(d, d);
    let reach = contact + lookahead;
    if dist2 >= reach * reach {
        return None;
    }
    let dist = dist2.sqrt();
    Some((scale(d, 1.0 / dist), contact - dist))
}

#[inline(always)]
fn check_overlap(diag: &mut Diagnostics, delta: f64, radius: f64, i: usize, other: Option<usize>) {
    if delta <= 0.0 {
        return;
    }
    let ratio = delta / radius;
    diag.max_overlap_ratio = diag.max_overlap_ratio.max(ratio);
    if ratio > diag.overlap_limit && diag.fault.is_none() {
        diag.fault = Some(OverlapFault {
            particle: i,
            other,
            ratio,
        });
    }
}

fn mobile_pairs<N: NormalLaw, T: TangentialLaw, B: Boundary>(
    p: &mut Particles,
    list: &mut NeighbourList,
    params: &ForceParams,
    boundary: &B,
    dt: f64,
    diag: &mut Diagnostics,
) {
    let lookahead = N::lookahead(dt);
    for (&(i, j), xi) in list.pairs.iter().zip(list.pair_history.iter_mut()) {
        let (i, j) = (i as usize, j as usize);
        let d = boundary.separation(sub(p.pos[i], p.pos[j]));
        let (ri, rj) = (p.radius[i], p.radius[j]);
        let Some((n, delta)) = sphere_overlap(d, ri + rj, lookahead) else {
            *xi = [0.0; 3];
            continue;
        };
        check_overlap(diag, delta, ri.min(rj), i, Some(j));
        let mut v_rel = sub(p.vel[i], p.vel[j]);
        let (ai, aj) = (ri - 0.5 * delta, rj - 0.5 * delta);
        if T::ACTIVE {
            let spin = add(scale(p.omega[i], ai), scale(p.omega[j], aj));
            v_rel = sub(v_rel, cross(spin, n));
        }
        let c = &params.pair[(p.species[i] + p.species[j]) as usize];
        let (f, f_t) = contact::<N, T>(c, n, delta, v_rel, xi, dt);
        axpy(&mut p.force[i], 1.0, f);
        axpy(&mut p.force[j], -1.0, f);
        if T::ACTIVE {
            let arm = cross(n, f_t);
            axpy(&mut p.torque[i], -ai, arm);
            axpy(&mut p.torque[j], -aj, arm);
        }
    }
}

#[allow(clippy::too_many_arguments)]
fn frozen_pairs<N: NormalLaw, T: TangentialLaw, B: Boundary>(
    p: &mut Particles,
    list: &mut NeighbourList,
    params: &ForceParams,
    boundary: &B,
    plate: PlateState,
    dt: f64,
    diag: &mut Diagnostics,
) {
    let lookahead = N::lookahead(dt);
    for (&(i, j), xi) in list.frozen_pairs.iter().zip(list.frozen_history.iter_mut()) {
        let (i, j) = (i as usize, j as usize);
        let mut d = sub(p.pos[i], p.pos[j]);
        d[2] -= plate.z;
        let d = boundary.separation(d);
        let (ri, rj) = (p.radius[i], p.radius[j]);
        let Some((n, delta)) = sphere_overlap(d, ri + rj, lookahead) else {
            *xi = [0.0; 3];
            continue;
        };
        check_overlap(diag, delta, ri.min(rj), i, Some(j));
        let ai = ri - 0.5 * delta;
        let mut v_rel = sub(p.vel[i], [0.0, 0.0, plate.vz]);
        if T::ACTIVE {
            v_rel = sub(v_rel, cross(scale(p.omega[i], ai), n));
        }
        let c = &params.pair[(p.species[i] + p.species[j]) as usize];
        let (f, f_t) = contact::<N, T>(c, n, delta, v_rel, xi, dt);
        axpy(&mut p.force[i], 1.0, f);
        if T::ACTIVE {
            axpy(&mut p.torque[i], -ai, cross(n, f_t));
        }
    }
}

/// A sphere against an immovable surface moving at `wall_v` with unit normal `n` into the
/// sphere; lever arm r - delta.
#[allow(clippy::too_many_arguments)]
#[inline(always)]
fn wall_contact<N: NormalLaw, T: TangentialLaw>(
    p: &mut Particles,
    i: usize,
    c: &Coefficients,
    n: V3,
    delta: f64,
    wall_v: V3,
    xi: &mut V3,
    dt: f64,
) {
    let arm = p.radius[i] - delta;
    let mut v_rel = sub(p.vel[i], wall_v);
    if T::ACTIVE {
        v_rel = sub(v_rel, cross(scale(p.omega[i], arm), n));
    }
    let (f, f_t) = contact::<N, T>(c, n, delta, v_rel, xi, dt);
    axpy(&mut p.force[i], 1.0, f);
    if T::ACTIVE {
        axpy(&mut p.torque[i], -arm, cross(n, f_t));
    }
}

#[allow(clippy::too_many_arguments)]
fn wall_contacts<N: NormalLaw, T: TangentialLaw, B: Boundary>(
    p: &mut Particles,
    walls: &mut WallHistory,
    params: &ForceParams,
    boundary: &B,
    plate: PlateState,
    dt: f64,
    diag: &mut Diagnostics,
) {
    let lookahead = N::lookahead(dt);
    let wall_v = [0.0, 0.0, plate.vz];
    let up = [0.0, 0.0, 1.0];
    for i in p.mobile() {
        let r = p.radius[i];
        let s = p.species[i] as usize;
        let delta = r - (p.pos[i][2] - plate.z);
        if delta > -lookahead {
            check_overlap(diag, delta, r, i, None);
            let xi = &mut walls.plate[i];
            wall_contact::<N, T>(p, i, &params.plate[s], up, delta, wall_v, xi, dt);
        } else if T::ACTIVE {
            walls.plate[i] = [0.0; 3];
        }
        if B::HAS_SIDE_WALL {
            let [x, y, _] = p.pos[i];
            let rho2 = x * x + y * y;
            let clear = boundary.wall_radius() - r - lookahead;
            if clear > 0.0 && rho2 <= clear * clear {
                if T::ACTIVE {
                    walls.side[i] = [0.0; 3];
                }
                continue;
            }
            let rho = rho2.sqrt();
            let delta = rho + r - boundary.wall_radius();
            if delta > -lookahead && rho > 0.0 {
                check_overlap(diag, delta, r, i, None);
                let n = [-x / rho, -y / rho, 0.0];
                let xi = &mut walls.side[i];
                wall_contact::<N, T>(p, i, &params.side[s], n, delta, wall_v, xi, dt);
            } else if T::ACTIVE {
                walls.side[i] = [0.0; 3];
            }
        }
    }
    if let Some((c, height)) = &params.floor {
        floor_contacts::<N, T>(p, walls, c, *height, plate, dt, diag);
    }
}

/// The virtual floor, felt by tracers only, at `height` (m) above the plate.
fn floor_contacts<N: NormalLaw, T: TangentialLaw>(
    p: &mut Particles,
    walls: &mut WallHistory,
    c: &Coefficients,
    height: f64,
    plate: PlateState,
    dt: f64,
    diag: &mut Diagnostics,
) {
    let lookahead = N::lookahead(dt);
    let wall_v = [0.0, 0.0, plate.vz];
    // Tracers follow the lower spheres, so the search from the end stops at the first lower.
    for i in p.mobile().rev() {
        if p.species[i] != TRACER {
            break;
        }
        let delta = p.radius[i] - (p.pos[i][2] - plate.z - height);
        if delta > -lookahead {
            check_overlap(diag, delta, p.radius[i], i, None);
            let xi = &mut walls.floor[i];
            wall_contact::<N, T>(p, i, c, [0.0, 0.0, 1.0], delta, wall_v, xi, dt);
        } else if T::ACTIVE {
            walls.floor[i] = [0.0; 3];
        }
    }
}
