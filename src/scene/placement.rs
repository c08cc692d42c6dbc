//! Initial positions, computed once from the scene and seed and handed to every code.
//!
//! Coordinates are lab-frame at t = 0 with the plate's mean position at z = 0. A random layer
//! is a stack: spheres are dropped one by one at random horizontal positions and kept at the
//! first height, rising from the plate, where they overlap none placed before (random sequential
//! addition in 3D), so any coverage a monolayer allows is reachable; the settle phase lets the
//! stack collapse.

use super::{Arrangement, Geometry, LowerBody, Scene};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

/// Gap left between spheres, and between a sphere and a wall, at placement (m per m of diameter).
const GAP: f64 = 0.02;

/// Initial state of every particle. Lower spheres first (ids 0..n_lower), the tracer last.
#[derive(Debug, Clone, PartialEq)]
pub struct Placement {
    /// Centre positions (m).
    pub positions: Vec<[f64; 3]>,
    /// Number of lower-layer spheres; particle `n_lower` is the tracer.
    pub n_lower: usize,
}

impl Placement {
    /// Index of the tracer.
    pub fn tracer(&self) -> usize {
        self.n_lower
    }
}

/// The RNG of run `run` of the scene's ensemble: stream `run` of ChaCha8 seeded with the scene
/// seed (portable, so every machine places the same spheres).
pub fn rng_for_run(seed: u64, run: u64) -> ChaCha8Rng {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    rng.set_stream(run);
    rng
}

/// Places the lower layer and the tracer for ensemble member `run` (the tracer above the cell
/// centre in run 0, above a random point of the cell in the others).
pub fn place(scene: &Scene, run: u64) -> Placement {
    let mut rng = rng_for_run(scene.seed, run);
    let plate_z0 = scene.drive.amplitude(scene.gravity) * scene.drive.phase.sin();
    let r_low = scene.species.lower.radius();
    let mut positions = match (&scene.lower_layer.arrangement, scene.lower_layer.body) {
        (Arrangement::Random { count }, Some(LowerBody::RigidDimer { separation })) => {
            dimer_stack(scene, *count / 2, separation, plate_z0, &mut rng)
        }
        // A loose dimer starts at the middle of its play.
        (Arrangement::Random { count }, Some(LowerBody::LooseDimer { play, .. })) => {
            let separation = scene.species.lower.diameter + 0.5 * play;
            dimer_stack(scene, *count / 2, separation, plate_z0, &mut rng)
        }
        (Arrangement::Random { count }, None) => random_stack(scene, *count, plate_z0, &mut rng),
        (Arrangement::Hexagonal { nx, ny, spacing }, _) => {
            hexagonal(scene, *nx, *ny, *spacing, plate_z0)
        }
    };
    let r_tr = scene.species.tracer.radius();
    let top = positions
        .iter()
        .map(|p| p[2] + r_low)
        .fold(plate_z0, f64::max);
    // Run 0 starts the tracer above the cell's centre; every other run above a random point,
    // so that runs of a deterministic (hexagonal) layer are independent too.
    let (cx, cy) = match (run, &scene.geometry) {
        (0, Geometry::Circular { .. }) => (0.0, 0.0),
        (0, Geometry::Periodic { lx, ly }) => (0.5 * lx + 0.25 * r_low, 0.5 * ly + 0.25 * r_low),
        _ => random_horizontal(scene, r_tr * (1.0 + GAP), &mut rng),
    };
    let n_lower = positions.len();
    positions.push([cx, cy, top + r_tr * (1.0 + GAP)]);
    Placement { positions, n_lower }
}

fn hexagonal(scene: &Scene, nx: usize, ny: usize, spacing: f64, plate_z0: f64) -> Vec<[f64; 3]> {
    let row = spacing * 3f64.sqrt() / 2.0;
    let z = plate_z0 + scene.species.lower.radius();
    let (x0, y0) = match scene.geometry {
        Geometry::Periodic { .. } => (0.25 * spacing, 0.25 * row),
        Geometry::Circular { .. } => (
            -0.5 * (nx as f64 - 0.5) * spacing,
            -0.5 * (ny as f64 - 1.0) * row,
        ),
    };
    let mut out = Vec::with_capacity(nx * ny);
    for j in 0..ny {
        let shift = if j % 2 == 1 { 0.5 * spacing } else { 0.0 };
        for i in 0..nx {
            out.push([x0 + shift + i as f64 * spacing, y0 + j as f64 * row, z]);
        }
    }
    out
}

