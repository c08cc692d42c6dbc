//! "What moves the tracer's F": the stored sensitivity studies (`<root>/sensitivity/<study>/`,
//! `bilayer sweep` output) of what the paper leaves unstated: whether its Gamma = 2 is the rms
//! or the peak acceleration, the tracer's own friction, and the lower layer's coverage. Per
//! study: the question, a table of every point's full-cell values against the preset's stored
//! native reference (the difference in tracer F with its z), a figure where the swept values
//! are numbers, and the command that made it.
//!
//! A sweep directory is untrusted input: its `sweep.json` is read bounded, a point directory is
//! a plain name (`p00`) or the point is refused, and each point's result is read by
//! [`ResultDir::load`] with its own checks. A study that is not stored, or not readable, says
//! so in its place.

use super::build::heading;
use super::document::{Block, Table};
use super::figures::sweep::{paper_values, svg, Observables};
use super::figures::Figure;
use super::format::{value_pm, z_score};
use super::load::ResultDir;
use super::runs::sci_pm;
use crate::files::printable_line;
use crate::stats::Species;
use std::path::Path;

/// Largest `sweep.json` read (bytes): the base scene and a few hundred points.
const MAX_MANIFEST_BYTES: u64 = 4 << 20;

/// Points drawn or tabulated from one study at most (the stored ones hold 1 to 12).
const MAX_POINTS: usize = 64;

/// One stored study the section reads.
struct Study {
    /// Its directory under `<root>/sensitivity/`.
    dir: &'static str,
    /// The question it answers.
    question: &'static str,
    /// The preset it varies, whose stored native reference is the baseline.
    preset: &'static str,
}

/// The studies, in the order the section shows them.
const STUDIES: [Study; 4] = [
    Study {
        dir: "peak_s46_16x24",
        question: "Is the paper's Gamma = 2 the rms or the peak acceleration? The preset reads \
                   it as rms; this is s46 with Gamma_peak = 2 (drive.gamma_kind = \"peak\").",
        preset: "s46",
    },
    Study {
        dir: "friction_tracer_16x24",
        question: "The tracer's own friction (lower-tracer, tracer-plate and tracer-wall \
                   together), which the paper does not give for Delrin on steel: 0 and 0.1 \
                   against the preset's 0.3, at rms Gamma.",
        preset: "s46",
    },
    Study {
        dir: "peak_friction_tracer_16x24",
        question: "The tracer's own friction at peak Gamma.",
        preset: "s46",
    },
    Study {
        dir: "coverage_curve",
        question: "The lower layer's coverage: the number of lower spheres in the s46 cell \
                   (46 is the preset; the paper's defects are the missing spheres).",
        preset: "s46",
    },
];

/// The section: every study of [`STUDIES`] under `<root>/sensitivity/`.
pub fn sensitivity_findings(root: &Path) -> Vec<Block> {
    let mut blocks = vec![
        heading(2, "What moves the tracer's F: the sensitivity studies"),
        Block::Paragraph(
            "Native engine, one change at a time from the preset (`bilayer sweep`, stored under \
             `<root>/sensitivity/`; `reference/sensitivity/README.md` has every study). Full \
             cell, camera velocities, errors the scatter of the independent runs. ΔF is the \
             tracer's F minus the preset's stored native reference (independent runs: z = ΔF / \
             combined error). The studies were run with every sphere stepped, the reference \
             with closed-form free flight: the same map but for rounding \
             (`reference/equivalence/`)."
                .to_string(),
        ),
    ];
    for study in &STUDIES {
        blocks.push(heading(3, study.dir));
        blocks.push(Block::Paragraph(study.question.to_string()));
        match study_blocks(root, study) {
            Ok(found) => blocks.extend(found),
            Err(why) => blocks.push(Block::Paragraph(format!("Not shown: {why}."))),
        }
    }
    blocks
}

/// One point of a study: its values as given, its result.
struct StudyPoint {
    values: Vec<String>,
    overrides: String,
    result: ResultDir,
}

/// The table, figure and command of `study`, or why it cannot be shown.
fn study_blocks(root: &Path, study: &Study) -> Result<Vec<Block>, String> {
    let dir = root.join("sensitivity").join(study.dir);
    let manifest_path = dir.join("sweep.json");
    if !manifest_path.is_file() {
        return Err(format!("`{}` is not stored", manifest_path.display()));
    }
    let text = crate::files::read_text_bounded(&manifest_path, MAX_MANIFEST_BYTES, "a sweep.json")
        .map_err(|e| format!("`{}` cannot be read: {e}", manifest_path.display()))?;
    let manifest: serde_json::Value = serde_json::from_str(&text)
        .map_err(|e| format!("`{}` is not JSON: {e}", manifest_path.display()))?;
    let points = read_points(&dir, &manifest)?;
    let baseline = ResultDir::load_reference(&root.join(study.preset).join("native"))
        .map_err(|e| format!("the {} native reference: {e}", study.preset))?;
    let mut blocks = vec![Block::Table(points_table(study.preset, &baseline, &points))];
    if let Some(figure) = figure(study, &manifest, &points) {
        blocks.push(Block::Figure(figure));
    }
    let command = manifest["command"].as_str().unwrap_or("(not recorded)");
    blocks.push(Block::Paragraph(format!(
        "Made with `{}`.",
        printable_line(command).replace('`', "'")
    )));
    Ok(blocks)
}

