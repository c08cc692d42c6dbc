//! Files for pandas and gnuplot (`summary.json`, `stats.csv`, `pdf.csv`) and a text table.
//!
//! CSV conventions: one header line, comma separated, no quoting (no field contains a comma);
//! `cut_r_over_R` is empty for the full cell; an unavailable error is an empty field and an
//! undefined moment is `NaN` (both read as NaN by pandas).

use super::groups::Cut;
use super::summary::{GroupSummary, Summary};
use crate::output::write_atomic;
use std::fmt::Write as _;
use std::path::Path;

/// Header of `stats.csv`.
pub const STATS_HEADER: &str = "kind,species,cut_r_over_R,samples,non_finite,mean_v,mean_v2,\
mean_v2_err,mean_v4,flatness,flatness_err,error_source,error_dof,n_eff,flatness_bias,\
flatness_bias_flagged,runs_chi2_p_mean_v2,runs_chi2_p_flatness,error_status,tau_int_s,block_frames,block_s,blocks,block_mean_v2_err,\
block_flatness_err,runs,seed_scatter_mean_v2,seed_scatter_flatness";

/// Header of `pdf.csv`.
pub const PDF_HEADER: &str = "kind,species,cut_r_over_R,v_over_sigma,pdf,gaussian";

/// Shortest round-trip text of x: plain notation for 1e-4 <= |x| < 1e15 (and 0), exponent
/// notation otherwise, so no field carries hundreds of zeros.
fn num(x: f64) -> String {
    if x == 0.0 || !x.is_finite() || (1e-4..1e15).contains(&x.abs()) {
        x.to_string()
    } else {
        format!("{x:e}")
    }
}

fn opt(value: Option<f64>) -> String {
    value.map_or(String::new(), num)
}

fn opt_count(value: Option<u64>) -> String {
    value.map_or(String::new(), |n| n.to_string())
}

fn cut_field(cut: &Cut) -> String {
    opt(cut.r_over_radius())
}

fn status_name(g: &GroupSummary) -> String {
    serde_json::to_value(g.errors.status)
        .ok()
        .and_then(|v| v.as_str().map(str::to_string))
        .unwrap_or_default()
}

fn source_name(g: &GroupSummary) -> String {
    serde_json::to_value(g.quoted.source)
        .ok()
        .and_then(|v| v.as_str().map(str::to_string))
        .unwrap_or_default()
}

/// `stats.csv`: one row per velocity kind x species x cut.
pub fn stats_csv(summary: &Summary) -> String {
    let mut out = format!("{STATS_HEADER}\n");
    for g in &summary.groups {
        let e = &g.errors;
        let fields = [
            g.kind.name().to_string(),
            g.species.name().to_string(),
            cut_field(&g.cut),
            g.samples.to_string(),
            g.non_finite.to_string(),
            num(g.mean_v),
            num(g.mean_v2),
            opt(g.quoted.mean_v2_err),
            num(g.mean_v4),
            num(g.flatness),
            opt(g.quoted.flatness_err),
            source_name(g),
            opt(g.quoted.dof),
            opt(g.quoted.n_eff),
            opt(g.quoted.flatness_bias),
            g.quoted.bias_flagged.to_string(),
            opt(g.quoted.consistency.map(|c| c.p_mean_v2)),
            opt(g.quoted.consistency.map(|c| c.p_flatness)),
            status_name(g),
            opt(e.tau_int_s),
            opt_count(e.block_frames),
            opt(e.block_s),
            opt_count(e.blocks),
            opt(e.mean_v2_err),
            opt(e.flatness_err),
            g.seeds.per_run.len().to_string(),
            opt(g.seeds.mean_v2),
            opt(g.seeds.flatness),
        ];
        out.push_str(&fields.join(","));
        out.push('\n');
    }
    out
}

/// `pdf.csv`: the rebinned pdf of every group, long format.
pub fn pdf_csv(summary: &Summary) -> String {
    let mut out = format!("{PDF_HEADER}\n");
    for g in &summary.groups {
        let (kind, species, cut) = (g.kind.name(), g.species.name(), cut_field(&g.cut));
        for p in &g.pdf {
            let (x, pdf, gauss) = (num(p.v_over_sigma), num(p.pdf), num(p.gaussian));
            writeln!(out, "{kind},{species},{cut},{x},{pdf},{gauss}").expect("String write");
        }
    }
    out
}

/// A human-readable table: kind, species, cut, samples, effective samples, <v^2> +- error,
/// F +- error, where the error comes from (runs' scatter or blocking plateau, with degrees of
/// freedom), tau_int and the plateau's block length; then the reasons for groups without an
/// error and a legend.
pub fn table(summary: &Summary) -> String {
    let mut out = format!(
        "{:<13} {:<7} {:>6} {:>10} {:>8} {:>23} {:>17} {:>12} {:>9} {:>7}\n",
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
    for g in &summary.groups {
        let cut = g
            .cut
            .r_over_radius()
            .map_or("all".to_string(), |f| f.to_string());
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
        let block = opt_count(g.errors.block_frames);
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
            "{:<13} {:<7} {:>6} {:>10} {:>8} {:>23} {:>17} {:>12} {:>9} {:>7}",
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

/// Writes `summary.json`, `stats.csv` and `pdf.csv` into `dir` (which must exist).
pub fn write_outputs(summary: &Summary, dir: &Path) -> std::io::Result<()> {
    let json = serde_json::to_string_pretty(summary).map_err(std::io::Error::other)?;
    write_atomic(&dir.join("summary.json"), json.as_bytes())?;
    write_atomic(&dir.join("stats.csv"), stats_csv(summary).as_bytes())?;
    write_atomic(&dir.join("pdf.csv"), pdf_csv(summary).as_bytes())
}
