//! Particle state, struct-of-arrays. Lower spheres first, the tracer last (scene order).
//!
//! Particles `first_mobile..len` are integrated. A frozen lower layer occupies `0..first_mobile`
//! and is kinematic: its stored positions are *relative to the plate* and never change; the
//! force loop adds the plate height and velocity when a mobile sphere meets one.

use super::walls::PlateDrive;
use crate::contact::SpeciesTable;
use crate::scene::{placement::Placement, Frame, Scene};
use nalgebra::Vector3;

/// All per-particle arrays.
#[derive(Debug, Clone)]
pub struct Particles {
    /// Centre positions (m); plate-relative for frozen particles.
    pub pos: Vec<Vector3<f64>>,
    /// Velocities (m/s); unused for frozen particles.
    pub vel: Vec<Vector3<f64>>,
    /// Angular velocities (rad/s).
    pub omega: Vec<Vector3<f64>>,
    /// Contact force of the current step (N), gravity excluded.
    pub force: Vec<Vector3<f64>>,
    /// Contact torque of the current step (N m).
    pub torque: Vec<Vector3<f64>>,
    /// Radii (m).
    pub radius: Vec<f64>,
    /// 1 / mass (1/kg).
    pub inv_mass: Vec<f64>,
    /// 1 / moment of inertia, 1 / (2/5 m r^2) (1/(kg m^2)); 0 (an infinite moment of
    /// inertia) when the scene's `contact.rotation` is false, so that the kick
    /// w += dt T / I leaves every angular velocity exactly zero.
    pub inv_inertia: Vec<f64>,
    /// Species index into the scene's [`SpeciesTable`].
    pub species: Vec<u8>,
    /// Number of species n: the pair coefficients of species a, b are at a * n + b.
    pub species_count: u8,
    /// Particles 0..dimer_members are the members of rigid dimers, 2k and 2k + 1 one body
    /// ([`super::rigid::Dimers`]); 0 without dimers.
    pub dimer_members: usize,
    /// Index of the first integrated particle.
    pub first_mobile: usize,
}

impl Particles {
    /// Builds the state from a lab-frame placement at rest at t = 0. In a plate-frame run every
    /// z is made plate-relative and every velocity gets -v_p(0); frozen positions are always
    /// stored plate-relative.
    /// Each sphere's radius, mass and moment of inertia are its species' (`species`).
    pub fn new(
        scene: &Scene,
        species: &SpeciesTable,
        placement: &Placement,
        drive: &PlateDrive,
    ) -> Particles {
        let n = placement.positions.len();
        let frozen = scene.lower_layer.frozen;
        let lab_z0 = drive.lab_height(0.0);
        let (shift_mobile, v0) = match drive.frame {
            Frame::Lab => (0.0, 0.0),
            Frame::Plate => (lab_z0, -drive.amplitude * drive.omega * drive.phase.cos()),
        };
        let mut p = Particles {
            pos: Vec::with_capacity(n),
            vel: vec![Vector3::new(0.0, 0.0, v0); n],
            omega: vec![Vector3::zeros(); n],
            force: vec![Vector3::zeros(); n],
            torque: vec![Vector3::zeros(); n],
            radius: Vec::with_capacity(n),
            inv_mass: Vec::with_capacity(n),
            inv_inertia: Vec::with_capacity(n),
            species: Vec::with_capacity(n),
            species_count: species.len() as u8,
            dimer_members: match scene.lower_layer.body {
                Some(crate::scene::LowerBody::RigidDimer { .. }) => placement.n_lower,
                // A loose dimer's members are free spheres (`super::tether`).
                Some(crate::scene::LowerBody::LooseDimer { .. }) | None => 0,
            },
            first_mobile: if frozen { placement.n_lower } else { 0 },
        };
        for (i, &x) in placement.positions.iter().enumerate() {
            let kind = if i < placement.n_lower {
                SpeciesTable::LOWER
            } else {
                SpeciesTable::TRACER
            };
            let props = &species.species()[kind as usize];
            let shift = if frozen && i < placement.n_lower {
                lab_z0
            } else {
                shift_mobile
            };
            p.pos.push(Vector3::new(x[0], x[1], x[2] - shift));
            p.radius.push(props.radius);
            p.inv_mass.push(1.0 / props.mass);
            p.inv_inertia.push(if scene.contact.rotation {
                1.0 / props.inertia
            } else {
                // I infinite: torques are not integrated (`contact.rotation = false`).
                0.0
            });
            p.species.push(kind);
        }
        p
    }

    /// Kinetic energy of rotation of mobile particle `i`, 1/2 I |w|^2 (J); zero for a
    /// particle that does not rotate (1/I = 0).
    pub fn rotational_energy(&self, i: usize) -> f64 {
        let inv_i = self.inv_inertia[i];
        if inv_i > 0.0 {
            0.5 * self.omega[i].norm_squared() / inv_i
        } else {
            0.0
        }
    }

    /// Reorders the mobile particles: the particle at index `first_mobile + k` is the one
    /// that was at `order[k]`, for `order` a permutation of the mobile indices. Every
    /// per-particle array moves with it; the frozen layer stays where it is.
    pub fn reorder_mobile(&mut self, order: &[u32]) {
        let first = self.first_mobile;
        debug_assert_eq!(order.len(), self.len() - first);
        reorder_tail(&mut self.pos, first, order);
        reorder_tail(&mut self.vel, first, order);
        reorder_tail(&mut self.omega, first, order);
        reorder_tail(&mut self.force, first, order);
        reorder_tail(&mut self.torque, first, order);
        reorder_tail(&mut self.radius, first, order);
        reorder_tail(&mut self.inv_mass, first, order);
        reorder_tail(&mut self.inv_inertia, first, order);
        reorder_tail(&mut self.species, first, order);
    }

    /// Number of particles.
    pub fn len(&self) -> usize {
        self.pos.len()
    }

    /// True when there are no particles.
    pub fn is_empty(&self) -> bool {
        self.pos.is_empty()
    }

    /// Indices of the integrated particles.
    pub fn mobile(&self) -> std::ops::Range<usize> {
        self.first_mobile..self.len()
    }
}

/// Reorders `values[first..]` so that `values[first + k]` is the element that was at
/// `order[k]` (an index into the whole slice, at least `first`).
pub fn reorder_tail<T: Copy>(values: &mut [T], first: usize, order: &[u32]) {
    let moved: Vec<T> = order.iter().map(|&i| values[i as usize]).collect();
    values[first..].copy_from_slice(&moved);
}
