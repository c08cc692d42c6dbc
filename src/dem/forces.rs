//! Contact forces of one step: sphere pairs, then walls (plate, side wall, virtual floor).
//!
//! Sign conventions: for a pair (i, j) the unit normal n points from j to i, the overlap is
//! delta = r_i + r_j - |x_i - x_j| > 0 in contact, and the relative velocity of the contact
//! points is v_rel = v_i - v_j - (a_i w_i + a_j w_j) x n with lever arms a = r - delta/2; the
//! force on i is F = F_n n + F_t, on j it is -F, and both torques are -a n x F_t. A wall is
//! body j with infinite mass, lever arm 0 and the wall's velocity.

use super::boundary::{Boundary, Circular, FaceContact};
use super::neighbours::{NeighbourList, PairList};
use super::state::Particles;
use super::walls::PlateState;
use crate::contact::normal::NormalLaw;
use crate::contact::tangential::TangentialLaw;
use crate::contact::{ContactGeom, ContactTable, LawParams, Surface};
use nalgebra::Vector3;

/// Every coefficient the loop needs, by species: laws `N` and `T`'s parameters for each pair
/// of species and for each species against each surface, laid out as the scene's
/// [`crate::contact::SpeciesTable`] says.
pub struct ForceParams<N: NormalLaw, T: TangentialLaw> {
    /// Sphere pairs at [a * n + b] for species a, b of n ([`crate::contact::SpeciesTable::pair_index`], the
    /// index [`super::neighbours::PairList::kind`] holds). A pair that cannot occur (two
    /// tracers in a scene with one) has zero coefficients.
    pub pair: Vec<LawParams<N, T>>,
    /// Plate contacts by species.
    pub plate: Vec<LawParams<N, T>>,
    /// Side-wall contacts by species.
    pub side: Vec<LawParams<N, T>>,
    /// Virtual-floor contacts by species; None for a species that does not feel the floor.
    pub floor: Vec<Option<LawParams<N, T>>>,
    /// The virtual floor's height above the plate (m), if enabled.
    pub floor_height: Option<f64>,
    /// Whether each species feels the virtual floor (`floor[s].is_some()`).
    pub feels_floor: Vec<bool>,
}

impl<N: NormalLaw, T: TangentialLaw> ForceParams<N, T> {
    /// The coefficients of every pair and surface contact of `table`'s species at step `dt`
    /// (s), the virtual floor at `floor_height` (m) above the plate if it is enabled.
    pub fn for_step(table: &ContactTable, floor_height: Option<f64>, dt: f64) -> Self {
        let species = table.species();
        let n = species.len() as u8;
        let law = |kind: Option<_>| {
            kind.map(|kind| LawParams::<N, T>::for_step(table.get(kind), dt))
                .unwrap_or_default()
        };
        let pair = (0..n)
            .flat_map(|a| (0..n).map(move |b| (a, b)))
            .map(|(a, b)| law(species.pair(a, b)))
            .collect();
        let surface = |surface| (0..n).map(|s| law(species.surface(s, surface))).collect();
        let floor: Vec<_> = (0..n)
            .map(|s| {
                let kind = species
                    .surface(s, Surface::Floor)
                    .filter(|_| floor_height.is_some());
                kind.map(|kind| LawParams::for_step(table.get(kind), dt))
            })
            .collect();
        ForceParams {
            pair,
            plate: surface(Surface::Plate),
            side: surface(Surface::SideWall),
            feels_floor: floor.iter().map(Option::is_some).collect(),
            floor,
            floor_height,
        }
    }
}

impl<N: NormalLaw, T: TangentialLaw> Clone for ForceParams<N, T> {
    fn clone(&self) -> Self {
        ForceParams {
            pair: self.pair.clone(),
            plate: self.plate.clone(),
            side: self.side.clone(),
            floor: self.floor.clone(),
            floor_height: self.floor_height,
            feels_floor: self.feels_floor.clone(),
        }
    }
}

/// Tangential history of each particle's wall contacts (m).
#[derive(Debug, Clone)]
pub struct WallHistory {
    /// With the plate.
    pub plate: Vec<Vector3<f64>>,
    /// With the side wall (an exact cylinder).
    pub side: Vec<Vector3<f64>>,
    /// With the virtual floor.
    pub floor: Vec<Vector3<f64>>,
    /// With the faces of a polygonal side wall; empty for an exact cylinder.
    pub faces: Vec<FaceSprings>,
}

