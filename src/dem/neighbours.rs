//! Verlet neighbour lists with a skin, built from a 2D cell grid (O(N)).
//!
//! The layer is thin, so cells are vertical columns over (x, y): correct for any height,
//! efficient for a monolayer. Two lists are kept, each sorted and carrying the tangential
//! history of its contacts: mobile-mobile pairs (i < j) and mobile-frozen pairs (frozen-frozen
//! pairs are never listed). A list stays valid while no pair can have closed its gap by more
//! than the skin ([`NeighbourList::needs_rebuild`]).

use super::boundary::Boundary;
use super::state::Particles;
use nalgebra::Vector3;

/// One list of sphere pairs, struct-of-arrays, sorted by (i, j): what the force loop reads for
/// every pair, computed once per build.
#[derive(Debug, Clone, Default)]
pub struct PairList {
    /// First particle (mobile) of each pair.
    pub i: Vec<u32>,
    /// Second particle: mobile with j > i, or frozen.
    pub j: Vec<u32>,
    /// Contact distance r_i + r_j (m).
    pub contact: Vec<f64>,
    /// Pair-coefficient index species_i * n + species_j for n species
    /// ([`crate::contact::SpeciesTable::pair_index`]).
    pub kind: Vec<u8>,
    /// Tangential history of each pair (m), carried over builds while the pair stays listed.
    pub history: Vec<Vector3<f64>>,
}

impl PairList {
    /// Number of pairs.
    pub fn len(&self) -> usize {
        self.i.len()
    }

    /// True when there is no pair.
    pub fn is_empty(&self) -> bool {
        self.i.is_empty()
    }

    fn clear(&mut self) {
        self.i.clear();
        self.j.clear();
        self.contact.clear();
        self.kind.clear();
        self.history.clear();
    }

    /// Writes into `out` this list with its particles renumbered, `new_of_old[i]` being the
    /// new index of particle i (frozen particles keep theirs): a mobile-mobile pair whose
    /// order flips is stored as (j, i) with its history negated (the history is that of i
    /// against j, [`super::forces`]), and `out` is sorted by (i, j) again.
    fn renumbered_into(&self, new_of_old: &[u32], mobile_pairs: bool, out: &mut PairList) {
        out.clear();
        let renamed = (0..self.len()).map(|k| {
            let (i, j) = (
                new_of_old[self.i[k] as usize],
                new_of_old[self.j[k] as usize],
            );
            if mobile_pairs && i > j {
                (j, i, -self.history[k], k)
            } else {
                (i, j, self.history[k], k)
            }
        });
        let mut pairs: Vec<_> = renamed.collect();
        pairs.sort_unstable_by_key(|&(i, j, _, _)| (i, j));
        for (i, j, history, k) in pairs {
            out.i.push(i);
            out.j.push(j);
            out.contact.push(self.contact[k]);
            out.kind.push(self.kind[k]);
            out.history.push(history);
        }
    }

    /// Refills the list from `pairs` (sorted), carrying the history of the pairs that `old`
    /// (sorted) also holds; the arrays' capacity is reused.
    fn fill_from(&mut self, pairs: &[(u32, u32)], p: &Particles, old: &PairList) {
        self.clear();
        let mut k = 0;
        for &(i, j) in pairs {
            while k < old.len() && (old.i[k], old.j[k]) < (i, j) {
                k += 1;
            }
            let kept = k < old.len() && (old.i[k], old.j[k]) == (i, j);
            let (iu, ju) = (i as usize, j as usize);
            self.i.push(i);
            self.j.push(j);
            self.contact.push(p.radius[iu] + p.radius[ju]);
            self.kind
                .push(p.species[iu] * p.species_count + p.species[ju]);
            self.history.push(if kept {
                old.history[k]
            } else {
                Vector3::zeros()
            });
        }
    }
}

/// The two pair lists and what is needed to keep them valid.
#[derive(Debug, Clone)]
pub struct NeighbourList {
    /// Skin added to the contact distance and the look-ahead (m).
    pub skin: f64,
    /// The normal law's look-ahead (m): pairs this far apart already interact.
    pub lookahead: f64,
    /// Mobile-mobile pairs (i < j).
    pub mobile: PairList,
    /// Mobile-frozen pairs (mobile i, frozen j).
    pub frozen: PairList,
    /// Number of builds so far.
    pub builds: u64,
    grid: Grid,
    /// Bound on any mobile particle's travel since the last build (m).
    travel: f64,
    build_plate_z: f64,
    /// The previous build's lists, kept to carry histories and reuse their capacity.
    previous: [PairList; 2],
    scratch_mobile: Vec<(u32, u32)>,
    scratch_frozen: Vec<(u32, u32)>,
}

