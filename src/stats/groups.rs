//! What is sampled: velocity kinds, species and radial cuts, and the geometry they need.

use crate::scene::{Geometry, Scene};
use serde::{Deserialize, Serialize};

/// How a velocity sample is obtained.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum VelocityKind {
    /// Displacement between consecutive frames over their time difference (m/s), as the 955 fps
    /// camera measures it, attributed to the midpoint position.
    Camera,
    /// The code's own velocity at the frame (m/s), at the frame's position.
    Instantaneous,
}

/// Which particles a sample comes from.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Species {
    /// Lower-layer spheres, particles 0..n_lower.
    Lower,
    /// The tracer, particle n_lower.
    Tracer,
}

/// How the full cell (every sample, [`Cut::All`]) is spelled in every output: terminal
/// tables, `stats.csv` and `pdf.csv` (column `cut`), `summary.json` and the report.
pub const FULL_CELL: &str = "full_cell";

/// A spatial selection of samples.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Cut {
    /// Every sample: the full cell, written [`FULL_CELL`] (read also as "all", the spelling of
    /// files written before).
    #[serde(rename = "full_cell", alias = "all")]
    All,
    /// Samples whose particle centre is within r = r_over_radius R of the cell centre (0, 0).
    Within {
        /// r/R (dimensionless).
        r_over_radius: f64,
        /// r (m).
        r: f64,
    },
}

impl VelocityKind {
    /// Both kinds, in output order.
    pub const ALL: [VelocityKind; 2] = [VelocityKind::Camera, VelocityKind::Instantaneous];

    /// Name used in files.
    pub fn name(self) -> &'static str {
        match self {
            VelocityKind::Camera => "camera",
            VelocityKind::Instantaneous => "instantaneous",
        }
    }
}

impl Species {
    /// Both species, in output order.
    pub const ALL: [Species; 2] = [Species::Lower, Species::Tracer];

    /// Name used in files.
    pub fn name(self) -> &'static str {
        match self {
            Species::Lower => "lower",
            Species::Tracer => "tracer",
        }
    }

    /// The species of particle `index` when the tracer follows `n_lower` lower spheres.
    pub fn of_particle(index: usize, n_lower: usize) -> Species {
        if index < n_lower {
            Species::Lower
        } else {
            Species::Tracer
        }
    }
}

impl Cut {
    /// r/R of a radial cut, None for the full cell.
    pub fn r_over_radius(&self) -> Option<f64> {
        match *self {
            Cut::All => None,
            Cut::Within { r_over_radius, .. } => Some(r_over_radius),
        }
    }

    /// Whether a particle centred at horizontal position (x, y) (m) is in the cut.
    pub fn contains(&self, x: f64, y: f64) -> bool {
        match *self {
            Cut::All => true,
            Cut::Within { r, .. } => x * x + y * y <= r * r,
        }
    }
}

/// What the recorder needs from a scene.
#[derive(Debug, Clone, PartialEq)]
pub struct StatsConfig {
    /// The cell: radial cuts in a circular cell, minimum image in a periodic box.
    pub geometry: Geometry,
    /// Radial cuts r/R (ignored in a periodic box).
    pub radial_cuts: Vec<f64>,
    /// Width of the velocity histogram bins (m/s).
    pub pdf_bin_width: f64,
}

impl StatsConfig {
    /// The scene's geometry and sampling settings.
    pub fn from_scene(scene: &Scene) -> StatsConfig {
        StatsConfig {
            geometry: scene.geometry.clone(),
            radial_cuts: scene.sampling.radial_cuts.clone(),
            pdf_bin_width: scene.sampling.pdf_bin_width,
        }
    }

    /// The full cell, then each radial cut of a circular cell in the scene's order.
    pub fn cuts(&self) -> Vec<Cut> {
        let radial = match self.geometry {
            Geometry::Circular { radius, .. } => self
                .radial_cuts
                .iter()
                .map(|&f| Cut::Within {
                    r_over_radius: f,
                    r: f * radius,
                })
                .collect(),
            Geometry::Periodic { .. } => Vec::new(),
        };
        std::iter::once(Cut::All).chain(radial).collect()
    }
}

/// The horizontal displacement (dx, dy) (m) reduced to its minimum image in a periodic box;
/// unchanged in a circular cell.
pub fn minimum_image(geometry: &Geometry, dx: f64, dy: f64) -> (f64, f64) {
    match *geometry {
        Geometry::Circular { .. } => (dx, dy),
        Geometry::Periodic { lx, ly } => (dx - lx * (dx / lx).round(), dy - ly * (dy / ly).round()),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn minimum_image_folds_into_half_a_period() {
        let box_ = Geometry::Periodic { lx: 1.0, ly: 2.0 };
        let (dx, dy) = minimum_image(&box_, 0.9, -1.5);
        assert!(
            (dx + 0.1).abs() < 1e-15 && (dy - 0.5).abs() < 1e-15,
            "{dx} {dy}"
        );
        let cell = Geometry::Circular {
            radius: 1.0,
            side_faces: None,
        };
        assert_eq!(minimum_image(&cell, 0.9, -1.5), (0.9, -1.5));
    }
}
