//! Differences between two codes' statistics of the same scene, with combined errors and
//! z-scores.

use crate::stats::{Cut, GroupSummary, Species, Summary, VelocityKind};

/// |z| above which a difference is flagged as significant.
pub const Z_FLAG: f64 = 3.0;

/// A difference a - b with its combined standard error sqrt(err_a^2 + err_b^2) and
/// z = (a - b) / combined, when both errors are known.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Difference {
    /// a - b (units of the compared quantity).
    pub value: f64,
    /// Combined standard error (same units); None if either error is unknown.
    pub combined_err: Option<f64>,
    /// z-score (dimensionless); None without a combined error or when it is zero.
    pub z: Option<f64>,
}

/// The difference between a and b, each with an optional standard error.
pub fn difference(a: f64, err_a: Option<f64>, b: f64, err_b: Option<f64>) -> Difference {
    let combined_err = err_a.zip(err_b).map(|(ea, eb)| ea.hypot(eb));
    let value = a - b;
    Difference {
        value,
        combined_err,
        z: combined_err.filter(|&e| e > 0.0).map(|e| value / e),
    }
}

/// The comparison of one species and cut between two results.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CutComparison {
    /// Which particles.
    pub species: Species,
    /// Which region.
    pub cut: Cut,
    /// Difference of <v^2> (m^2/s^2).
    pub mean_v2: Difference,
    /// Difference of the flatness (dimensionless).
    pub flatness: Difference,
}

/// The camera-velocity groups of `a` that `b` also has, compared (a - b), in `a`'s order.
pub fn compare(a: &Summary, b: &Summary) -> Vec<CutComparison> {
    camera_groups(a)
        .filter_map(|ga| {
            let gb = b.group(VelocityKind::Camera, ga.species, ga.cut)?;
            Some(CutComparison {
                species: ga.species,
                cut: ga.cut,
                mean_v2: difference(
                    ga.mean_v2,
                    ga.errors.mean_v2_err,
                    gb.mean_v2,
                    gb.errors.mean_v2_err,
                ),
                flatness: difference(
                    ga.flatness,
                    ga.errors.flatness_err,
                    gb.flatness,
                    gb.errors.flatness_err,
                ),
            })
        })
        .collect()
}

/// The groups of camera velocities, in the summary's order.
pub fn camera_groups(summary: &Summary) -> impl Iterator<Item = &GroupSummary> {
    summary
        .groups
        .iter()
        .filter(|g| g.kind == VelocityKind::Camera)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn z_is_the_difference_over_the_combined_error() {
        let d = difference(3.5, Some(0.3), 3.1, Some(0.4));
        assert!((d.value - 0.4).abs() < 1e-12, "{d:?}");
        assert!((d.combined_err.unwrap() - 0.5).abs() < 1e-12, "{d:?}");
        assert!((d.z.unwrap() - 0.8).abs() < 1e-12, "{d:?}");
        let unknown = difference(3.5, None, 3.1, Some(0.4));
        assert_eq!((unknown.combined_err, unknown.z), (None, None));
    }
}