/// A column grid over the horizontal domain.
#[derive(Debug, Clone)]
struct Grid {
    origin: [f64; 2],
    size: [f64; 2],
    dims: [usize; 2],
    periodic: bool,
    /// Neighbouring cells (itself included, no duplicates) of each cell, flattened.
    near_start: Vec<u32>,
    near: Vec<u32>,
    cell_start: Vec<u32>,
    items: Vec<u32>,
    /// Cell of each particle at the last fill.
    cell: Vec<u32>,
    /// Next free slot of each cell while filling.
    next: Vec<u32>,
}

impl Grid {
    fn new(lo: [f64; 2], extent: [f64; 2], min_size: f64, periodic: bool) -> Grid {
        let dims = [0, 1].map(|k| ((extent[k] / min_size).floor() as usize).max(1));
        let size = [0, 1].map(|k| extent[k] / dims[k] as f64);
        let (mut near_start, mut near) = (vec![0u32], Vec::new());
        for cy in 0..dims[1] {
            for cx in 0..dims[0] {
                let mut cells: Vec<u32> = Vec::with_capacity(9);
                for dy in -1i64..=1 {
                    for dx in -1i64..=1 {
                        let (mut x, mut y) = (cx as i64 + dx, cy as i64 + dy);
                        if periodic {
                            x = x.rem_euclid(dims[0] as i64);
                            y = y.rem_euclid(dims[1] as i64);
                        } else if x < 0 || y < 0 || x >= dims[0] as i64 || y >= dims[1] as i64 {
                            continue;
                        }
                        cells.push((y as usize * dims[0] + x as usize) as u32);
                    }
                }
                cells.sort_unstable();
                cells.dedup();
                near.extend_from_slice(&cells);
                near_start.push(near.len() as u32);
            }
        }
        let n_cells = dims[0] * dims[1];
        Grid {
            origin: lo,
            size,
            dims,
            periodic,
            near_start,
            near,
            cell_start: vec![0; n_cells + 1],
            items: Vec::new(),
            cell: Vec::new(),
            next: vec![0; n_cells + 1],
        }
    }

    fn cell_of(&self, p: Vector3<f64>) -> usize {
        let index = |k: usize| {
            let c = ((p[k] - self.origin[k]) / self.size[k]).floor() as i64;
            if self.periodic {
                c.rem_euclid(self.dims[k] as i64) as usize
            } else {
                c.clamp(0, self.dims[k] as i64 - 1) as usize
            }
        };
        index(1) * self.dims[0] + index(0)
    }

    /// Counting sort of all particles into cells (O(N), no allocation once sized); each
    /// particle's cell is computed once and kept.
    fn fill(&mut self, pos: &[Vector3<f64>]) {
        self.cell_start.iter_mut().for_each(|c| *c = 0);
        self.cell.clear();
        for &p in pos {
            let c = self.cell_of(p);
            self.cell.push(c as u32);
            self.cell_start[c + 1] += 1;
        }
        for c in 1..self.cell_start.len() {
            self.cell_start[c] += self.cell_start[c - 1];
        }
        self.items.resize(pos.len(), 0);
        self.next.copy_from_slice(&self.cell_start);
        for (i, &c) in self.cell.iter().enumerate() {
            let slot = &mut self.next[c as usize];
            self.items[*slot as usize] = i as u32;
            *slot += 1;
        }
    }

    fn near_cells(&self, cell: usize) -> &[u32] {
        &self.near[self.near_start[cell] as usize..self.near_start[cell + 1] as usize]
    }

    fn members(&self, cell: u32) -> &[u32] {
        &self.items
            [self.cell_start[cell as usize] as usize..self.cell_start[cell as usize + 1] as usize]
    }
}

impl NeighbourList {
    /// An empty list for a domain whose horizontal extent starts at `lo` and spans `extent`
    /// (m); `max_radius` is the largest particle radius (m). It lists the pairs within
    /// r_i + r_j + `lookahead` + `skin` (m), so that while no gap has closed by more than the
    /// skin every pair within the look-ahead of touching is listed.
    pub fn new(
        lo: [f64; 2],
        extent: [f64; 2],
        periodic: bool,
        max_radius: f64,
        (lookahead, skin): (f64, f64),
    ) -> Self {
        NeighbourList {
            skin,
            lookahead,
            mobile: PairList::default(),
            frozen: PairList::default(),
            builds: 0,
            grid: Grid::new(lo, extent, 2.0 * max_radius + lookahead + skin, periodic),
            travel: 0.0,
            build_plate_z: 0.0,
            previous: Default::default(),
            scratch_mobile: Vec::new(),
            scratch_frozen: Vec::new(),
        }
    }

