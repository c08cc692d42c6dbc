//! A comparison as a text table and as CSV rows.

use super::{Comparison, Quantity, Row, Verdict};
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

/// A human-readable table of `c`, one line per row, with a closing count of verdicts.
pub fn comparison_table(c: &Comparison) -> String {
    let mut out = format!(
        "{} vs {}: {} judged rows are the tests, per-test two-sided tail {:.2e} (Sidak, 1 % \
         family-wise); |z| critical = Student t at the row's dof ({:.2} for exact errors)\n\
         {:<7} {:>6} {:>6} {:>24} {:>24} {:>8} {:>7} {:>6} {:>6}  {}\n",
        c.a,
        c.b,
        c.effective_tests,
        c.per_test_tail,
        c.z_threshold,
        "species",
        "r/R",
        "stat",
        &c.a,
        &c.b,
        "rel diff",
        "z",
        "dof",
        "crit",
        "verdict"
    );
    for r in &c.rows {
        line(&mut out, r);
    }
    let count = |v| c.rows.iter().filter(|r| r.verdict == v).count();
    writeln!(
        out,
        "{} agree, {} disagree, {} not judged",
        count(Verdict::Agree),
        count(Verdict::Disagree),
        count(Verdict::NotJudged)
    )
    .expect("String write");
    out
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
        "{:<7} {:>6} {:>6} {:>24} {:>24} {:>+7.1}% {:>7} {:>6} {:>6}  {}",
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
