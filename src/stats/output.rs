//! Files for pandas and gnuplot (`summary.json`, `stats.csv`, `pdf.csv`) and a text table.
//!
//! Units are SI everywhere (terminal, CSV, JSON and the report): velocities in m/s, <v^2> in
//! m^2/s^2, <v^4> in m^4/s^4, times in s; flatness is dimensionless.
//!
//! CSV conventions: written by the `csv` crate from one serde row type per file, so the header
//! and the rows cannot drift apart. Column `cut` names the region: [`FULL_CELL`] or the r/R of
//! a radial cut, so a pandas `groupby("cut")` keeps the full-cell rows; `cut_r_over_R` is the
//! same r/R as a number (empty for the full cell, which has no radius in a periodic box). An
//! unavailable value or an undefined moment (the flatness of a frozen layer, 0/0) is an empty
//! field, which pandas reads as NaN; no field holds `NaN` or `inf` (summary.json says why a
//! flatness is undefined, `flatness_undefined`); counts are integers (a count column with an empty field reads as float in pandas
//! unless read with dtype `Int64`).

use super::groups::{Cut, VelocityKind, FULL_CELL};
use super::summary::{GroupSummary, Summary};
use crate::output::write_atomic;
use serde::Serialize;
use std::fmt::Write as _;
use std::path::Path;

/// Header of `stats.csv` (the field names of [`StatsRow`]).
pub const STATS_HEADER: &str = "kind,species,cut,cut_r_over_R,samples,non_finite,mean_v,mean_v2,\
mean_v2_err,mean_v4,flatness,flatness_err,error_source,error_dof,n_eff,flatness_bias,\
flatness_bias_flagged,runs_chi2_p_mean_v2,runs_chi2_p_flatness,error_status,tau_int_s,block_frames,block_s,blocks,block_mean_v2_err,\
block_flatness_err,runs,seed_scatter_mean_v2,seed_scatter_flatness";

/// Header of `pdf.csv` (the field names of [`PdfRow`]).
pub const PDF_HEADER: &str = "kind,species,cut,cut_r_over_R,v_over_sigma,pdf,gaussian";

/// A number as CSV text: shortest round-trip, plain notation for 1e-4 <= |x| < 1e15 (and 0),
/// exponent notation otherwise, so no field carries hundreds of zeros.
#[derive(Debug, Clone, Copy)]
struct Num(f64);

impl Serialize for Num {
    fn serialize<S: serde::Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        let x = self.0;
        if !x.is_finite() {
            s.serialize_none()
        } else if x == 0.0 || (1e-4..1e15).contains(&x.abs()) {
            s.collect_str(&x)
        } else {
            s.collect_str(&format_args!("{x:e}"))
        }
    }
}

/// One row of `stats.csv`: a velocity kind x species x cut (units: see the module doc).
#[derive(Serialize)]
struct StatsRow {
    kind: &'static str,
    species: &'static str,
    cut: String,
    #[serde(rename = "cut_r_over_R")]
    cut_r_over_r: Option<Num>,
    samples: u64,
    non_finite: u64,
    mean_v: Num,
    mean_v2: Num,
    mean_v2_err: Option<Num>,
    mean_v4: Num,
    flatness: Num,
    flatness_err: Option<Num>,
    error_source: String,
    /// Degrees of freedom: K - 1 runs or B - 1 blocks, a whole number.
    error_dof: Option<u64>,
    n_eff: Option<Num>,
    flatness_bias: Option<Num>,
    flatness_bias_flagged: bool,
    runs_chi2_p_mean_v2: Option<Num>,
    runs_chi2_p_flatness: Option<Num>,
    error_status: String,
    tau_int_s: Option<Num>,
    block_frames: Option<u64>,
    block_s: Option<Num>,
    blocks: Option<u64>,
    block_mean_v2_err: Option<Num>,
    block_flatness_err: Option<Num>,
    runs: usize,
    seed_scatter_mean_v2: Option<Num>,
    seed_scatter_flatness: Option<Num>,
}

/// One row of `pdf.csv`: a point of a group's rebinned pdf.
#[derive(Serialize)]
struct PdfRow {
    kind: &'static str,
    species: &'static str,
    cut: String,
    #[serde(rename = "cut_r_over_R")]
    cut_r_over_r: Option<Num>,
    v_over_sigma: Num,
    pdf: Num,
    gaussian: Num,
}

/// How a cut is named in every output: [`FULL_CELL`] or its r/R.
pub fn cut_name(cut: &Cut) -> String {
    cut.r_over_radius()
        .map_or(FULL_CELL.to_string(), |r| r.to_string())
}

fn num(value: Option<f64>) -> Option<Num> {
    value.map(Num)
}

