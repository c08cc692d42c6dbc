//! Verlet neighbour lists with a skin, built from a 2D cell grid (O(N)).
//!
//! The layer is thin, so cells are vertical columns over (x, y): correct for any height,
//! efficient for a monolayer. Two lists are kept, each sorted and carrying the tangential
//! history of its contacts: mobile-mobile pairs (i < j) and mobile-frozen pairs (frozen-frozen
//! pairs are never listed). A list stays valid while no pair can have closed its gap by more
//! than the skin ([`NeighbourList::needs_rebuild`]).

use super::boundary::Boundary;
use super::state::Particles;
use super::vec3::{norm2, sub, V3};

/// The two pair lists and what is needed to keep them valid.
#[derive(Debug, Clone)]
pub struct NeighbourList {
    /// Skin added to the contact distance (m).
    pub skin: f64,
    /// Mobile-mobile pairs (i < j), sorted.
    pub pairs: Vec<(u32, u32)>,
    /// Tangential history of each mobile-mobile pair (m).
    pub pair_history: Vec<V3>,
    /// Mobile-frozen pairs (mobile i, frozen j), sorted.
    pub frozen_pairs: Vec<(u32, u32)>,
    /// Tangential history of each mobile-frozen pair (m).
    pub frozen_history: Vec<V3>,
    /// Number of builds so far.
    pub builds: u64,
    grid: Grid,
    /// Bound on any mobile particle's travel since the last build (m).
    travel: f64,
    build_plate_z: f64,
    scratch_pairs: Vec<(u32, u32)>,
    scratch_history: Vec<V3>,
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
        }
    }

    fn cell_of(&self, p: V3) -> usize {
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

    /// Counting sort of all particles into cells.
    fn fill(&mut self, pos: &[V3]) {
        self.cell_start.iter_mut().for_each(|c| *c = 0);
        for &p in pos {
            let c = self.cell_of(p);
            self.cell_start[c + 1] += 1;
        }
        for c in 1..self.cell_start.len() {
            self.cell_start[c] += self.cell_start[c - 1];
        }
        self.items.resize(pos.len(), 0);
        let mut next = self.cell_start.clone();
        for (i, &p) in pos.iter().enumerate() {
            let c = self.cell_of(p);
            self.items[next[c] as usize] = i as u32;
            next[c] += 1;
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
    /// (m); `max_radius` is the largest particle radius (m).
    pub fn new(lo: [f64; 2], extent: [f64; 2], periodic: bool, max_radius: f64, skin: f64) -> Self {
        NeighbourList {
            skin,
            pairs: Vec::new(),
            pair_history: Vec::new(),
            frozen_pairs: Vec::new(),
            frozen_history: Vec::new(),
            builds: 0,
            grid: Grid::new(lo, extent, 2.0 * max_radius + skin, periodic),
            travel: 0.0,
            build_plate_z: 0.0,
            scratch_pairs: Vec::new(),
            scratch_history: Vec::new(),
        }
    }

    /// Records that the mobile particles moved at most `distance` (m) in the last step.
    #[inline(always)]
    pub fn note_travel(&mut self, distance: f64) {
        self.travel += distance;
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
    /// persist.
    pub fn rebuild<B: Boundary>(&mut self, p: &Particles, boundary: &B, plate_z: f64) {
        self.grid.fill(&p.pos);
        let mut mobile_new = std::mem::take(&mut self.scratch_pairs);
        mobile_new.clear();
        let mut frozen_new: Vec<(u32, u32)> = Vec::new();
        for i in p.mobile() {
            let cell = self.grid.cell_of(p.pos[i]);
            for &c in self.grid.near_cells(cell) {
                for &j in self.grid.members(c) {
                    let j = j as usize;
                    let frozen_j = j < p.first_mobile;
                    if !frozen_j && j <= i {
                        continue;
                    }
                    let mut d = sub(p.pos[i], p.pos[j]);
                    if frozen_j {
                        d[2] -= plate_z;
                    }
                    let reach = p.radius[i] + p.radius[j] + self.skin;
                    if norm2(boundary.separation(d)) < reach * reach {
                        let pair = (i as u32, j as u32);
                        if frozen_j {
                            frozen_new.push(pair)
                        } else {
                            mobile_new.push(pair)
                        }
                    }
                }
            }
        }
        mobile_new.sort_unstable();
        frozen_new.sort_unstable();
        let (pairs, history, scratch) = (
            &mut self.pairs,
            &mut self.pair_history,
            &mut self.scratch_history,
        );
        self.scratch_pairs = carry_history(pairs, history, mobile_new, scratch);
        let (pairs, history) = (&mut self.frozen_pairs, &mut self.frozen_history);
        carry_history(pairs, history, frozen_new, &mut self.scratch_history);
        self.travel = 0.0;
        self.build_plate_z = plate_z;
        self.builds += 1;
    }
}

/// Replaces `pairs` by `new_pairs` (both sorted), carrying over the history of pairs in both;
/// returns the old pair vector for reuse.
fn carry_history(
    pairs: &mut Vec<(u32, u32)>,
    history: &mut Vec<V3>,
    new_pairs: Vec<(u32, u32)>,
    scratch: &mut Vec<V3>,
) -> Vec<(u32, u32)> {
    scratch.clear();
    let mut k = 0;
    for pair in &new_pairs {
        while k < pairs.len() && pairs[k] < *pair {
            k += 1;
        }
        let kept = k < pairs.len() && pairs[k] == *pair;
        scratch.push(if kept { history[k] } else { [0.0; 3] });
    }
    std::mem::swap(history, scratch);
    std::mem::replace(pairs, new_pairs)
}
