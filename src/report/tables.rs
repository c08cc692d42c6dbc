//! The report's tables: statistics per code, differences between codes, provenance.

use super::comparison::camera_groups;
use super::document::{Cell, Table};
use super::format::{scientific, significant, to_decimals_of, value_pm, z_score};
use super::load::{Origin, ResultDir};
use super::runs::sci_pm;
use crate::compare::{Comparison, Family, Quantity, Verdict};
use crate::stats::{Cut, ErrorSource, ErrorStatus, GroupSummary, Species};

/// Camera-velocity statistics of one result: per species and cut, samples, <v^2> and F with
/// their quoted errors, the effective number of samples, and what the errors rest on.
pub fn statistics_table(result: &ResultDir) -> Table {
    let mut table = Table::new(&[
        "species",
        "r/R",
        "samples",
        "N_eff",
        "<v²> (m²/s²)",
        "F",
        "error bars",
    ])
    .with_text_columns(&[6]);
    let full_samples = |g: &GroupSummary| {
        camera_groups(&result.summary)
            .find(|f| f.species == g.species && f.cut == Cut::All)
            .map(|f| f.samples)
    };
    for g in camera_groups(&result.summary) {
        if g.cut != Cut::All && g.samples > 0 && full_samples(g) == Some(g.samples) {
            // The tracer's outer cut: its centre never passes that radius (it stays its own
            // radius from the wall), so the row would repeat the full cell's.
            table.push(vec![
                species_cell(g.species),
                cut_cell(&g.cut),
                g.samples.to_string().into(),
                "".into(),
                "".into(),
                "".into(),
                format!(
                    "the {} samples: the centre never passes this radius",
                    crate::stats::FULL_CELL
                )
                .into(),
            ]);
            continue;
        }
        table.push(vec![
            species_cell(g.species),
            cut_cell(&g.cut),
            g.samples.to_string().into(),
            g.quoted
                .n_eff
                .map_or("—".to_string(), |n| significant(n, 2))
                .into(),
            sci_pm(g.mean_v2, g.quoted.mean_v2_err).into(),
            value_pm(g.flatness, g.quoted.flatness_err).into(),
            error_note(g).into(),
        ]);
    }
    table
}