/// The serde name of a unit enum value (error status, error source).
fn serde_name<T: Serialize>(value: &T) -> String {
    serde_json::to_value(value)
        .ok()
        .and_then(|v| v.as_str().map(str::to_string))
        .unwrap_or_default()
}

fn source_name(g: &GroupSummary) -> String {
    serde_name(&g.quoted.source)
}

fn stats_row(g: &GroupSummary) -> StatsRow {
    let e = &g.errors;
    let q = &g.quoted;
    StatsRow {
        kind: g.kind.name(),
        species: g.species.name(),
        cut: cut_name(&g.cut),
        cut_r_over_r: num(g.cut.r_over_radius()),
        samples: g.samples,
        non_finite: g.non_finite,
        mean_v: Num(g.mean_v),
        mean_v2: Num(g.mean_v2),
        mean_v2_err: num(q.mean_v2_err),
        mean_v4: Num(g.mean_v4),
        flatness: Num(g.flatness),
        flatness_err: num(q.flatness_err),
        error_source: source_name(g),
        error_dof: q.dof.map(|d| d.round() as u64),
        n_eff: num(q.n_eff),
        flatness_bias: num(q.flatness_bias),
        flatness_bias_flagged: q.bias_flagged,
        runs_chi2_p_mean_v2: num(q.consistency.map(|c| c.p_mean_v2)),
        runs_chi2_p_flatness: num(q.consistency.map(|c| c.p_flatness)),
        error_status: serde_name(&e.status),
        tau_int_s: num(e.tau_int_s),
        block_frames: e.block_frames,
        block_s: num(e.block_s),
        blocks: e.blocks,
        block_mean_v2_err: num(e.mean_v2_err),
        block_flatness_err: num(e.flatness_err),
        runs: g.seeds.per_run.len(),
        seed_scatter_mean_v2: num(g.seeds.mean_v2),
        seed_scatter_flatness: num(g.seeds.flatness),
    }
}

/// The CSV text of `rows` with its header line (also when there are no rows).
fn csv_text<R: Serialize>(header: &str, rows: impl Iterator<Item = R>) -> String {
    let mut writer = csv::WriterBuilder::new()
        .has_headers(false)
        .from_writer(Vec::new());
    writer
        .write_record(header.split(','))
        .expect("writing CSV into memory");
    for row in rows {
        writer.serialize(row).expect("writing CSV into memory");
    }
    let bytes = writer.into_inner().expect("writing CSV into memory");
    String::from_utf8(bytes).expect("CSV of UTF-8 fields")
}

/// `stats.csv`: one row per velocity kind x species x cut.
pub fn stats_csv(summary: &Summary) -> String {
    csv_text(STATS_HEADER, summary.groups.iter().map(stats_row))
}

/// `pdf.csv`: the rebinned pdf of every group, long format.
pub fn pdf_csv(summary: &Summary) -> String {
    let rows = summary.groups.iter().flat_map(|g| {
        g.pdf.iter().map(move |p| PdfRow {
            kind: g.kind.name(),
            species: g.species.name(),
            cut: cut_name(&g.cut),
            cut_r_over_r: num(g.cut.r_over_radius()),
            v_over_sigma: Num(p.v_over_sigma),
            pdf: Num(p.pdf),
            gaussian: Num(p.gaussian),
        })
    });
    csv_text(PDF_HEADER, rows)
}

/// The default terminal table: camera velocities only ([`table_of`]).
pub fn table(summary: &Summary) -> String {
    table_of(summary, &[VelocityKind::Camera])
}

