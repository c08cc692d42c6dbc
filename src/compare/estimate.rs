//! The numbers a comparison needs from one group, taken from a live [`Summary`] or from a
//! stored `summary.json` (where NaN was written as null).
//!
//! The error is the group's quoted error ([`crate::stats::plateau`]): the scatter of K >= 4
//! independent runs with K - 1 degrees of freedom, else the plateau of the blocking curve with
//! B - 1, else none. A stored summary is re-quoted from its stored blocking curve and per-run
//! values by the same code, so a reference written by an older version is judged by today's
//! rules (its stored status and errors are not trusted).

use crate::stats::blocking::LevelError;
use crate::stats::{
    errors_and_quote, ErrorSource, MergedMoments, RunValues, Species, Summary, VelocityKind,
};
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
    /// Standard error of <v^2> (m^2/s^2), the group's quoted error; None if it has none.
    pub mean_v2_err: Option<f64>,
    /// Flatness F (dimensionless); NaN without samples.
    pub flatness: f64,
    /// Standard error of F, as for `mean_v2_err`.
    pub flatness_err: Option<f64>,
    /// Degrees of freedom of both errors (K - 1 runs or B - 1 blocks).
    pub dof: Option<f64>,
    /// Where the errors come from.
    pub source: ErrorSource,
    /// Why (or why no error), in words.
    pub reason: String,
    /// Recorded frames per run the group would need for a blocking plateau, if it has none.
    pub frames_needed: Option<f64>,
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
            mean_v2_err: g.quoted.mean_v2_err,
            flatness: g.flatness,
            flatness_err: g.quoted.flatness_err,
            dof: g.quoted.dof,
            source: g.quoted.source,
            reason: g.quoted.reason.clone(),
            frames_needed: g.quoted.frames_needed,
        })
        .collect()
}

/// The camera groups of a stored `summary.json` text, re-quoted from their stored blocking
/// curves and per-run values.
pub fn camera_estimates_from_json(text: &str) -> Result<Vec<GroupEstimate>, serde_json::Error> {
    let stored: StoredSummary = serde_json::from_str(text)?;
    let dt = stored.frame_interval.unwrap_or(f64::NAN);
    Ok(stored
        .groups
        .into_iter()
        .filter(|g| g.kind == "camera")
        .filter_map(|g| g.estimate(dt))
        .collect())
}

/// The fields of `summary.json` a comparison reads.
#[derive(Deserialize)]
struct StoredSummary {
    frame_interval: Option<f64>,
    groups: Vec<StoredGroup>,
}

#[derive(Deserialize)]
struct StoredGroup {
    kind: String,
    species: String,
    cut: StoredCut,
    samples: u64,
    mean_v2: Option<f64>,
    mean_v4: Option<f64>,
    flatness: Option<f64>,
    levels: Vec<LevelError>,
    seeds: StoredSeeds,
}

#[derive(Deserialize)]
struct StoredSeeds {
    per_run: Vec<RunValues>,
}

#[derive(Deserialize)]
#[serde(rename_all = "snake_case")]
enum StoredCut {
    #[serde(rename = "full_cell", alias = "all")]
    All,
    Within {
        r_over_radius: f64,
    },
}

impl StoredGroup {
    fn estimate(self, dt: f64) -> Option<GroupEstimate> {
        let species = match self.species.as_str() {
            "lower" => Species::Lower,
            "tracer" => Species::Tracer,
            _ => return None,
        };
        let moments = MergedMoments {
            mean_v2: self.mean_v2.unwrap_or(f64::NAN),
            mean_v4: self.mean_v4.unwrap_or(f64::NAN),
            flatness: self.flatness.unwrap_or(f64::NAN),
        };
        let (_, quoted) = errors_and_quote(&self.levels, &self.seeds.per_run, moments, dt);
        Some(GroupEstimate {
            species,
            cut: match self.cut {
                StoredCut::All => None,
                StoredCut::Within { r_over_radius } => Some(r_over_radius),
            },
            samples: self.samples,
            mean_v2: moments.mean_v2,
            mean_v2_err: quoted.mean_v2_err,
            flatness: moments.flatness,
            flatness_err: quoted.flatness_err,
            dof: quoted.dof,
            source: quoted.source,
            reason: quoted.reason,
            frames_needed: quoted.frames_needed,
        })
    }
}