fn random_stack(scene: &Scene, count: usize, plate_z0: f64, rng: &mut ChaCha8Rng) -> Vec<[f64; 3]> {
    let r = scene.species.lower.radius();
    let contact = 2.0 * r * (1.0 + GAP);
    let mut out: Vec<[f64; 3]> = Vec::with_capacity(count);
    for _ in 0..count {
        let (x, y) = random_horizontal(scene, r * (1.0 + GAP), rng);
        // Raise the new sphere past each sphere it overlaps until it overlaps none.
        let mut z = plate_z0 + r * (1.0 + GAP);
        loop {
            let blocker = out.iter().find(|p| {
                let (dx, dy) = horizontal_separation(scene, x - p[0], y - p[1]);
                let dz = z - p[2];
                dx * dx + dy * dy + dz * dz < contact * contact
            });
            match blocker {
                None => break,
                Some(p) => {
                    let (dx, dy) = horizontal_separation(scene, x - p[0], y - p[1]);
                    let h2 = dx * dx + dy * dy;
                    z = p[2] + (contact * contact - h2).max(0.0).sqrt() + 1e-9;
                }
            }
        }
        out.push([x, y, z]);
    }
    out
}

/// A random stack of `count` horizontal dimers (spheres 2k and 2k + 1, centres `separation`
/// (m) apart), each at a random centre and in-plane direction, kept at the first height,
/// rising from the plate, where neither sphere overlaps any placed before (the dimer version
/// of [`random_stack`]; "23 horizontally oriented dimers", Combs et al.).
fn dimer_stack(
    scene: &Scene,
    count: usize,
    separation: f64,
    plate_z0: f64,
    rng: &mut ChaCha8Rng,
) -> Vec<[f64; 3]> {
    let r = scene.species.lower.radius();
    let contact = 2.0 * r * (1.0 + GAP);
    let half = 0.5 * separation;
    let mut out: Vec<[f64; 3]> = Vec::with_capacity(2 * count);
    for _ in 0..count {
        let (x, y) = random_horizontal(scene, half + r * (1.0 + GAP), rng);
        let angle = rng.gen_range(0.0..std::f64::consts::PI);
        let (dx, dy) = (half * angle.cos(), half * angle.sin());
        let members = [(x - dx, y - dy), (x + dx, y + dy)];
        let mut z = plate_z0 + r * (1.0 + GAP);
        // Raise the dimer past each sphere either member overlaps until neither overlaps any.
        while let Some(clear) = out.iter().find_map(|p| {
            members.iter().find_map(|&(mx, my)| {
                let (hx, hy) = (mx - p[0], my - p[1]);
                let (h2, dz) = (hx * hx + hy * hy, z - p[2]);
                (h2 + dz * dz < contact * contact)
                    .then(|| p[2] + (contact * contact - h2).max(0.0).sqrt() + 1e-9)
            })
        }) {
            z = clear;
        }
        out.extend(members.map(|(mx, my)| [mx, my, z]));
    }
    out
}

fn random_horizontal(scene: &Scene, clearance: f64, rng: &mut ChaCha8Rng) -> (f64, f64) {
    match scene.geometry {
        Geometry::Circular { radius, .. } => {
            let reach = radius - clearance;
            loop {
                let x = rng.gen_range(-reach..reach);
                let y = rng.gen_range(-reach..reach);
                if x * x + y * y <= reach * reach {
                    return (x, y);
                }
            }
        }
        Geometry::Periodic { lx, ly } => (rng.gen_range(0.0..lx), rng.gen_range(0.0..ly)),
    }
}

/// Minimum-image horizontal separation in a periodic box; unchanged in a circular cell.
pub fn horizontal_separation(scene: &Scene, dx: f64, dy: f64) -> (f64, f64) {
    match scene.geometry {
        Geometry::Circular { .. } => (dx, dy),
        Geometry::Periodic { lx, ly } => (dx - lx * (dx / lx).round(), dy - ly * (dy / ly).round()),
    }
}