/// A human-readable table of the groups of velocity `kinds`: kind, species, cut, samples,
/// effective samples, <v^2> +- error (m^2/s^2), F +- error, where the error comes from (runs'
/// scatter or blocking plateau, with degrees of freedom), tau_int and the plateau's block
/// length; then a line on what the velocities are, the reasons for groups without an error and
/// a legend. A radial cut holding exactly the samples of the full cell (the tracer's outer
/// cuts: its centre stays more than its radius from the wall) is not repeated but named.
pub fn table_of(summary: &Summary, kinds: &[VelocityKind]) -> String {
    let mut out = format!(
        "{:<13} {:<7} {:>9} {:>10} {:>8} {:>23} {:>17} {:>12} {:>9} {:>7}\n",
        "kind",
        "species",
        "r/R",
        "samples",
        "N_eff",
        "<v^2> +- err m2/s2",
        "F +- err",
        "error from",
        "tau fr",
        "block"
    );
    let mut notes = Vec::new();
    let mut same_as_full = Vec::new();
    for g in summary.groups.iter().filter(|g| kinds.contains(&g.kind)) {
        let cut = cut_name(&g.cut);
        if g.cut != Cut::All && g.samples > 0 && same_samples_as_full_cell(summary, g) {
            same_as_full.push(format!(
                "{} {} r/R = {cut}",
                g.kind.name(),
                g.species.name()
            ));
            continue;
        }
        let q = &g.quoted;
        let v2 = match q.mean_v2_err {
            Some(err) => format!("{:.4e} +- {:.1e}", g.mean_v2, err),
            None => format!("{:.4e}", g.mean_v2),
        };
        let mut flatness = match q.flatness_err {
            Some(err) => format!("{:.4} +- {:.4}", g.flatness, err),
            None => format!("{:.4}", g.flatness),
        };
        if q.bias_flagged {
            flatness.push('*');
        }
        let source = match (q.source, q.dof) {
            (super::ErrorSource::None, _) | (_, None) => "none".to_string(),
            (_, Some(d)) => format!("{} {d:.0}", source_name(g)),
        };
        let tau = g.errors.tau_int_frames.map_or("-".to_string(), |t| {
            let bound = if g.errors.block_frames.is_some() {
                ""
            } else {
                ">"
            };
            format!("{bound}{t:.1}")
        });
        let block = g
            .errors
            .block_frames
            .map_or(String::new(), |n| n.to_string());
        let label = format!("{} {} {cut}", g.kind.name(), g.species.name());
        if q.source == super::ErrorSource::None && g.samples > 0 {
            notes.push(format!("{label}: no error: {}", q.reason));
        }
        if let Some(c) = q.consistency.filter(|c| !c.consistent()) {
            notes.push(format!(
                "{label}: the {} runs scatter beyond their own blocking errors (chi^2 p = {:.1e} for \
                 <v^2>, {:.1e} for F): one run's blocking error would be too small",
                c.runs, c.p_mean_v2, c.p_flatness
            ));
        }
        if q.bias_flagged {
            notes.push(format!(
                "{label}: F's finite-sample bias ~ {:.2e} (-2F/N_eff) is not negligible against its error",
                q.flatness_bias.unwrap_or(f64::NAN)
            ));
        }
        writeln!(
            out,
            "{:<13} {:<7} {:>9} {:>10} {:>8} {:>23} {:>17} {:>12} {:>9} {:>7}",
            g.kind.name(),
            g.species.name(),
            cut,
            g.samples,
            q.n_eff.map_or("-".to_string(), |n| format!("{n:.0}")),
            v2,
            flatness,
            source,
            tau,
            if block.is_empty() {
                "-".to_string()
            } else {
                block
            },
        )
        .expect("String write");
    }
    if !same_as_full.is_empty() {
        notes.insert(
            0,
            format!(
                "{}: the same samples as the {FULL_CELL} row (the centre never passes that \
                 radius: a sphere's centre stays its radius from the wall), not repeated",
                same_as_full.join(", ")
            ),
        );
    }
    notes.insert(0, velocity_line(kinds));
    for n in notes {
        writeln!(out, "{n}").expect("String write");
    }
    out.push_str(
        "errors: 'runs K-1' = scatter of K independent runs (K-1 dof), 'blocking B-1' = plateau of \
         the blocking curve (B blocks); tau fr = tau_int in frames from the blocking curve (> a \
         lower bound without plateau); block = plateau block length (frames); * = F bias flagged\n",
    );
    out
}

/// What the velocities of the table are.
fn velocity_line(kinds: &[VelocityKind]) -> String {
    let camera = "camera = displacement between consecutive frames over the frame interval, as \
                  the 955 fps camera measures it";
    let instantaneous = "instantaneous = the code's own velocity at the frame";
    match kinds {
        [VelocityKind::Camera] => format!(
            "velocities: {camera}, vx and vy pooled (the instantaneous ones: --instantaneous; all \
             are in stats.csv)"
        ),
        _ => format!("velocities: {camera}; {instantaneous}; vx and vy pooled"),
    }
}

/// Whether group `g` (a radial cut) has exactly the samples of its kind's and species' full
/// cell.
fn same_samples_as_full_cell(summary: &Summary, g: &GroupSummary) -> bool {
    summary
        .group(g.kind, g.species, Cut::All)
        .is_some_and(|full| {
            full.samples == g.samples && full.mean_v2.to_bits() == g.mean_v2.to_bits()
        })
}

/// Writes `summary.json`, `stats.csv` and `pdf.csv` into `dir` (which must exist).
pub fn write_outputs(summary: &Summary, dir: &Path) -> std::io::Result<()> {
    let json = serde_json::to_string_pretty(summary).map_err(std::io::Error::other)?;
    write_atomic(&dir.join("summary.json"), json.as_bytes())?;
    write_atomic(&dir.join("stats.csv"), stats_csv(summary).as_bytes())?;
    write_atomic(&dir.join("pdf.csv"), pdf_csv(summary).as_bytes())
}
