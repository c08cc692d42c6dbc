//! Writing results so that nothing is lost and nothing incomplete looks complete: files
//! atomically (temp file in the same directory, then rename); whole result directories through
//! a locked temporary directory swapped in when complete ([`StagedDir`], [`RunOutput`]); names
//! derived from data joined only as one plain path component ([`join_name`]).

mod error;
mod lock;
mod name;
mod result;
mod staged;

pub use error::OutputError;
pub use lock::{process_alive, DirLock, WhenLocked};
pub use name::{join_name, name_problem, UnsafeName};
pub use result::{ensure_result_target, write_results, Completeness, RunOutput, RESULT_FILES};
pub use staged::{recover_interrupted, Recovery, StagedDir};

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

/// Writes serialisable rows as CSV with a header from the first row's field names, atomically.
/// Rows must serialise to flat JSON objects (numbers, strings, booleans).
pub fn write_csv<T: Serialize>(path: &Path, rows: &[T]) -> anyhow::Result<()> {
    write_atomic(path, csv_text(rows)?.as_bytes())?;
    Ok(())
}

/// The CSV text of flat rows (see [`write_csv`]).
pub fn csv_text<T: Serialize>(rows: &[T]) -> anyhow::Result<String> {
    let mut out = String::new();
    for (k, row) in rows.iter().enumerate() {
        let serde_json::Value::Object(map) = serde_json::to_value(row)? else {
            anyhow::bail!("CSV rows must be objects");
        };
        if k == 0 {
            out.push_str(&map.keys().cloned().collect::<Vec<_>>().join(","));
            out.push('\n');
        }
        let cells: Vec<String> = map
            .values()
            .map(|v| match v {
                serde_json::Value::String(s) if s.contains([',', '"', '\n']) => {
                    format!("\"{}\"", s.replace('"', "\"\""))
                }
                serde_json::Value::String(s) => s.clone(),
                serde_json::Value::Null => String::new(),
                other => other.to_string(),
            })
            .collect();
        out.push_str(&cells.join(","));
        out.push('\n');
    }
    Ok(out)
}

/// A frame sink writing every particle of every frame as CSV rows
/// `time_s,step,id,species,x_m,y_m,z_m,vx_m_s,vy_m_s,vz_m_s` (pandas/gnuplot-ready).
pub struct TrajectoryCsv<W: Write> {
    out: W,
    error: Option<std::io::Error>,
}

impl<W: Write> TrajectoryCsv<W> {
    /// Starts the file with its header line.
    pub fn new(mut out: W) -> std::io::Result<Self> {
        writeln!(
            out,
            "time_s,step,id,species,x_m,y_m,z_m,vx_m_s,vy_m_s,vz_m_s"
        )?;
        Ok(TrajectoryCsv { out, error: None })
    }

    /// Flushes and reports the first write error, if any.
    pub fn finish(mut self) -> std::io::Result<()> {
        match self.error.take() {
            Some(e) => Err(e),
            None => self.out.flush(),
        }
    }
}

impl<W: Write> crate::trajectory::FrameSink for TrajectoryCsv<W> {
    fn frame(
        &mut self,
        header: &crate::trajectory::TrajectoryHeader,
        frame: &crate::trajectory::Frame,
    ) -> Result<(), crate::trajectory::FrameError> {
        if self.error.is_some() {
            return Ok(());
        }
        for (id, (x, v)) in frame.positions.iter().zip(&frame.velocities).enumerate() {
            let species = if id < header.n_lower {
                "lower"
            } else {
                "tracer"
            };
            let row = writeln!(
                self.out,
                "{},{},{id},{species},{},{},{},{},{},{}",
                frame.time, frame.step, x[0], x[1], x[2], v[0], v[1], v[2]
            );
            if let Err(e) = row {
                self.error = Some(e);
                return Ok(());
            }
        }
        Ok(())
    }
}
