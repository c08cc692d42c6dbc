//! A comparison as a text table and as CSV rows.

use super::{Comparison, Family, Quantity, Row, Verdict};
use serde::Serialize;
use std::fmt::Write;

/// One CSV row of a comparison (`write_csv` / `csv_text` in [`crate::output`]).
#[derive(Debug, Clone, Serialize)]
pub struct CsvRow {
    /// Side a's name.
    pub a: String,
    /// Side b's name.
    pub b: String,
    /// lower or tracer.
    pub species: &'static str,
    /// r/R of the cut, empty for the full cell.
    pub cut: Option<f64>,
    /// mean_v2 or flatness.
    pub quantity: Quantity,
    /// primary (full cell) or cuts: the family the row is judged in.
    pub family: Family,
    /// Side a's value.
    pub value_a: f64,
    /// Side a's standard error.
    pub err_a: Option<f64>,
    /// Side b's value.
    pub value_b: f64,
    /// Side b's standard error.
    pub err_b: Option<f64>,
    /// a - b.
    pub diff: f64,
    /// (a - b) / b.
    pub relative_diff: f64,
    /// sqrt(err_a^2 + err_b^2).
    pub combined_err: Option<f64>,
    /// diff / combined_err.
    pub z: Option<f64>,
    /// Degrees of freedom of the combined error (empty: infinite or not judged).
    pub dof: Option<f64>,
    /// |z| above which the row disagrees (empty when not judged).
    pub critical: Option<f64>,
    /// agree, disagree or not_judged.
    pub verdict: Verdict,
}

/// The rows of `c` for CSV output.
pub fn csv_rows(c: &Comparison) -> Vec<CsvRow> {
    c.rows
        .iter()
        .map(|r| CsvRow {
            a: c.a.clone(),
            b: c.b.clone(),
            species: r.species.name(),
            cut: r.cut,
            quantity: r.quantity,
            family: r.family,
            value_a: r.a,
            err_a: r.err_a,
            value_b: r.b,
            err_b: r.err_b,
            diff: r.diff,
            relative_diff: r.relative_diff,
            combined_err: r.combined_err,
            z: r.z,
            dof: r.dof,
            critical: r.critical,
            verdict: r.verdict,
        })
        .collect()
}

/// A human-readable table of `c`: the correction of each family, one line per row (with its
/// family), and a closing count of verdicts per family.
pub fn comparison_table(c: &Comparison) -> String {
    let mut out = format!(
        "{} vs {}: two families, each Sidak-corrected at {} % family-wise; |z| critical = \
         Student t at the row's dof\n",
        c.a,
        c.b,
        c.family_wise_percent()
    );
    for f in &c.families {
        writeln!(
            out,
            "  {:<7} {}: {} test(s), per-test two-sided tail {:.2e} ({:.2} for exact errors)",
            f.family.name(),
            family_scope(f.family),
            f.tests,
            f.per_test_tail,
            f.z_threshold
        )
        .expect("String write");
    }
    writeln!(
        out,
        "{:<7} {:<7} {:>6} {:>6} {:>24} {:>24} {:>8} {:>7} {:>6} {:>6}  verdict",
        "family", "species", "r/R", "stat", &c.a, &c.b, "rel diff", "z", "dof", "crit"
    )
    .expect("String write");
    for r in &c.rows {
        line(&mut out, r);
    }
    let counts: Vec<String> = Family::ALL
        .iter()
        .map(|&f| format!("{}: {}", f.name(), verdict_counts(c.rows_of(f))))
        .collect();
    writeln!(
        out,
        "{}; all: {}",
        counts.join("; "),
        verdict_counts(c.rows.iter())
    )
    .expect("String write");
    out
}

/// What a family holds, in words.
pub fn family_scope(family: Family) -> &'static str {
    match family {
        Family::Primary => "(full cell: lower and tracer <v^2> and F)",
        Family::Cuts => "(radial cuts: nested discs, correlated)",
    }
}

/// "A agree, D disagree, N not judged" of `rows`.
fn verdict_counts<'a>(rows: impl Iterator<Item = &'a Row>) -> String {
    let mut n = [0usize; 3];
    for r in rows {
        n[match r.verdict {
            Verdict::Agree => 0,
            Verdict::Disagree => 1,
            Verdict::NotJudged => 2,
        }] += 1;
    }
    format!("{} agree, {} disagree, {} not judged", n[0], n[1], n[2])
}

fn line(out: &mut String, r: &Row) {
    let cut = r
        .cut
        .map_or(crate::stats::FULL_CELL.to_string(), |f| f.to_string());
    let z = r.z.map_or("-".to_string(), |z| format!("{z:+.2}"));
    let dof = r.dof.map_or("inf".to_string(), |d| format!("{d:.0}"));
    let critical = r.critical.map_or("-".to_string(), |t| format!("{t:.2}"));
    let verdict = match r.verdict {
        Verdict::Agree => "agree",
        Verdict::Disagree => "DISAGREE",
        Verdict::NotJudged => "not judged",
    };
    writeln!(
        out,
        "{:<7} {:<7} {:>6} {:>6} {:>24} {:>24} {:>+7.1}% {:>7} {:>6} {:>6}  {}",
        r.family.name(),
        r.species.name(),
        cut,
        r.quantity.name(),
        value(r.quantity, r.a, r.err_a),
        value(r.quantity, r.b, r.err_b),
        100.0 * r.relative_diff,
        z,
        dof,
        critical,
        verdict
    )
    .expect("String write");
}

fn value(q: Quantity, v: f64, err: Option<f64>) -> String {
    match (q, err) {
        (Quantity::MeanV2, Some(e)) => format!("{v:.4e} +- {e:.1e}"),
        (Quantity::MeanV2, None) => format!("{v:.4e} (no err)"),
        (Quantity::Flatness, Some(e)) => format!("{v:.4} +- {e:.4}"),
        (Quantity::Flatness, None) => format!("{v:.4} (no err)"),
    }
}
