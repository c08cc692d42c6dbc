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
pub fn csv_text<T: Serialize>(rows: &[T]) -> anyhow::Result<String> {
    let mut writer = csv::Writer::from_writer(Vec::new());
    for row in rows {
        writer.serialize(row)?;
    }
    let bytes = writer
        .into_inner()
        .map_err(|e| anyhow::anyhow!("writing CSV: {}", e.error()))?;
    Ok(String::from_utf8(bytes)?)
}
