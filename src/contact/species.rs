//! The scene's species as data: what each kind of sphere is, and which pair kind of the contact
//! table ([`super::ContactTable`]) governs each pair of species and each species against each
//! surface. The engine indexes its coefficients by species through this table, so nothing in
//! the force loop assumes how many species there are or which one is the tracer.
//!
//! Today a scene has two species, the lower layer's spheres ([`SpeciesTable::LOWER`]) and the
//! tracer ([`SpeciesTable::TRACER`]); a species is added by giving it a row here and the pair
//! kinds it meets.

use crate::scene::{PairKind, Scene};

/// The surfaces a sphere can touch besides other spheres.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Surface {
    /// The vibrated plate (z = z_p(t)).
    Plate,
    /// The side wall of a circular cell.
    SideWall,
    /// The virtual floor, a plane a fixed height above the plate.
    Floor,
}

impl Surface {
    /// All surfaces, in the order the engine evaluates them.
    pub const ALL: [Surface; 3] = [Surface::Plate, Surface::SideWall, Surface::Floor];
}

/// One species of sphere (SI).
#[derive(Debug, Clone, PartialEq)]
pub struct SpeciesProps {
    /// Name, as messages and outputs call it.
    pub name: &'static str,
    /// Radius (m).
    pub radius: f64,
    /// Mass (kg).
    pub mass: f64,
    /// Moment of inertia about a diameter, 2/5 m r^2 (kg m^2).
    pub inertia: f64,
    /// Number of spheres of the species in the scene.
    pub count: usize,
}

/// The scene's species and the pair kind of every pair and surface contact they can make.
#[derive(Debug, Clone, PartialEq)]
pub struct SpeciesTable {
    species: Vec<SpeciesProps>,
    /// Pair kind of species (a, b) at [a * n + b] (symmetric); None for a pair that cannot
    /// occur (two tracers, when the scene has one).
    pairs: Vec<Option<PairKind>>,
    /// Pair kind of species s against each surface of [`Surface::ALL`]; None where it never
    /// touches it (the floor, for every species but the tracer, and for it too when the floor
    /// is off).
    surfaces: Vec<[Option<PairKind>; 3]>,
}

impl SpeciesTable {
    /// Index of the lower layer's spheres in a two-species scene.
    pub const LOWER: u8 = 0;
    /// Index of the tracer in a two-species scene.
    pub const TRACER: u8 = 1;
    /// The most species a table holds: a pair index a * n + b fits a byte.
    pub const MAX_SPECIES: usize = 15;

    /// The two species of a scene, lower spheres then the tracer, with the seven pair kinds.
    pub fn of(scene: &Scene) -> SpeciesTable {
        let sphere = |name, s: &crate::scene::Species, count| SpeciesProps {
            name,
            radius: s.radius(),
            mass: s.mass(),
            inertia: s.inertia(),
            count,
        };
        let floor = scene.virtual_floor.enabled.then_some(PairKind::TracerFloor);
        SpeciesTable {
            species: vec![
                sphere("lower", &scene.species.lower, scene.lower_count()),
                sphere("tracer", &scene.species.tracer, 1),
            ],
            pairs: vec![
                Some(PairKind::LowerLower),
                Some(PairKind::LowerTracer),
                Some(PairKind::LowerTracer),
                None,
            ],
            surfaces: vec![
                [Some(PairKind::LowerPlate), Some(PairKind::LowerWall), None],
                [
                    Some(PairKind::TracerPlate),
                    Some(PairKind::TracerWall),
                    floor,
                ],
            ],
        }
    }

    /// Number of species n.
    pub fn len(&self) -> usize {
        self.species.len()
    }

    /// True when the table has no species.
    pub fn is_empty(&self) -> bool {
        self.species.is_empty()
    }

    /// The species, by index.
    pub fn species(&self) -> &[SpeciesProps] {
        &self.species
    }

    /// The index into a pair table of species `a` and `b`, a * n + b.
    #[inline(always)]
    pub fn pair_index(&self, a: u8, b: u8) -> u8 {
        a * self.len() as u8 + b
    }

    /// The pair kind of species `a` and `b`, if such a pair can occur.
    pub fn pair(&self, a: u8, b: u8) -> Option<PairKind> {
        self.pairs[self.pair_index(a, b) as usize]
    }

    /// The pair kind of species `s` against `surface`, if it touches it.
    pub fn surface(&self, s: u8, surface: Surface) -> Option<PairKind> {
        let column = Surface::ALL.iter().position(|&x| x == surface);
        column.and_then(|c| self.surfaces[s as usize][c])
    }

    /// The species pairs that occur in the scene but have no pair kind; empty for a sound
    /// table (a pair needs two spheres, two of one species a count of two).
    pub fn missing_pairs(&self) -> Vec<(u8, u8)> {
        let n = self.len() as u8;
        let occurs = |a: u8, b: u8| {
            let (ca, cb) = (
                self.species[a as usize].count,
                self.species[b as usize].count,
            );
            if a == b {
                ca >= 2
            } else {
                ca >= 1 && cb >= 1
            }
        };
        (0..n)
            .flat_map(|a| (0..n).map(move |b| (a, b)))
            .filter(|&(a, b)| occurs(a, b) && self.pair(a, b).is_none())
            .collect()
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::scene::presets;

    #[test]
    fn every_preset_has_a_pair_kind_for_every_pair_and_surface_it_meets() {
        for name in presets::all_names() {
            let scene = presets::load(name).unwrap();
            let table = SpeciesTable::of(&scene);
            assert!(table.missing_pairs().is_empty(), "{name}");
            assert!(table.len() <= SpeciesTable::MAX_SPECIES);
            let (l, t) = (SpeciesTable::LOWER, SpeciesTable::TRACER);
            assert_eq!(table.pair(l, t), table.pair(t, l), "{name}: symmetric");
            assert_eq!(table.pair(l, l), Some(PairKind::LowerLower));
            assert_eq!(table.species()[t as usize].count, 1);
            assert_eq!(table.surface(l, Surface::Floor), None, "{name}");
            let floor = scene.virtual_floor.enabled.then_some(PairKind::TracerFloor);
            assert_eq!(table.surface(t, Surface::Floor), floor, "{name}");
            assert_eq!(table.surface(l, Surface::Plate), Some(PairKind::LowerPlate));
        }
    }

    #[test]
    fn a_pair_of_two_tracers_is_missing_only_when_a_scene_has_two() {
        let scene = presets::load("s46").unwrap();
        let mut table = SpeciesTable::of(&scene);
        assert!(table.missing_pairs().is_empty());
        table.species[SpeciesTable::TRACER as usize].count = 2;
        assert_eq!(
            table.missing_pairs(),
            vec![(SpeciesTable::TRACER, SpeciesTable::TRACER)]
        );
    }
}
