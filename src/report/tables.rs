//! The report's tables: statistics per code, differences between codes, provenance.

use super::comparison::camera_groups;
use super::document::{Cell, Table};
use super::format::{scientific, significant, to_decimals_of, value_pm, z_score};
use super::load::ResultDir;
use crate::compare::{Comparison, Quantity, Verdict};
use crate::stats::{Cut, ErrorSource, ErrorStatus, GroupSummary, Species};

/// m^2/s^2 -> mm^2/s^2.
const MM2_PER_M2: f64 = 1e6;

/// Camera-velocity statistics of one result: per species and cut, samples, <v^2> and F with
/// their quoted errors, the effective number of samples, and what the errors rest on.
pub fn statistics_table(result: &ResultDir) -> Table {
    let mut table = Table::new(&[
        "species",
        "r/R",
        "samples",
        "N_eff",
        "<v²> (mm²/s²)",
        "F",
        "error bars",
    ])
    .with_text_columns(&[6]);
    for g in camera_groups(&result.summary) {
        table.push(vec![
            species_cell(g.species),
            cut_cell(&g.cut),
            g.samples.to_string().into(),
            g.quoted
                .n_eff
                .map_or("—".to_string(), |n| significant(n, 2))
                .into(),
            value_pm(
                g.mean_v2 * MM2_PER_M2,
                g.quoted.mean_v2_err.map(|e| e * MM2_PER_M2),
            )
            .into(),
            value_pm(g.flatness, g.quoted.flatness_err).into(),
            error_note(g).into(),
        ]);
    }
    table
}

/// The rows of a comparison: per species, cut and quantity the difference a - b, its combined
/// error, z, the degrees of freedom, the critical |z| and the verdict; disagreements are
/// emphasised.
pub fn comparison_table(c: &Comparison) -> Table {
    let mut table = Table::new(&[
        "species",
        "r/R",
        "quantity",
        "a − b",
        "± combined",
        "z",
        "dof",
        "critical |z|",
        "verdict",
    ])
    .with_text_columns(&[2, 8]);
    for r in &c.rows {
        let scale = match r.quantity {
            Quantity::MeanV2 => MM2_PER_M2,
            Quantity::Flatness => 1.0,
        };
        let (diff, err) = (r.diff * scale, r.combined_err.map(|e| e * scale));
        let value = match err.filter(|e| *e > 0.0) {
            Some(e) => to_decimals_of(diff, e),
            None => significant(diff, 4),
        };
        let disagree = r.verdict == Verdict::Disagree;
        table.push(vec![
            species_cell(r.species),
            cut_cell_of(r.cut),
            match r.quantity {
                Quantity::MeanV2 => "<v²> (mm²/s²)",
                Quantity::Flatness => "F",
            }
            .into(),
            value.into(),
            err.map_or("—".to_string(), |e| significant(e, 2)).into(),
            r.z.map_or(Cell::from("—"), |z| Cell {
                text: z_score(z),
                strong: disagree,
            }),
            r.dof.map_or("∞".to_string(), |d| format!("{d:.0}")).into(),
            r.critical
                .map_or("—".to_string(), |t| significant(t, 3))
                .into(),
            Cell {
                text: match r.verdict {
                    Verdict::Agree => "agree",
                    Verdict::Disagree => "disagree",
                    Verdict::NotJudged => "not judged",
                }
                .to_string(),
                strong: disagree,
            },
        ]);
    }
    table
}

/// One sentence on a comparison: how many rows were judged, how many disagree, at which
/// family-wise false-alarm rate.
pub fn comparison_verdict(c: &Comparison) -> String {
    let count = |v| c.rows.iter().filter(|r| r.verdict == v).count();
    let (agree, disagree, unjudged) = (
        count(Verdict::Agree),
        count(Verdict::Disagree),
        count(Verdict::NotJudged),
    );
    let judged = agree + disagree;
    if judged == 0 {
        return format!(
            "Nothing judged: none of the {} differences has a reliable error on both sides.",
            c.rows.len()
        );
    }
    format!(
        "{disagree} of {judged} judged differences disagree (bold), {agree} agree; {unjudged} not \
         judged (no reliable error on one side). Every judged row is a test: per-test two-sided \
         tail {} (Sidak, 1 % family-wise), critical |z| from Student t at the row's degrees of \
         freedom ({} for exact errors).",
        significant(c.per_test_tail, 2),
        significant(c.z_threshold, 3)
    )
}

fn species_cell(species: Species) -> Cell {
    species.name().into()
}

fn cut_cell(cut: &Cut) -> Cell {
    cut_cell_of(cut.r_over_radius())
}

