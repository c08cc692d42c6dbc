//! `sweep.csv`: one row per point, every swept parameter, every observable with its error,
//! samples and wall cost; written with the csv crate (readable by pandas: an error that
//! cannot be quoted is an empty field).

use super::{lower_coverage, Axis, Point};
use crate::ensemble::Ensemble;
pub use crate::report::figures::sweep::Observables;
use crate::stats::Species;
use std::path::Path;

/// One point's row (serialised with the field names below by `bilayer sweep --json`).
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct Row {
    /// The point's index.
    pub point: usize,
    /// Its directory under `points/`.
    pub dir: String,
    /// The swept values, in axis order, as given.
    pub values: Vec<String>,
    /// The lower layer's area fraction ([`lower_coverage`]).
    pub lower_coverage: f64,
    /// Runs merged.
    pub runs: usize,
    /// Recorded time of each run (s).
    pub sample_s: f64,
    /// The tracer.
    pub tracer: Observables,
    /// The lower layer.
    pub lower: Observables,
    /// Wall time of the runs' step loops, summed (s): the point's cost.
    pub wall_s: f64,
}

/// The row of `point` from its merged ensemble.
pub fn row(point: &Point, dir: &str, ensemble: &Ensemble) -> Row {
    Row {
        point: point.index,
        dir: dir.to_string(),
        values: point.values.clone(),
        lower_coverage: lower_coverage(&point.scene),
        runs: ensemble.runs.len(),
        sample_s: point.scene.time.sample,
        tracer: Observables::of(&ensemble.summary, Species::Tracer),
        lower: Observables::of(&ensemble.summary, Species::Lower),
        wall_s: ensemble.runs.iter().map(|r| r.wall_seconds).sum(),
    }
}

/// A finite number as the shortest text that reads back, anything else as an empty field.
fn field(x: Option<f64>) -> String {
    x.filter(|v| v.is_finite())
        .map_or(String::new(), |v| v.to_string())
}

/// A text cell from data (a path, a swept value as given) that a spreadsheet will not run.
fn safe(text: &str) -> String {
    crate::output::spreadsheet_safe(text).into_owned()
}

/// The CSV text of the table; text cells from data go through
/// [`crate::output::spreadsheet_safe`].
pub fn csv_text(axes: &[Axis], rows: &[Row]) -> Result<String, csv::Error> {
    let mut w = csv::Writer::from_writer(Vec::new());
    let mut header = vec!["point".to_string(), "dir".to_string()];
    header.extend(axes.iter().map(|a| safe(&a.path)));
    header.extend(["lower_coverage", "runs", "sample_s"].map(String::from));
    for species in ["tracer", "lower"] {
        for q in ["F", "F_err", "v2", "v2_err", "samples", "error_from"] {
            header.push(format!("{species}_{q}"));
        }
    }
    header.push("wall_s".to_string());
    w.write_record(&header)?;
    for r in rows {
        let mut rec = vec![r.point.to_string(), safe(&r.dir)];
        rec.extend(r.values.iter().map(|v| safe(v)));
        rec.extend([
            field(Some(r.lower_coverage)),
            r.runs.to_string(),
            field(Some(r.sample_s)),
        ]);
        for o in [&r.tracer, &r.lower] {
            rec.extend([
                field(Some(o.flatness)),
                field(o.flatness_err),
                field(Some(o.mean_v2)),
                field(o.mean_v2_err),
                o.samples.to_string(),
                o.error_from.to_string(),
            ]);
        }
        rec.push(field(Some(r.wall_s)));
        w.write_record(&rec)?;
    }
    let bytes = w.into_inner().map_err(|e| e.into_error())?;
    Ok(String::from_utf8(bytes).expect("csv of UTF-8 fields"))
}

/// Writes `sweep.csv` into `dir` atomically.
pub fn write(dir: &Path, axes: &[Axis], rows: &[Row]) -> anyhow::Result<()> {
    let text = csv_text(axes, rows)?;
    crate::output::write_text(&dir.join("sweep.csv"), &text)?;
    Ok(())
}