/// No face: an empty slot of [`FaceSprings`].
pub const NO_FACE: u32 = u32::MAX;

/// The tangential springs of one sphere's contacts with the faces of a polygonal side wall:
/// up to [`FACE_SPRINGS`] faces at once, each (face index, history (m)), [`NO_FACE`] marking
/// a free slot.
pub type FaceSprings = [(u32, Vector3<f64>); FACE_SPRINGS];

/// Faces one sphere may touch at once with a kept history. Two touch near a corner; a third
/// needs an overlap beyond R (1 - cos(2 pi / N)) with the nearest, 15 um for R = 12.7 mm and
/// N = 128, some 30 times the overlap limit's scale of the paper's impacts. A contact beyond
/// the slots starts from zero history at every step.
pub const FACE_SPRINGS: usize = 4;

impl WallHistory {
    /// Zero history for `n` particles, with face springs when the side wall has `faces` > 0.
    pub fn new(n: usize, faces: u32) -> Self {
        let springs = if faces > 0 { n } else { 0 };
        WallHistory {
            plate: vec![Vector3::zeros(); n],
            side: vec![Vector3::zeros(); n],
            floor: vec![Vector3::zeros(); n],
            faces: vec![[(NO_FACE, Vector3::zeros()); FACE_SPRINGS]; springs],
        }
    }

    /// Moves the histories with their particles ([`Particles::reorder_mobile`]).
    pub fn reorder_mobile(&mut self, first_mobile: usize, order: &[u32]) {
        use super::state::reorder_tail;
        reorder_tail(&mut self.plate, first_mobile, order);
        reorder_tail(&mut self.side, first_mobile, order);
        reorder_tail(&mut self.floor, first_mobile, order);
        if !self.faces.is_empty() {
            reorder_tail(&mut self.faces, first_mobile, order);
        }
    }

