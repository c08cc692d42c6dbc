//! Group-by-group comparison of two sets of camera statistics.

use super::threshold::{effective_tests, sidak_z, FAMILY_FALSE_ALARM};
use super::GroupEstimate;
use crate::stats::Species;
use serde::Serialize;

/// Which statistic a row compares.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Quantity {
    /// <v^2> (m^2/s^2).
    MeanV2,
    /// Flatness F = <v^4>/<v^2>^2 (dimensionless).
    Flatness,
}

impl Quantity {
    /// Name in tables and files.
    pub fn name(self) -> &'static str {
        match self {
            Quantity::MeanV2 => "<v^2>",
            Quantity::Flatness => "F",
        }
    }
}

/// The outcome of one row.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Verdict {
    /// |z| at most the threshold.
    Agree,
    /// |z| above the threshold.
    Disagree,
    /// At least one side has no reliable error bar: nothing is concluded.
    NoErrorBar,
}

/// One species x cut x quantity.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Row {
    /// Which particles.
    pub species: Species,
    /// r/R of the cut, None for the full cell.
    pub cut: Option<f64>,
    /// Which statistic.
    pub quantity: Quantity,
    /// Value of side a (m^2/s^2 for <v^2>, dimensionless for F).
    pub a: f64,
    /// Its standard error, if reliable.
    pub err_a: Option<f64>,
    /// Value of side b.
    pub b: f64,
    /// Its standard error, if reliable.
    pub err_b: Option<f64>,
    /// a - b.
    pub diff: f64,
    /// (a - b) / b.
    pub relative_diff: f64,
    /// sqrt(err_a^2 + err_b^2), if both errors are reliable.
    pub combined_err: Option<f64>,
    /// diff / combined_err.
    pub z: Option<f64>,
    /// The verdict at the comparison's threshold.
    pub verdict: Verdict,
}

/// All rows of a comparison of side a with side b.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Comparison {
    /// Name of side a (e.g. "native").
    pub a: String,
    /// Name of side b (e.g. "liggghts (reference)").
    pub b: String,
    /// |z| above which a row disagrees.
    pub z_threshold: f64,
    /// Effective independent tests the threshold was corrected for.
    pub effective_tests: usize,
    /// Rows, in side a's group order; groups missing on side b are left out.
    pub rows: Vec<Row>,
}

impl Comparison {
    /// Rows that disagree.
    pub fn disagreements(&self) -> impl Iterator<Item = &Row> {
        self.rows.iter().filter(|r| r.verdict == Verdict::Disagree)
    }

    /// Rows without an error bar.
    pub fn without_error_bar(&self) -> impl Iterator<Item = &Row> {
        self.rows
            .iter()
            .filter(|r| r.verdict == Verdict::NoErrorBar)
    }

    /// The row of `species`, `cut` (None: full cell) and `quantity`.
    pub fn row(&self, species: Species, cut: Option<f64>, quantity: Quantity) -> Option<&Row> {
        self.rows
            .iter()
            .find(|r| r.species == species && same_cut(r.cut, cut) && r.quantity == quantity)
    }
}

/// Compares the groups of `a` with the matching groups (species and cut) of `b`, at the
/// Sidak threshold for their effective number of independent tests (see
/// [`super::threshold`]).
pub fn compare(a_name: &str, a: &[GroupEstimate], b_name: &str, b: &[GroupEstimate]) -> Comparison {
    let pairs: Vec<(&GroupEstimate, &GroupEstimate)> = a
        .iter()
        .filter_map(|ga| {
            b.iter()
                .find(|gb| gb.species == ga.species && same_cut(gb.cut, ga.cut))
                .map(|gb| (ga, gb))
        })
        .collect();
    let tests = effective_tests_of(&pairs);
    let z_threshold = sidak_z(FAMILY_FALSE_ALARM, tests);
    let rows = pairs
        .iter()
        .flat_map(|(ga, gb)| {
            [Quantity::MeanV2, Quantity::Flatness].map(|q| row(ga, gb, q, z_threshold))
        })
        .collect();
    Comparison {
        a: a_name.to_string(),
        b: b_name.to_string(),
        z_threshold,
        effective_tests: tests,
        rows,
    }
}

fn effective_tests_of(pairs: &[(&GroupEstimate, &GroupEstimate)]) -> usize {
    let species = [Species::Lower, Species::Tracer]
        .iter()
        .filter(|s| pairs.iter().any(|(g, _)| g.species == **s))
        .count();
    let cuts = pairs
        .iter()
        .filter(|(g, _)| g.species == pairs[0].0.species && g.cut.is_some())
        .count();
    effective_tests(species, 2, cuts)
}

fn row(a: &GroupEstimate, b: &GroupEstimate, quantity: Quantity, z_threshold: f64) -> Row {
    let (va, ea, vb, eb) = match quantity {
        Quantity::MeanV2 => (a.mean_v2, a.mean_v2_err, b.mean_v2, b.mean_v2_err),
        Quantity::Flatness => (a.flatness, a.flatness_err, b.flatness, b.flatness_err),
    };
    let diff = va - vb;
    let combined_err = ea
        .zip(eb)
        .map(|(x, y)| x.hypot(y))
        .filter(|e| *e > 0.0 && diff.is_finite());
    let z = combined_err.map(|e| diff / e);
    let verdict = match z {
        None => Verdict::NoErrorBar,
        Some(z) if z.abs() <= z_threshold => Verdict::Agree,
        Some(_) => Verdict::Disagree,
    };
    Row {
        species: a.species,
        cut: a.cut,
        quantity,
        a: va,
        err_a: ea,
        b: vb,
        err_b: eb,
        diff,
        relative_diff: diff / vb,
        combined_err,
        z,
        verdict,
    }
}

fn same_cut(x: Option<f64>, y: Option<f64>) -> bool {
    match (x, y) {
        (None, None) => true,
        (Some(p), Some(q)) => (p - q).abs() < 1e-9,
        _ => false,
    }
}