    /// The mobile particles of `p` in the order of the grid's cells (row by row, and by index
    /// within a cell) at their current positions, written into `order`: the order in which
    /// neighbours sit close in memory.
    pub fn cell_order(&mut self, p: &Particles, order: &mut Vec<u32>) {
        self.grid.fill(&p.pos);
        order.clear();
        let first_mobile = p.first_mobile as u32;
        order.extend(
            self.grid
                .items
                .iter()
                .copied()
                .filter(|&i| i >= first_mobile),
        );
    }

    /// Renames the particles of both lists, `new_of_old[i]` being the new index of particle
    /// i (a permutation that keeps every frozen particle's index), carrying every pair's
    /// history; what the next build finds listed keeps its history as before.
    pub fn renumber(&mut self, new_of_old: &[u32]) {
        let [spare_mobile, spare_frozen] = &mut self.previous;
        self.mobile.renumbered_into(new_of_old, true, spare_mobile);
        self.frozen.renumbered_into(new_of_old, false, spare_frozen);
        std::mem::swap(&mut self.mobile, spare_mobile);
        std::mem::swap(&mut self.frozen, spare_frozen);
    }

    /// The summed index gap |i - j| of the listed pairs, with the particles renamed by
    /// `new_of_old` if given: how far apart in memory the pair loop reads its partners.
    pub fn index_gap(&self, new_of_old: Option<&[u32]>) -> u64 {
        let name = |i: u32| new_of_old.map_or(i, |n| n[i as usize]);
        [&self.mobile, &self.frozen]
            .iter()
            .flat_map(|l| l.i.iter().zip(&l.j))
            .map(|(&i, &j)| u64::from(name(i).abs_diff(name(j))))
            .sum()
    }

    /// The bound on any mobile particle's travel since the last build (m).
    pub fn travel(&self) -> f64 {
        self.travel
    }

    /// The narrower side of the grid's cells (m), at least r_i + r_j + look-ahead + skin of
    /// the largest spheres.
    pub fn cell_width(&self) -> f64 {
        self.grid.size[0].min(self.grid.size[1])
    }

    /// Records that the mobile particles moved at most `distance` (m) in the last step.
    #[inline(always)]
    pub fn note_travel(&mut self, distance: f64) {
        self.travel += distance;
    }

    /// How many more steps, each noting a travel of `per_step` (m), certainly leave the list
    /// valid when nothing is frozen ([`NeighbourList::needs_rebuild`] false after them, two
    /// steps spared for rounding); 0 if that cannot be said.
    pub fn steps_before_rebuild(&self, per_step: f64) -> u64 {
        if self.builds == 0 || per_step <= 0.0 {
            return 0;
        }
        let steps = ((0.5 * self.skin - self.travel) / per_step).floor() - 2.0;
        if steps >= 1.0 {
            steps.min(u64::MAX as f64 / 2.0) as u64
        } else {
            0
        }
    }

    /// Whether some pair may have come within contact since the last build: the largest
    /// distance d a mobile particle can have travelled (the sum over steps of the largest
    /// speed times dt, a bound) plus the larger of d and the frozen layer's shift with the
    /// plate exceeds the skin.
    #[inline(always)]
    pub fn needs_rebuild(&self, plate_z: f64) -> bool {
        let frozen_shift = (plate_z - self.build_plate_z).abs();
        self.builds == 0 || self.travel + self.travel.max(frozen_shift) > self.skin
    }

