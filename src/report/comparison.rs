//! The report's comparison of two results: the one comparison of [`crate::compare`] (the same
//! rows, degrees of freedom, critical values and verdicts as `bilayer validate`).

use crate::compare::{camera_estimates, Comparison};
use crate::stats::{GroupSummary, Summary, VelocityKind};

/// The camera-velocity groups of `a` that `b` also has, compared (a - b) by
/// [`crate::compare::compare`].
pub fn compare(a_name: &str, a: &Summary, b_name: &str, b: &Summary) -> Comparison {
    crate::compare::compare(a_name, &camera_estimates(a), b_name, &camera_estimates(b))
}

/// The groups of camera velocities, in the summary's order.
pub fn camera_groups(summary: &Summary) -> impl Iterator<Item = &GroupSummary> {
    summary
        .groups
        .iter()
        .filter(|g| g.kind == VelocityKind::Camera)
}
