//! Writing a report: `report.html`, `report.md` and `figures/*.svg` into one directory.

use super::build::Report;
use super::error::ReportError;
use super::{html, markdown};
use crate::output::write_atomic;
use std::path::{Path, PathBuf};

/// Writes the report into `out` (created if needed); returns the paths written.
pub fn write_report(report: &Report, out: &Path) -> Result<Vec<PathBuf>, ReportError> {
    let mut written = Vec::new();
    let mut put = |path: PathBuf, text: &str| -> Result<(), ReportError> {
        write_atomic(&path, text.as_bytes()).map_err(|source| ReportError::Write {
            path: path.clone(),
            source,
        })?;
        written.push(path);
        Ok(())
    };
    put(
        out.join("report.html"),
        &html::render(&report.title, &report.blocks),
    )?;
    put(out.join("report.md"), &markdown::render(&report.blocks))?;
    for f in report.figures() {
        put(out.join("figures").join(&f.file_name), &f.svg)?;
    }
    Ok(written)
}