    /// Zeroes particle `i`'s wall histories (every wall contact open).
    pub fn forget(&mut self, i: usize) {
        self.plate[i] = Vector3::zeros();
        self.side[i] = Vector3::zeros();
        self.floor[i] = Vector3::zeros();
        if let Some(springs) = self.faces.get_mut(i) {
            *springs = [(NO_FACE, Vector3::zeros()); FACE_SPRINGS];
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
    /// Sphere pairs evaluated so far: the listed pairs, summed over steps.
    pub pairs_evaluated: u64,
    /// Sphere-pair contacts so far: the listed pairs within touching (the look-ahead
    /// included) that produced a force, summed over steps.
    pub pair_contacts: u64,
}

/// Force on body 1 and its tangential part (N), from the contact `g` and the pair's
/// coefficients `c`.
#[inline(always)]
fn contact<N: NormalLaw, T: TangentialLaw>(
    c: &LawParams<N, T>,
    g: &ContactGeom,
    xi: &mut Vector3<f64>,
    dt: f64,
) -> (Vector3<f64>, Vector3<f64>) {
    let f_n = N::force(&c.normal, g, dt);
    let f = g.n * f_n;
    if !T::ACTIVE {
        return (f, Vector3::zeros());
    }
    let fraction = N::window_fraction(g, dt);
    let t = &c.tangential;
    let f_t = if fraction == 1.0 {
        T::force(t, g, f_n, xi, dt)
    } else if fraction > 0.0 {
        // The contact starts or ends inside the kick window (onset-resolved law): the
        // tangential law acts over the time in contact, fraction * dt, against the normal
        // force of that time, f_n / fraction, and its impulse is spread over the window like
        // the normal one's.
        T::force(t, g, f_n / fraction, xi, dt * fraction) * fraction
    } else {
        T::force(t, g, 0.0, xi, dt)
    };
    (f + f_t, f_t)
}

/// Accumulates the sphere-pair forces and torques of the step into `p.force` and `p.torque`
/// (which the previous pass left zero): mobile pairs, then mobile-frozen pairs. The walls are
/// added particle by particle in the kick ([`super::integrator::walls_and_kick`]).
/// `selection` indexes the pairs of the two lists to evaluate: None, every pair (plain
/// Verlet); the pairs whose spheres are stepped in closed-form free flight
/// ([`super::free_flight`]).
#[allow(clippy::too_many_arguments)]
pub fn pair_forces<N, T, B>(
    p: &mut Particles,
    list: &mut NeighbourList,
    selection: Option<(&[u32], &[u32])>,
    params: &ForceParams<N, T>,
    boundary: &B,
    plate: PlateState,
    dt: f64,
    diag: &mut Diagnostics,
) where
    N: NormalLaw,
    T: TangentialLaw,
    B: Boundary,
{
    let (mobile, frozen) = (&mut list.mobile, &mut list.frozen);
    match selection {
        None => {
            sphere_pairs::<N, T, B, false, false>(
                p,
                mobile,
                &[],
                params,
                boundary,
                plate,
                dt,
                diag,
            );
            sphere_pairs::<N, T, B, true, false>(p, frozen, &[], params, boundary, plate, dt, diag);
        }
        Some((m, f)) => {
            sphere_pairs::<N, T, B, false, true>(p, mobile, m, params, boundary, plate, dt, diag);
            sphere_pairs::<N, T, B, true, true>(p, frozen, f, params, boundary, plate, dt, diag);
        }
    }
}

/// Unit normal (from j to i) and overlap (m) of spheres at separation `d` (m) whose radii sum
/// to `contact` (m), if they are within `lookahead` (m) of touching.
#[inline(always)]
fn sphere_overlap(d: Vector3<f64>, contact: f64, lookahead: f64) -> Option<(Vector3<f64>, f64)> {
    let dist2 = d.dot(&d);
    let reach = contact + lookahead;
    if dist2 >= reach * reach {
        return None;
    }
    let dist = dist2.sqrt();
    Some((d * (1.0 / dist), contact - dist))
}

#[inline(always)]
fn check_overlap(diag: &mut Diagnostics, delta: f64, radius: f64, i: usize, other: Option<usize>) {
    // Most contacts overlap less than the largest overlap so far: a multiplication tells
    // (with a margin far wider than its rounding), and the division is left for the others.
    // The recorded maximum and the first fault are those of dividing every time.
    if delta <= 0.0 || delta * (1.0 + 1e-9) < diag.max_overlap_ratio * radius {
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

/// One list of sphere pairs. `FROZEN`: partner j is a kinematic sphere of the frozen layer,
/// stored plate-relative, moving with the plate (no force on it, no spin). Every particle
/// array is sliced to the same length and every pair array to the list's, so one bounds check
/// per index covers them all. `SELECTED`: only the pairs `selection` indexes are evaluated
/// (closed-form free flight); otherwise all, and `selection` is ignored.
#[allow(clippy::too_many_arguments)]
#[inline(never)]
fn sphere_pairs<N, T, B, const FROZEN: bool, const SELECTED: bool>(
    p: &mut Particles,
    list: &mut PairList,
    selection: &[u32],
    params: &ForceParams<N, T>,
    boundary: &B,
    plate: PlateState,
    dt: f64,
    diag: &mut Diagnostics,
) where
    N: NormalLaw,
    T: TangentialLaw,
    B: Boundary,
{
    let lookahead = N::lookahead(dt);
    let np = p.pos.len();
    let (pos, vel, omega, radius) = (&p.pos[..np], &p.vel[..np], &p.omega[..np], &p.radius[..np]);
    let (force, torque) = (&mut p.force[..np], &mut p.torque[..np]);
    let m = list.i.len();
    let (is, js, contacts, kinds) = (
        &list.i[..m],
        &list.j[..m],
        &list.contact[..m],
        &list.kind[..m],
    );
    let history = &mut list.history[..m];
    let plate_v = Vector3::new(0.0, 0.0, plate.vz);
    let mut touching = 0u64;
    // Without a selection k runs over 0..m, which the indexing knows to be in bounds.
    let count = if SELECTED { selection.len() } else { m };
    #[allow(clippy::needless_range_loop)] // one loop for both: the plain one must stay 0..m
    for n in 0..count {
        let k = if SELECTED { selection[n] as usize } else { n };
        let (i, j) = (is[k] as usize, js[k] as usize);
        let mut d = pos[i] - pos[j];
        if FROZEN {
            d.z -= plate.z;
        }
        let d = boundary.separation(d);
        let Some((n, delta)) = sphere_overlap(d, contacts[k], lookahead) else {
            if T::HISTORY {
                history[k] = Vector3::zeros();
            }
            continue;
        };
        touching += 1;
        let (ri, rj) = (radius[i], radius[j]);
        check_overlap(diag, delta, ri.min(rj), i, Some(j));
        let mut v_rel = vel[i] - if FROZEN { plate_v } else { vel[j] };
        let (ai, aj) = (ri - 0.5 * delta, rj - 0.5 * delta);
        if T::ACTIVE {
            let spin = if FROZEN {
                omega[i] * ai
            } else {
                omega[i] * ai + omega[j] * aj
            };
            v_rel -= spin.cross(&n);
        }
        let c = &params.pair[kinds[k] as usize];
        let g = ContactGeom::new(n, delta, v_rel);
        let (f, f_t) = contact::<N, T>(c, &g, &mut history[k], dt);
        force[i] += f;
        if !FROZEN {
            force[j] -= f;
        }
        if T::ACTIVE {
            let arm = n.cross(&f_t);
            torque[i] += arm * -ai;
            if !FROZEN {
                torque[j] += arm * -aj;
            }
        }
    }
    diag.pairs_evaluated += count as u64;
    diag.pair_contacts += touching;
}

/// A sphere against an immovable surface moving at `wall_v` with unit normal `n` into the
/// sphere; lever arm r - delta. Adds the force and torque on the sphere to `f` and `t`.
#[allow(clippy::too_many_arguments)]
#[inline(always)]
fn wall_contact<N: NormalLaw, T: TangentialLaw>(
    s: &Sphere,
    c: &LawParams<N, T>,
    n: Vector3<f64>,
    delta: f64,
    wall_v: Vector3<f64>,
    xi: &mut Vector3<f64>,
    dt: f64,
    load: &mut Load,
) {
    let arm = s.radius - delta;
    let mut v_rel = s.vel - wall_v;
    if T::ACTIVE {
        v_rel -= (s.omega * arm).cross(&n);
    }
    let (f, f_t) = contact::<N, T>(c, &ContactGeom::new(n, delta, v_rel), xi, dt);
    load.force += f;
    if T::ACTIVE {
        load.torque += n.cross(&f_t) * -arm;
    }
}

/// What the wall contacts read of one sphere.
#[derive(Debug, Clone, Copy)]
pub struct Sphere {
    /// Particle index (scene order).
    pub index: usize,
    /// Centre (m).
    pub pos: Vector3<f64>,
    /// Velocity (m/s).
    pub vel: Vector3<f64>,
    /// Angular velocity (rad/s).
    pub omega: Vector3<f64>,
    /// Radius (m).
    pub radius: f64,
    /// Species index.
    pub species: u8,
}

/// The force (N) and torque (N m) on one sphere, accumulated.
#[derive(Debug, Clone, Copy)]
pub struct Load {
    /// Force (N).
    pub force: Vector3<f64>,
    /// Torque (N m).
    pub torque: Vector3<f64>,
}

/// The wall contacts of one mobile sphere, added to `load` in a fixed order: plate, side wall
/// (a circular cell), virtual floor (the species that feel it, when enabled). A history is zeroed when its
/// contact is open.
#[allow(clippy::too_many_arguments)]
#[inline(always)]
pub fn wall_contacts<N: NormalLaw, T: TangentialLaw, B: Boundary>(
    s: &Sphere,
    walls: &mut WallSlot,
    params: &ForceParams<N, T>,
    boundary: &B,
    plate: PlateState,
    dt: f64,
    diag: &mut Diagnostics,
    load: &mut Load,
) {
    let lookahead = N::lookahead(dt);
    let wall_v = Vector3::new(0.0, 0.0, plate.vz);
    let r = s.radius;
    let kind = s.species as usize;
    let delta = r - (s.pos.z - plate.z);
    if delta > -lookahead {
        check_overlap(diag, delta, r, s.index, None);
        let c = &params.plate[kind];
        wall_contact::<N, T>(s, c, Vector3::z(), delta, wall_v, walls.plate, dt, load);
    } else if T::HISTORY {
        *walls.plate = Vector3::zeros();
    }
    if B::HAS_SIDE_WALL {
        match walls.faces.as_deref_mut() {
            Some(springs) if boundary.side_faces() > 0 => {
                let cell = Circular {
                    radius: boundary.wall_radius(),
                    faces: boundary.side_faces(),
                };
                polygon_wall::<N, T>(s, springs, params, &cell, wall_v, dt, diag, load);
            }
            _ => side_wall::<N, T, B>(s, walls.side, params, boundary, wall_v, dt, diag, load),
        }
    }
    if let (Some(height), Some(c)) = (params.floor_height, &params.floor[kind]) {
        let delta = r - (s.pos.z - plate.z - height);
        if delta > -lookahead {
            check_overlap(diag, delta, r, s.index, None);
            wall_contact::<N, T>(s, c, Vector3::z(), delta, wall_v, walls.floor, dt, load);
        } else if T::HISTORY {
            *walls.floor = Vector3::zeros();
        }
    }
}

/// The cylindrical side wall of a circular cell.
#[allow(clippy::too_many_arguments)]
#[inline(always)]
fn side_wall<N: NormalLaw, T: TangentialLaw, B: Boundary>(
    s: &Sphere,
    xi: &mut Vector3<f64>,
    params: &ForceParams<N, T>,
    boundary: &B,
    wall_v: Vector3<f64>,
    dt: f64,
    diag: &mut Diagnostics,
    load: &mut Load,
) {
    let lookahead = N::lookahead(dt);
    let r = s.radius;
    let (x, y) = (s.pos.x, s.pos.y);
    let rho2 = x * x + y * y;
    let clear = boundary.wall_radius() - r - lookahead;
    if clear > 0.0 && rho2 <= clear * clear {
        if T::HISTORY {
            *xi = Vector3::zeros();
        }
        return;
    }
    let rho = rho2.sqrt();
    let delta = rho + r - boundary.wall_radius();
    if delta > -lookahead && rho > 0.0 {
        check_overlap(diag, delta, r, s.index, None);
        let n = Vector3::new(-x / rho, -y / rho, 0.0);
        let c = &params.side[s.species as usize];
        wall_contact::<N, T>(s, c, n, delta, wall_v, xi, dt, load);
    } else if T::HISTORY {
        *xi = Vector3::zeros();
    }
}

/// The faces of a polygonal side wall ([`Circular::face_contacts`]), each a plane contact with
/// its own tangential spring in `springs`; the springs of faces no longer touched are freed.
#[allow(clippy::too_many_arguments)]
fn polygon_wall<N: NormalLaw, T: TangentialLaw>(
    s: &Sphere,
    springs: &mut FaceSprings,
    params: &ForceParams<N, T>,
    cell: &Circular,
    wall_v: Vector3<f64>,
    dt: f64,
    diag: &mut Diagnostics,
    load: &mut Load,
) {
    let c = &params.side[s.species as usize];
    let mut touched = [NO_FACE; FACE_SPRINGS];
    let mut count = 0;
    let reach = N::lookahead(dt);
    cell.face_contacts(s.pos.x, s.pos.y, s.radius, reach, |t: FaceContact| {
        check_overlap(diag, t.overlap, s.radius, s.index, None);
        let mut spare = Vector3::zeros();
        let xi = face_spring(springs, t.face).unwrap_or(&mut spare);
        wall_contact::<N, T>(s, c, t.normal, t.overlap, wall_v, xi, dt, load);
        if count < FACE_SPRINGS {
            touched[count] = t.face;
            count += 1;
        }
    });
    for slot in springs.iter_mut() {
        if slot.0 != NO_FACE && !touched.contains(&slot.0) {
            *slot = (NO_FACE, Vector3::zeros());
        }
    }
}

/// The spring of `face` in `springs`, a free slot given to it if it has none (None when every
/// slot is taken).
fn face_spring(springs: &mut FaceSprings, face: u32) -> Option<&mut Vector3<f64>> {
    let index = springs
        .iter()
        .position(|slot| slot.0 == face)
        .or_else(|| springs.iter().position(|slot| slot.0 == NO_FACE))?;
    springs[index].0 = face;
    Some(&mut springs[index].1)
}

/// The wall histories of one particle, borrowed for its wall contacts.
pub struct WallSlot<'a> {
    /// With the plate (m).
    pub plate: &'a mut Vector3<f64>,
    /// With the side wall (m).
    pub side: &'a mut Vector3<f64>,
    /// With the virtual floor (m).
    pub floor: &'a mut Vector3<f64>,
    /// With the faces of a polygonal side wall, if it has faces.
    pub faces: Option<&'a mut FaceSprings>,
}
