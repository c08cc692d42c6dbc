//! Group-by-group comparison of two sets of camera statistics.

use super::threshold::{welch_dof, Family, FamilyThreshold, FAMILY_FALSE_ALARM, MIN_JUDGED_DOF};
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
    /// |z| at most the row's critical value.
    Agree,
    /// |z| above the row's critical value.
    Disagree,
    /// At least one side has no reliable error bar, or the combined error has fewer than
    /// [`MIN_JUDGED_DOF`] degrees of freedom: nothing is concluded.
    NotJudged,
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
    /// The family it is judged in: primary (full cell) or cuts.
    pub family: Family,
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
    /// Welch-Satterthwaite degrees of freedom of the combined error (None: infinite).
    pub dof: Option<f64>,
    /// |z| above which this row disagrees: the Student-t quantile at `dof` for its family's
    /// per-test tail; None when not judged.
    pub critical: Option<f64>,
    /// The verdict.
    pub verdict: Verdict,
}

/// All rows of a comparison of side a with side b.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Comparison {
    /// Name of side a (e.g. "native").
    pub a: String,
    /// Name of side b (e.g. "liggghts (reference)").
    pub b: String,
    /// Family-wise false-alarm probability of each family.
    pub family_wise: f64,
    /// The correction of each family, primary first: its judged rows, Sidak's per-test tail
    /// at the family-wise probability and the Gaussian critical |z|.
    pub families: Vec<FamilyThreshold>,
    /// Rows, in side a's group order; groups missing on side b are left out.
    pub rows: Vec<Row>,
}

impl Comparison {
    /// Rows that disagree.
    pub fn disagreements(&self) -> impl Iterator<Item = &Row> {
        self.rows.iter().filter(|r| r.verdict == Verdict::Disagree)
    }

    /// Rows that were not judged.
    pub fn not_judged(&self) -> impl Iterator<Item = &Row> {
        self.rows.iter().filter(|r| r.verdict == Verdict::NotJudged)
    }

    /// Rows that were judged (agree or disagree).
    pub fn judged(&self) -> impl Iterator<Item = &Row> {
        self.rows.iter().filter(|r| r.verdict != Verdict::NotJudged)
    }

    /// The family-wise probability in percent, rounded to nine decimals for printing.
    pub fn family_wise_percent(&self) -> f64 {
        (100.0 * self.family_wise * 1e9).round() / 1e9
    }

    /// The correction of `family`.
    pub fn family(&self, family: Family) -> &FamilyThreshold {
        self.families
            .iter()
            .find(|f| f.family == family)
            .expect("a comparison corrects every family")
    }

    /// The rows of `family`.
    pub fn rows_of(&self, family: Family) -> impl Iterator<Item = &Row> {
        self.rows.iter().filter(move |r| r.family == family)
    }

    /// The row of `species`, `cut` (None: full cell) and `quantity`.
    pub fn row(&self, species: Species, cut: Option<f64>, quantity: Quantity) -> Option<&Row> {
        self.rows
            .iter()
            .find(|r| r.species == species && same_cut(r.cut, cut) && r.quantity == quantity)
    }
}

/// Compares the groups of `a` with the matching groups (species and cut) of `b` at the
/// family-wise [`FAMILY_FALSE_ALARM`] ([`compare_at`]).
pub fn compare(a_name: &str, a: &[GroupEstimate], b_name: &str, b: &[GroupEstimate]) -> Comparison {
    compare_at(FAMILY_FALSE_ALARM, a_name, a, b_name, b)
}

/// Compares the groups of `a` with the matching groups (species and cut) of `b`: every row
/// both sides can judge is a test of its family (primary: the full cell; cuts), at a per-test
/// tail corrected (Sidak) for the family's judged rows at family-wise probability `alpha`,
/// and a Student-t critical value for each row's degrees of freedom (see
/// [`super::threshold`]).
pub fn compare_at(
    alpha: f64,
    a_name: &str,
    a: &[GroupEstimate],
    b_name: &str,
    b: &[GroupEstimate],
) -> Comparison {
    let mut rows: Vec<Row> = a
        .iter()
        .filter_map(|ga| {
            b.iter()
                .find(|gb| gb.species == ga.species && same_cut(gb.cut, ga.cut))
                .map(|gb| (ga, gb))
        })
        .flat_map(|(ga, gb)| [Quantity::MeanV2, Quantity::Flatness].map(|q| row(ga, gb, q)))
        .collect();
    let families: Vec<FamilyThreshold> = Family::ALL
        .map(|f| {
            let judged = rows.iter().filter(|r| r.family == f && r.z.is_some());
            FamilyThreshold::new(f, judged.count(), alpha)
        })
        .to_vec();
    for r in &mut rows {
        let threshold = families.iter().find(|f| f.family == r.family);
        if let (Some(z), Some(threshold)) = (r.z, threshold) {
            let critical = threshold.critical(r.dof);
            r.critical = Some(critical);
            r.verdict = if z.abs() <= critical {
                Verdict::Agree
            } else {
                Verdict::Disagree
            };
        }
    }
    Comparison {
        a: a_name.to_string(),
        b: b_name.to_string(),
        family_wise: alpha,
        families,
        rows,
    }
}

/// One row, not yet judged: z is given only when both errors exist and the combined error
/// has at least [`MIN_JUDGED_DOF`] degrees of freedom.
fn row(a: &GroupEstimate, b: &GroupEstimate, quantity: Quantity) -> Row {
    let (va, ea, vb, eb) = match quantity {
        Quantity::MeanV2 => (a.mean_v2, a.mean_v2_err, b.mean_v2, b.mean_v2_err),
        Quantity::Flatness => (a.flatness, a.flatness_err, b.flatness, b.flatness_err),
    };
    let diff = va - vb;
    let combined_err = ea
        .zip(eb)
        .map(|(x, y)| x.hypot(y))
        .filter(|e| *e > 0.0 && diff.is_finite());
    let dof = ea.zip(eb).and_then(|(x, y)| welch_dof(x, a.dof, y, b.dof));
    let enough_dof = dof.is_none_or(|d| d >= MIN_JUDGED_DOF);
    let z = combined_err.filter(|_| enough_dof).map(|e| diff / e);
    Row {
        species: a.species,
        cut: a.cut,
        quantity,
        family: Family::of_cut(a.cut),
        a: va,
        err_a: ea,
        b: vb,
        err_b: eb,
        diff,
        relative_diff: diff / vb,
        combined_err,
        z,
        dof,
        critical: None,
        verdict: Verdict::NotJudged,
    }
}

fn same_cut(x: Option<f64>, y: Option<f64>) -> bool {
    match (x, y) {
        (None, None) => true,
        (Some(p), Some(q)) => (p - q).abs() < 1e-9,
        _ => false,
    }
}
