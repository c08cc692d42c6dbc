//! The numbers a comparison needs from one group, taken from a live [`Summary`] or from a
//! stored `summary.json` (where NaN was written as null).
//!
//! The quoted error of <v^2> and F is the blocking error (which assumes one ergodic
//! trajectory), raised to the scatter of independent runs (std / sqrt(K)) where that is
//! larger: a layer that settles into run-dependent structures (s52's dense lower layer: two
//! LIGGGHTS runs 28 % apart in <v^2> against a 1 % blocking error) shows it only there. No
//! error is quoted unless the blocking error is reliable.

use crate::stats::{ErrorStatus, Species, Summary, VelocityKind};
use serde::Deserialize;

/// <v^2> and F of one camera group with their standard errors.
#[derive(Debug, Clone, PartialEq)]
pub struct GroupEstimate {
    /// Which particles.
    pub species: Species,
    /// r/R of the radial cut, None for every sample.
    pub cut: Option<f64>,
    /// Samples (vx and vy pooled).
    pub samples: u64,
    /// <v^2> (m^2/s^2); NaN without samples.
    pub mean_v2: f64,
    /// Standard error of <v^2> (m^2/s^2): the larger of the blocking error and the runs'
    /// scatter; None unless the blocking error is reliable.
    pub mean_v2_err: Option<f64>,
    /// Flatness F (dimensionless); NaN without samples.
    pub flatness: f64,
    /// Standard error of F, as for `mean_v2_err`.
    pub flatness_err: Option<f64>,
    /// Why the errors are or are not quoted (snake_case name of [`ErrorStatus`]).
    pub status: String,
}

/// The camera groups of a summary, in its order.
pub fn camera_estimates(summary: &Summary) -> Vec<GroupEstimate> {
    summary
        .groups
        .iter()
        .filter(|g| g.kind == VelocityKind::Camera)
        .map(|g| GroupEstimate {
            species: g.species,
            cut: g.cut.r_over_radius(),
            samples: g.samples,
            mean_v2: g.mean_v2,
            mean_v2_err: raised(
                reliable(g.errors.status, g.errors.mean_v2_err),
                g.seeds.mean_v2,
            ),
            flatness: g.flatness,
            flatness_err: raised(
                reliable(g.errors.status, g.errors.flatness_err),
                g.seeds.flatness,
            ),
            status: status_name(g.errors.status),
        })
        .collect()
}

/// The camera groups of a stored `summary.json` text.
pub fn camera_estimates_from_json(text: &str) -> Result<Vec<GroupEstimate>, serde_json::Error> {
    let stored: StoredSummary = serde_json::from_str(text)?;
    Ok(stored
        .groups
        .into_iter()
        .filter(|g| g.kind == "camera")
        .filter_map(StoredGroup::estimate)
        .collect())
}

fn reliable(status: ErrorStatus, err: Option<f64>) -> Option<f64> {
    err.filter(|e| status == ErrorStatus::Reliable && e.is_finite())
}

/// The blocking error raised to the runs' scatter where that is larger.
fn raised(blocking: Option<f64>, scatter: Option<f64>) -> Option<f64> {
    blocking.map(|b| scatter.filter(|s| s.is_finite()).map_or(b, |s| b.max(s)))
}

fn status_name(status: ErrorStatus) -> String {
    serde_json::to_value(status)
        .ok()
        .and_then(|v| v.as_str().map(str::to_string))
        .unwrap_or_default()
}

/// The fields of `summary.json` a comparison reads.
#[derive(Deserialize)]
struct StoredSummary {
    groups: Vec<StoredGroup>,
}

#[derive(Deserialize)]
struct StoredGroup {
    kind: String,
    species: String,
    cut: StoredCut,
    samples: u64,
    mean_v2: Option<f64>,
    flatness: Option<f64>,
    errors: StoredErrors,
    seeds: StoredSeeds,
}

#[derive(Deserialize)]
struct StoredSeeds {
    mean_v2: Option<f64>,
    flatness: Option<f64>,
}

#[derive(Deserialize)]
#[serde(rename_all = "snake_case")]
enum StoredCut {
    All,
    Within { r_over_radius: f64 },
}

#[derive(Deserialize)]
struct StoredErrors {
    status: String,
    mean_v2_err: Option<f64>,
    flatness_err: Option<f64>,
}

impl StoredGroup {
    fn estimate(self) -> Option<GroupEstimate> {
        let species = match self.species.as_str() {
            "lower" => Species::Lower,
            "tracer" => Species::Tracer,
            _ => return None,
        };
        let trusted = self.errors.status == "reliable";
        Some(GroupEstimate {
            species,
            cut: match self.cut {
                StoredCut::All => None,
                StoredCut::Within { r_over_radius } => Some(r_over_radius),
            },
            samples: self.samples,
            mean_v2: self.mean_v2.unwrap_or(f64::NAN),
            mean_v2_err: raised(
                self.errors.mean_v2_err.filter(|_| trusted),
                self.seeds.mean_v2,
            ),
            flatness: self.flatness.unwrap_or(f64::NAN),
            flatness_err: raised(
                self.errors.flatness_err.filter(|_| trusted),
                self.seeds.flatness,
            ),
            status: self.errors.status,
        })
    }
}
