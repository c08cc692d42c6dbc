//! Writing results so that nothing is lost and nothing incomplete looks complete: files
//! atomically (temp file in the same directory, then rename); whole result directories through
//! a locked temporary directory swapped in when complete ([`StagedDir`], [`RunOutput`]); names
//! derived from data joined only as one plain path component ([`join_name`]).

mod error;
mod lock;
mod name;
mod result;
mod staged;
mod trajectory;

pub use error::OutputError;
pub use lock::{process_alive, DirLock, WhenLocked};
pub use name::{join_name, name_problem, UnsafeName};
pub use result::{
    ensure_result_target, write_marked_results, write_results, Completeness, RunOutput,
    RESULT_FILES,
};
pub use staged::{recover_interrupted, Recovery, StagedDir};
pub use trajectory::{
    is_vtu_frame_name, Radii, TrajectoryCsv, TrajectoryFiles, TrajectoryFormat, TrajectoryLammps,
    TrajectoryVtk, TRAJECTORY_CSV, TRAJECTORY_LAMMPS, TRAJECTORY_PVD, TRAJECTORY_VTU_DIR,
};

use serde::Serialize;
use std::io::Write;
use std::path::Path;

/// Writes `contents` to `path` atomically, creating the directory if needed.
pub fn write_atomic(path: &Path, contents: &[u8]) -> std::io::Result<()> {
    let dir = path
        .parent()
        .filter(|d| !d.as_os_str().is_empty())
        .unwrap_or(Path::new("."));
    std::fs::create_dir_all(dir)?;
    let mut tmp = tempfile::NamedTempFile::new_in(dir)?;
    // A temporary file is private (0600); a result file is for everyone who can read the folder.
    #[cfg(unix)]
    {
        use std::os::unix::fs::PermissionsExt;
        tmp.as_file()
            .set_permissions(std::fs::Permissions::from_mode(0o644))?;
    }
    tmp.write_all(contents)?;
    tmp.as_file().sync_all()?;
    tmp.persist(path).map_err(|e| e.error)?;
    Ok(())
}

/// Writes a value as pretty JSON, atomically.
pub fn write_json<T: Serialize + ?Sized>(path: &Path, value: &T) -> anyhow::Result<()> {
    let mut text = serde_json::to_string_pretty(value)?;
    text.push('\n');
    write_atomic(path, text.as_bytes())?;
    Ok(())
}

/// Writes serialisable rows as CSV with a header from the row type's field names,
/// atomically. Rows must be flat structs (numbers, strings, booleans, options: None is an
/// empty cell).
pub fn write_csv<T: Serialize>(path: &Path, rows: &[T]) -> anyhow::Result<()> {
    write_atomic(path, csv_text(rows)?.as_bytes())?;
    Ok(())
}

/// The CSV text of flat rows (see [`write_csv`]), written by the `csv` crate from the rows'
/// serde field names, so the header and the cells come from the same struct.
/// Every cell goes through [`spreadsheet_safe`].
pub fn csv_text<T: Serialize>(rows: &[T]) -> anyhow::Result<String> {
    let mut writer = csv::Writer::from_writer(Vec::new());
    for row in rows {
        writer.serialize(row)?;
    }
    let bytes = writer
        .into_inner()
        .map_err(|e| anyhow::anyhow!("writing CSV: {}", e.error()))?;
    let mut safe = csv::Writer::from_writer(Vec::new());
    let mut reader = csv::ReaderBuilder::new()
        .has_headers(false)
        .from_reader(bytes.as_slice());
    for record in reader.records() {
        let record = record?;
        safe.write_record(record.iter().map(|c| spreadsheet_safe(c).into_owned()))?;
    }
    let bytes = safe
        .into_inner()
        .map_err(|e| anyhow::anyhow!("writing CSV: {}", e.error()))?;
    Ok(String::from_utf8(bytes)?)
}

/// A CSV cell that a spreadsheet shows as text instead of running it as a formula: a cell
/// starting with `=`, `+`, `-`, `@`, a tab or a carriage return that is not a number gets a
/// leading `'` (names and values from data can be anything); numbers such as `-1.5e-6` stay
/// as they are, so pandas reads them as numbers.
pub fn spreadsheet_safe(cell: &str) -> std::borrow::Cow<'_, str> {
    let starts_formula = cell.starts_with(['=', '+', '-', '@', '\t', '\r']);
    if starts_formula && cell.parse::<f64>().is_err() {
        std::borrow::Cow::Owned(format!("'{cell}"))
    } else {
        std::borrow::Cow::Borrowed(cell)
    }
}

/// Writes a summary's files into `dir` (which must exist), each atomically: `summary.json`,
/// `stats.csv` and `pdf.csv` (their columns and units: [`crate::stats::output`]).
pub fn write_statistics(summary: &crate::stats::Summary, dir: &Path) -> std::io::Result<()> {
    use crate::stats::output::{pdf_csv, stats_csv};
    let json = serde_json::to_string_pretty(summary).map_err(std::io::Error::other)?;
    write_atomic(&dir.join("summary.json"), json.as_bytes())?;
    write_atomic(&dir.join("stats.csv"), stats_csv(summary).as_bytes())?;
    write_atomic(&dir.join("pdf.csv"), pdf_csv(summary).as_bytes())
}