/// The rows of a comparison: per family, species, cut and quantity the difference a - b, its
/// combined error, z, the degrees of freedom, the critical |z| and the verdict; disagreements
/// are emphasised.
pub fn comparison_table(c: &Comparison) -> Table {
    let mut table = Table::new(&[
        "family",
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
    .with_text_columns(&[1, 3, 9]);
    for r in &c.rows {
        let (diff, err) = (r.diff, r.combined_err);
        let value = match (r.quantity, err.filter(|e| *e > 0.0)) {
            (Quantity::Flatness, Some(e)) => to_decimals_of(diff, e),
            (Quantity::Flatness, None) => significant(diff, 4),
            (Quantity::MeanV2, _) => scientific(diff, 3),
        };
        let disagree = r.verdict == Verdict::Disagree;
        table.push(vec![
            r.family.name().into(),
            species_cell(r.species),
            cut_cell_of(r.cut),
            match r.quantity {
                Quantity::MeanV2 => "<v²> (m²/s²)",
                Quantity::Flatness => "F",
            }
            .into(),
            value.into(),
            err.map_or("—".to_string(), |e| match r.quantity {
                Quantity::Flatness => significant(e, 2),
                Quantity::MeanV2 => scientific(e, 2),
            })
            .into(),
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

/// A paragraph on a comparison: per family how many rows were judged and how many disagree,
/// at which per-test tail, and why the full cell and the cuts are judged apart.
pub fn comparison_verdict(c: &Comparison) -> String {
    let judged = c.judged().count();
    if judged == 0 {
        return format!(
            "Nothing judged: none of the {} differences has a reliable error on both sides.",
            c.rows.len()
        );
    }
    let families: Vec<String> = Family::ALL.iter().map(|&f| family_sentence(c, f)).collect();
    format!(
        "{} Each family is Sidak-corrected on its own at {} % family-wise; the critical |z| is \
         Student t's at the row's degrees of freedom. The four full-cell observables are the \
         primary family because they are the numbers a run is read for: judged together with the \
         radial cuts (nested discs, strongly correlated, yet counted as independent tests) as \
         one family of 28 rows in a circular cell, their critical |z| was about 4 and a 3.6σ \
         difference in the tracer's F agreed.",
        families.join(" "),
        c.family_wise_percent()
    )
}

/// "Primary family (full cell): D of J judged differences disagree (bold), A agree; N not
/// judged; per-test tail P (Z for exact errors)."
fn family_sentence(c: &Comparison, family: Family) -> String {
    let count = |v| c.rows_of(family).filter(|r| r.verdict == v).count();
    let (agree, disagree, unjudged) = (
        count(Verdict::Agree),
        count(Verdict::Disagree),
        count(Verdict::NotJudged),
    );
    let f = c.family(family);
    let name = match family {
        Family::Primary => "Primary family (full cell)",
        Family::Cuts => "Cuts family (radial cuts)",
    };
    format!(
        "{name}: {disagree} of {} judged differences disagree (bold), {agree} agree; {unjudged} \
         not judged (no reliable error on one side); per-test two-sided tail {} ({} for exact \
         errors).",
        agree + disagree,
        significant(f.per_test_tail, 2),
        significant(f.z_threshold, 3)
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
        .map_or(crate::stats::FULL_CELL.to_string(), |r| r.to_string())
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

/// The provenance of one result: where it is, code and versions, git commit, scene and
/// hashes, runs and seed streams, plan, time step, durations, frames and samples, wall time,
/// machine, date and the command that makes it again.
pub fn provenance_table(result: &ResultDir) -> Table {
    let r = &result.run;
    let mut table = Table::new(&["field", "value"]).with_text_columns(&[1]);
    let details: Vec<&str> = r.run_records.iter().map(|e| e.detail.as_str()).collect();
    let seeds: Vec<String> = match r.run_records.is_empty() {
        true => (0..r.runs).map(|k| k.to_string()).collect(),
        false => r.run_records.iter().map(|e| e.run.to_string()).collect(),
    };
    let loop_wall: f64 = r.run_wall_seconds.iter().sum();
    let unknown = || "not recorded".to_string();
    let scene_file = match result.origin {
        Origin::Run => "scene.toml",
        Origin::Reference => "the recorded scene_toml",
    };
    let scene_check = if result.scene_matches_record() {
        format!("matches {scene_file}")
    } else {
        format!(
            "differs from {scene_file} as read now: the file was edited, or the scene format \
             changed since the run"
        )
    };
    let mut rows = vec![
        ("directory", format!("{}", result.path.display())),
        (
            "kind",
            match result.origin {
                Origin::Run => "output of `bilayer run` (run.json)",
                Origin::Reference => "stored reference (provenance.json)",
            }
            .to_string(),
        ),
        ("code", r.code.clone()),
        (
            "code version",
            r.code_version.clone().unwrap_or_else(unknown),
        ),
        ("bilayer version", r.bilayer_version.clone()),
        (
            "git commit",
            match (&r.git_commit, r.git_dirty) {
                (Some(c), Some(true)) => format!("{c} (with uncommitted changes)"),
                (Some(c), _) => c.clone(),
                (None, _) => unknown(),
            },
        ),
        ("scene", r.scene.clone()),
        (
            "scene sha256",
            format!("{} ({scene_check})", r.scene_sha256),
        ),
        (
            "deck/script sha256",
            r.inputs_sha256
                .clone()
                .unwrap_or_else(|| "none (the native engine has no input file)".to_string()),
        ),
        ("placement seed", result.scene.seed.to_string()),
        (
            "runs (seed streams)",
            format!("{} ({})", r.runs, seeds.join(", ")),
        ),
        (
            "job plan",
            match (&r.plan_id, r.plan_chunks) {
                (Some(id), Some(n)) => format!("{id}, {n} chunks merged"),
                (Some(id), None) => id.clone(),
                _ => "none (runs made in one process)".to_string(),
            },
        ),
        ("dt (s)", scientific(r.dt_s, 4)),
        ("frame interval (s)", significant(r.frame_interval_s, 5)),
        (
            "settle + transient + sample (s)",
            format!("{} + {} + {}", r.settle_s, r.transient_s, r.sample_s),
        ),
        (
            "frames, all runs",
            format!("{} (summary: {})", r.frames, result.summary.frames),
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
        (
            "machine",
            format!(
                "{}, {} thread(s)",
                r.host.clone().unwrap_or_else(unknown),
                r.threads.map_or_else(unknown, |t| t.to_string())
            ),
        ),
        ("date (UTC)", r.date_utc.clone().unwrap_or_else(unknown)),
        ("reproduce with", format!("`{}`", r.reproduce_command())),
    ];
    if !details.is_empty() {
        rows.insert(4, ("engine / code detail", unique_join(&details)));
    }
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
