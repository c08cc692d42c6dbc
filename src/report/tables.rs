//! The report's tables: statistics per code, differences between codes, provenance.

use super::comparison::{camera_groups, CutComparison, Difference, Z_FLAG};
use super::document::{Cell, Table};
use super::format::{scientific, significant, to_decimals_of, value_pm, z_score};
use super::load::ResultDir;
use crate::stats::{Cut, ErrorStatus, GroupSummary, Species};

/// m^2/s^2 -> mm^2/s^2.
const MM2_PER_M2: f64 = 1e6;

/// Camera-velocity statistics of one result: per species and cut, samples, <v^2> and F with
/// their errors, and what limits the errors.
pub fn statistics_table(result: &ResultDir) -> Table {
    let mut table = Table::new(&[
        "species",
        "r/R",
        "samples",
        "<v²> (mm²/s²)",
        "F",
        "error bars",
    ])
    .with_text_columns(&[5]);
    for g in camera_groups(&result.summary) {
        table.push(vec![
            species_cell(g.species),
            cut_cell(&g.cut),
            g.samples.to_string().into(),
            value_pm(
                g.mean_v2 * MM2_PER_M2,
                g.errors.mean_v2_err.map(|e| e * MM2_PER_M2),
            )
            .into(),
            value_pm(g.flatness, g.errors.flatness_err).into(),
            error_note(g).into(),
        ]);
    }
    table
}

/// Differences a - b of <v^2> and F per species and cut, with the combined error and z;
/// |z| > [`Z_FLAG`] is emphasised.
pub fn comparison_table(rows: &[CutComparison]) -> Table {
    let mut table = Table::new(&[
        "species",
        "r/R",
        "Δ<v²> (mm²/s²)",
        "± combined (mm²/s²)",
        "z of <v²>",
        "ΔF",
        "± combined",
        "z of F",
    ]);
    for c in rows {
        let v2 = scaled(c.mean_v2, MM2_PER_M2);
        let mut row = vec![species_cell(c.species), cut_cell(&c.cut)];
        row.extend(difference_cells(&v2));
        row.extend(difference_cells(&c.flatness));
        table.push(row);
    }
    table
}

/// One sentence on a comparison: how many z-scores exist and how many exceed the flag.
pub fn comparison_verdict(rows: &[CutComparison]) -> String {
    let zs: Vec<f64> = rows
        .iter()
        .flat_map(|c| [c.mean_v2.z, c.flatness.z])
        .flatten()
        .collect();
    let missing = 2 * rows.len() - zs.len();
    let missing_note = match missing {
        0 => String::new(),
        n => format!(
            " {n} of {} differences have no z-score (an error bar is missing).",
            2 * rows.len()
        ),
    };
    let Some(worst) = zs.iter().copied().map(f64::abs).reduce(f64::max) else {
        return format!("No z-scores: no pair of values has two error bars.{missing_note}");
    };
    let flagged = zs.iter().filter(|z| z.abs() > Z_FLAG).count();
    format!(
        "{flagged} of {} z-scores exceed {Z_FLAG} in magnitude (bold); the largest |z| is {}. \
         Independent Gaussian errors would give {:.2} by chance (the cuts are nested, so \
         their differences are correlated).{missing_note}",
        zs.len(),
        significant(worst, 3),
        zs.len() as f64 * 0.0027
    )
}

fn scaled(d: Difference, factor: f64) -> Difference {
    Difference {
        value: d.value * factor,
        combined_err: d.combined_err.map(|e| e * factor),
        z: d.z,
    }
}

fn difference_cells(d: &Difference) -> [Cell; 3] {
    let err = d.combined_err.filter(|e| *e > 0.0);
    let value = match err {
        Some(e) => to_decimals_of(d.value, e),
        None => significant(d.value, 4),
    };
    let err_text = err.map_or("—".to_string(), |e| significant(e, 2));
    let z = match d.z {
        Some(z) => Cell {
            text: z_score(z),
            strong: z.abs() > Z_FLAG,
        },
        None => Cell::from("—"),
    };
    [value.into(), err_text.into(), z]
}

fn species_cell(species: Species) -> Cell {
    species.name().into()
}

fn cut_cell(cut: &Cut) -> Cell {
    cut.r_over_radius()
        .map_or("full cell".to_string(), |r| r.to_string())
        .into()
}

/// What the error bars rest on, or why there are none.
fn error_note(g: &GroupSummary) -> String {
    let e = &g.errors;
    let tau = e.tau_int_s.map_or(String::new(), |t| {
        format!("τ_int = {} s", significant(t, 2))
    });
    match e.status {
        ErrorStatus::Reliable => format!(
            "{} blocks of {} s; {tau}",
            e.blocks.unwrap_or(0),
            significant(e.block_s.unwrap_or(f64::NAN), 2)
        ),
        ErrorStatus::TooFewBlocks => format!("none: too few blocks; {tau}"),
        ErrorStatus::CorrelationBeyondWindow => {
            format!("none: correlation beyond window; {tau} or more")
        }
        ErrorStatus::NoCorrelationTime => "none: no variance".to_string(),
    }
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
