//! Writing a report: `report.html`, `report.md` and `figures/*.svg` into one directory.

use super::build::Report;
use super::error::ReportError;
use super::{html, markdown};
use crate::output::{join_name, write_atomic};
use std::path::{Path, PathBuf};

/// Writes the report into `out` (created if needed); returns the paths written. No file is
/// written through a symbolic link, and neither `out` nor `out/figures` may be one.
pub fn write_report(report: &Report, out: &Path) -> Result<Vec<PathBuf>, ReportError> {
    // Every figure's name is checked before anything is written.
    let figures_dir = out.join("figures");
    let figures = report
        .figures()
        .map(|f| Ok((join_name(&figures_dir, &f.file_name)?, &f.svg)))
        .collect::<Result<Vec<_>, ReportError>>()?;
    // `figures/` linked elsewhere would put the figures wherever it points: refused (by
    // name) before anything is written.
    if !figures.is_empty() {
        crate::files::ensure_dir(&figures_dir).map_err(|source| ReportError::Write {
            path: figures_dir.clone(),
            cause: source,
        })?;
    }
    let mut written = Vec::new();
    let mut put = |path: PathBuf, text: &str| -> Result<(), ReportError> {
        write_atomic(&path, text.as_bytes()).map_err(|source| ReportError::Write {
            path: path.clone(),
            cause: source,
        })?;
        written.push(path);
        Ok(())
    };
    put(
        out.join("report.html"),
        &html::render(&report.title, &report.blocks),
    )?;
    put(out.join("report.md"), &markdown::render(&report.blocks))?;
    for (path, svg) in figures {
        put(path, svg)?;
    }
    Ok(written)
}