/// The points of `manifest` and their results under `dir/points/<point>/result`.
fn read_points(dir: &Path, manifest: &serde_json::Value) -> Result<Vec<StudyPoint>, String> {
    let records = manifest["points"]
        .as_array()
        .ok_or("its sweep.json lists no points")?;
    if records.is_empty() || records.len() > MAX_POINTS {
        return Err(format!(
            "its sweep.json lists {} points (1 to {MAX_POINTS} are shown)",
            records.len()
        ));
    }
    records
        .iter()
        .enumerate()
        .map(|(i, record)| {
            let name = record["dir"].as_str().unwrap_or("");
            let plain = !name.is_empty()
                && name.len() <= 16
                && name.chars().all(|c| c.is_ascii_alphanumeric());
            if !plain {
                return Err(format!(
                    "point {i} of its sweep.json names the directory {:?}, not a plain name \
                     such as p00",
                    printable_line(name)
                ));
            }
            let strings = |key: &str| -> Vec<String> {
                record[key]
                    .as_array()
                    .map(|a| {
                        a.iter()
                            .map(|v| printable_line(v.as_str().unwrap_or("?")))
                            .collect()
                    })
                    .unwrap_or_default()
            };
            let result = ResultDir::load(&dir.join("points").join(name).join("result"))
                .map_err(|e| format!("point {name}: {e}"))?;
            Ok(StudyPoint {
                values: strings("values"),
                overrides: strings("overrides").join(" "),
                result,
            })
        })
        .collect()
}

/// The full-cell observables of `species` in `r`.
fn observed(r: &ResultDir, species: Species) -> Observables {
    Observables::of(&r.summary, species)
}

/// Every point's values and the preset's, with the difference in tracer F.
fn points_table(preset: &str, baseline: &ResultDir, points: &[StudyPoint]) -> Table {
    let mut table = Table::new(&[
        "point",
        "runs × s",
        "tracer F",
        "ΔF tracer (z)",
        "lower F",
        "tracer <v²> (m²/s²)",
        "lower <v²> (m²/s²)",
    ])
    .with_text_columns(&[0, 1]);
    let base = observed(baseline, Species::Tracer);
    let mut push = |label: String, r: &ResultDir, difference: String| {
        let (t, l) = (observed(r, Species::Tracer), observed(r, Species::Lower));
        table.push(vec![
            label.into(),
            format!("{} × {}", r.run.runs, r.run.sample_s).into(),
            value_pm(t.flatness, t.flatness_err).into(),
            difference.into(),
            value_pm(l.flatness, l.flatness_err).into(),
            sci_pm(t.mean_v2, t.mean_v2_err).into(),
            sci_pm(l.mean_v2, l.mean_v2_err).into(),
        ]);
    };
    push(
        format!("{preset} (stored native reference)"),
        baseline,
        "—".to_string(),
    );
    for p in points {
        let t = observed(&p.result, Species::Tracer);
        push(p.overrides.clone(), &p.result, difference(&t, &base));
    }
    table
}

/// "+0.076 (z +2.2)" for the tracer's F of `point` against `base`, or the difference alone
/// where either error is not quoted (no z then).
fn difference(point: &Observables, base: &Observables) -> String {
    let d = point.flatness - base.flatness;
    if !d.is_finite() {
        return "—".to_string();
    }
    match (point.flatness_err, base.flatness_err) {
        (Some(a), Some(b)) if a.is_finite() && b.is_finite() && a.hypot(b) > 0.0 => {
            format!("{d:+.3} (z {})", z_score(d / a.hypot(b)))
        }
        _ => format!("{d:+.3} (no error quoted: no z)"),
    }
}

/// The figure of a study whose first axis takes at least three numeric values.
fn figure(study: &Study, manifest: &serde_json::Value, points: &[StudyPoint]) -> Option<Figure> {
    let path = manifest["axes"][0]["path"].as_str()?;
    let xs: Vec<f64> = points
        .iter()
        .map(|p| p.values.first().and_then(|v| v.trim().parse::<f64>().ok()))
        .collect::<Option<Vec<f64>>>()?;
    if xs.len() < 3 || xs.iter().any(|x| !x.is_finite()) {
        return None;
    }
    let observed: Vec<[Observables; 2]> = points
        .iter()
        .map(|p| {
            [
                observed(&p.result, Species::Tracer),
                observed(&p.result, Species::Lower),
            ]
        })
        .collect();
    let drawn: Vec<[&Observables; 2]> = observed.iter().map(|[t, l]| [t, l]).collect();
    let label = printable_line(path);
    let paper = paper_values(study.preset);
    Some(Figure {
        file_name: format!("sensitivity-{}.svg", study.dir),
        caption: format!(
            "{}: full-cell F and <v²> of the tracer and the lower layer against {label}, with \
             the paper's simulation (solid) and the experiment (dashed).",
            study.dir
        ),
        svg: svg(
            &label,
            &xs,
            &drawn,
            &format!("{} (errors: quoted standard errors)", study.dir),
            &paper,
        ),
    })
}