fn cut_cell_of(r_over_radius: Option<f64>) -> Cell {
    r_over_radius
        .map_or("full cell".to_string(), |r| r.to_string())
        .into()
}

/// What the quoted error rests on, or why there is none; the blocking plateau and tau_int;
/// a flag where F's finite-sample bias is not negligible against its error.
fn error_note(g: &GroupSummary) -> String {
    let e = &g.errors;
    let tau = e.tau_int_s.map_or(String::new(), |t| {
        let bound = if e.status == ErrorStatus::Reliable {
            ""
        } else {
            " or more"
        };
        format!("; τ_int = {} s{bound}", significant(t, 2))
    });
    let plateau = match e.status {
        ErrorStatus::Reliable => format!(
            "plateau at {} blocks of {} s",
            e.blocks.unwrap_or(0),
            significant(e.block_s.unwrap_or(f64::NAN), 2)
        ),
        ErrorStatus::TooFewBlocks => "blocking: too few blocks".to_string(),
        ErrorStatus::NoPlateau => "blocking: no plateau".to_string(),
        ErrorStatus::CorrelationBeyondWindow => "blocking: correlation beyond window".to_string(),
        ErrorStatus::NoCorrelationTime => "no variance".to_string(),
    };
    let q = &g.quoted;
    let source = match q.source {
        ErrorSource::Runs => format!("runs' scatter ({} dof)", q.dof.unwrap_or(0.0)),
        ErrorSource::Blocking => format!("blocking ({} dof)", q.dof.unwrap_or(0.0)),
        ErrorSource::None => format!("none: {}", q.reason),
    };
    let bias = match (q.bias_flagged, q.flatness_bias) {
        (true, Some(b)) => format!("; F bias ≈ {} not negligible", significant(b, 2)),
        _ => String::new(),
    };
    format!("{source}; {plateau}{tau}{bias}")
}

/// The provenance of one result: code and version, bilayer version, scene and hash, runs,
/// time step, durations, frames and samples, wall time.
pub fn provenance_table(result: &ResultDir) -> Table {
    let r = &result.run;
    let mut table = Table::new(&["field", "value"]).with_text_columns(&[1]);
    let versions: Vec<&str> = r.runs.iter().map(|e| e.detail.as_str()).collect();
    let seeds: Vec<String> = r.runs.iter().map(|e| e.run.to_string()).collect();
    let frames: u64 = r.runs.iter().map(|e| e.frames).sum();
    let steps: u64 = r.runs.iter().map(|e| e.steps).sum();
    let loop_wall: f64 = r.runs.iter().map(|e| e.wall_seconds).sum();
    let scene_check = if result.scene_matches_record() {
        "matches scene.toml"
    } else {
        "differs from scene.toml as read now: the file was edited, or the scene format changed since the run"
    };
    let rows = [
        ("directory", format!("{}", result.path.display())),
        ("code", r.code.clone()),
        ("code version / engine", unique_join(&versions)),
        ("bilayer version", r.bilayer_version.clone()),
        ("scene", r.scene.clone()),
        (
            "scene sha256",
            format!("{} ({scene_check})", r.scene_sha256),
        ),
        ("placement seed", result.scene.seed.to_string()),
        (
            "runs (seed streams)",
            format!("{} ({})", r.runs.len(), seeds.join(", ")),
        ),
        ("dt (s)", scientific(r.dt_s, 4)),
        ("frame interval (s)", significant(r.frame_interval_s, 5)),
        (
            "settle + transient + sample (s)",
            format!("{} + {} + {}", r.settle_s, r.transient_s, r.sample_s),
        ),
        ("steps, all runs", steps.to_string()),
        (
            "frames, all runs",
            format!("{frames} (summary: {})", result.summary.frames),
        ),
        ("camera samples, full cell", full_cell_samples(result)),
        (
            "wall time (s)",
            format!(
                "{} (step loops: {})",
                significant(r.wall_seconds, 3),
                significant(loop_wall, 3)
            ),
        ),
    ];
    for (field, value) in rows {
        table.push(vec![field.into(), value.into()]);
    }
    table
}

/// "lower N, tracer M": camera samples (vx and vy pooled) of the full cell.
fn full_cell_samples(result: &ResultDir) -> String {
    let parts: Vec<String> = camera_groups(&result.summary)
        .filter(|g| g.cut == Cut::All)
        .map(|g| format!("{} {}", g.species.name(), g.samples))
        .collect();
    parts.join(", ")
}

/// The distinct strings in order, joined by "; ".
fn unique_join(items: &[&str]) -> String {
    let mut seen: Vec<&str> = Vec::new();
    for i in items {
        if !seen.contains(i) {
            seen.push(i);
        }
    }
    seen.join("; ")
}