    /// Rebuilds both lists at plate height `plate_z` (m), keeping the history of pairs that
    /// persist, in O(N) time. Allocates only while the lists grow beyond any earlier size.
    pub fn rebuild<B: Boundary>(&mut self, p: &Particles, boundary: &B, plate_z: f64) {
        self.grid.fill(&p.pos);
        self.scratch_mobile.clear();
        self.scratch_frozen.clear();
        for i in p.mobile() {
            let (mobile_start, frozen_start) =
                (self.scratch_mobile.len(), self.scratch_frozen.len());
            let cell = self.grid.cell[i] as usize;
            for &c in self.grid.near_cells(cell) {
                for &j in self.grid.members(c) {
                    let j = j as usize;
                    let frozen_j = j < p.first_mobile;
                    if !frozen_j && j <= i {
                        continue;
                    }
                    if j < p.dimer_members && j / 2 == i / 2 {
                        // The two members of one rigid dimer never touch each other.
                        continue;
                    }
                    let mut d = p.pos[i] - p.pos[j];
                    if frozen_j {
                        d.z -= plate_z;
                    }
                    let reach = p.radius[i] + p.radius[j] + self.lookahead + self.skin;
                    if boundary.separation(d).norm_squared() < reach * reach {
                        let pair = (i as u32, j as u32);
                        if frozen_j {
                            self.scratch_frozen.push(pair)
                        } else {
                            self.scratch_mobile.push(pair)
                        }
                    }
                }
            }
            // i rises through the loop, so sorting each particle's few partners sorts the
            // lists by (i, j): O(N), where one sort of all pairs would be O(N log N).
            self.scratch_mobile[mobile_start..].sort_unstable();
            self.scratch_frozen[frozen_start..].sort_unstable();
        }
        let [old_mobile, old_frozen] = &mut self.previous;
        std::mem::swap(&mut self.mobile, old_mobile);
        std::mem::swap(&mut self.frozen, old_frozen);
        self.mobile.fill_from(&self.scratch_mobile, p, old_mobile);
        self.frozen.fill_from(&self.scratch_frozen, p, old_frozen);
        self.travel = 0.0;
        self.build_plate_z = plate_z;
        self.builds += 1;
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::dem::boundary::Periodic;
    use proptest::prelude::*;

    const RADIUS: f64 = 0.002;
    const SIDE: f64 = 0.02;

    fn spheres(pos: &[[f64; 3]]) -> Particles {
        let n = pos.len();
        let zeros = vec![Vector3::zeros(); n];
        Particles {
            pos: pos.iter().map(|&x| Vector3::from(x)).collect(),
            vel: zeros.clone(),
            omega: zeros.clone(),
            force: zeros.clone(),
            torque: zeros,
            radius: vec![RADIUS; n],
            inv_mass: vec![1.0; n],
            inv_inertia: vec![1.0; n],
            species: vec![0; n],
            species_count: 1,
            dimer_members: 0,
            first_mobile: 0,
        }
    }

    fn listed(list: &NeighbourList, i: usize, j: usize) -> bool {
        let (i, j) = (i.min(j) as u32, i.max(j) as u32);
        (0..list.mobile.len()).any(|k| list.mobile.i[k] == i && list.mobile.j[k] == j)
    }

    proptest! {
        #![proptest_config(ProptestConfig { cases: 64, .. ProptestConfig::default() })]

        /// Between two builds every pair within the look-ahead of touching is listed, however
        /// thin the skin against the look-ahead: spheres random-walk by at most `step` a step,
        /// each step's travel is noted, and whenever the list says it needs no rebuild, every
        /// pair closer than r_i + r_j + look-ahead must be in it.
        #[test]
        fn every_pair_within_the_lookahead_is_listed_until_the_rebuild(
            start in proptest::collection::vec([0.0..SIDE, 0.0..SIDE, 0.0..0.004f64], 12),
            moves in proptest::collection::vec([-1.0..1.0f64, -1.0..1.0, -1.0..1.0], 12 * 40),
            lookahead in 0.0..4e-4f64,
            skin in 1e-5..4e-4f64,
        ) {
            let boundary = Periodic { lx: SIDE, ly: SIDE };
            let mut p = spheres(&start);
            let mut list = NeighbourList::new([0.0; 2], [SIDE; 2], true, RADIUS, (lookahead, skin));
            list.rebuild(&p, &boundary, 0.0);
            let step = 0.3 * skin;
            for (s, moves) in moves.chunks(12).enumerate() {
                for (x, m) in p.pos.iter_mut().zip(moves) {
                    *x += Vector3::from(*m) * (step / 3f64.sqrt());
                    boundary.wrap(x);
                }
                list.note_travel(step);
                if list.needs_rebuild(0.0) {
                    list.rebuild(&p, &boundary, 0.0);
                }
                for i in 0..p.len() {
                    for j in i + 1..p.len() {
                        let d = boundary.separation(p.pos[i] - p.pos[j]).norm();
                        if d < 2.0 * RADIUS + lookahead {
                            prop_assert!(listed(&list, i, j), "step {s}: pair ({i}, {j}) at gap {:e} m not listed", d - 2.0 * RADIUS);
                        }
                    }
                }
            }
        }
    }
}
