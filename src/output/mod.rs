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
    RESULT_FILES, RESULT_WRITTEN,
};
pub use staged::{recover_interrupted, Recovery, StagedDir, Written};
pub use trajectory::{
    is_vtu_frame_name, Radii, TrajectoryCsv, TrajectoryFiles, TrajectoryFormat, TrajectoryLammps,
    TrajectoryVtk, TRAJECTORY_CSV, TRAJECTORY_LAMMPS, TRAJECTORY_PVD, TRAJECTORY_VTU_DIR,
};

use anyhow::Context as _;
use serde::Serialize;
use std::io::Write;
use std::path::Path;

/// Writes `contents` to `path` atomically, creating the directory if needed. Refuses a
/// symbolic link at `path` or as its directory ([`crate::files::LINK_REFUSED`]): the rename
/// would replace a link at `path` rather than write through it, but a planted link is
/// reported, not silently replaced.
pub fn write_atomic(path: &Path, contents: &[u8]) -> std::io::Result<()> {
    let dir = path
        .parent()
        .filter(|d| !d.as_os_str().is_empty())
        .unwrap_or(Path::new("."));
    // A linked directory is named: the caller's error names only the file.
    crate::files::ensure_dir(dir)
        .map_err(|e| std::io::Error::new(e.kind(), format!("{}: {e}", dir.display())))?;
    crate::files::refuse_link(path)?;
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
    crate::files::refuse_link(path)?;
    tmp.persist(path).map_err(|e| e.error)?;
    Ok(())
}

/// [`write_atomic`] with an error that names `path` (for callers without an error type of
/// their own that names it).
pub fn write_text(path: &Path, text: &str) -> anyhow::Result<()> {
    write_atomic(path, text.as_bytes()).with_context(|| path.display().to_string())
}

/// Writes a value as pretty JSON, atomically; the error names `path`.
pub fn write_json<T: Serialize + ?Sized>(path: &Path, value: &T) -> anyhow::Result<()> {
    write_json_atomic(path, value).with_context(|| path.display().to_string())
}

/// [`write_json`] with an error that does not name `path`, for callers whose error type
/// names it.
pub fn write_json_atomic<T: Serialize + ?Sized>(path: &Path, value: &T) -> std::io::Result<()> {
    let mut text = serde_json::to_string_pretty(value).map_err(std::io::Error::other)?;
    text.push('\n');
    write_atomic(path, text.as_bytes())
}

/// Writes serialisable rows as CSV with a header from the row type's field names,
/// atomically; the error names `path`. Rows must be flat structs (numbers, strings, booleans,
/// options: None is an empty cell).
pub fn write_csv<T: Serialize>(path: &Path, rows: &[T]) -> anyhow::Result<()> {
    write_text(path, &csv_text(rows)?)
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
