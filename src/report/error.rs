//! Why a report could not be made: every message names the file and what to do.

use std::path::PathBuf;

/// The hint for a directory that lacks what `bilayer run` writes.
const NOT_A_RUN: &str = "is it an output directory of `bilayer run`? \
Make one with `bilayer run SCENE --out DIR`";
/// The hint for a file that does not parse.
const REWRITE: &str = "it was edited or written by another bilayer version: \
run `bilayer run` into the directory again";

/// A failure to read the result directories or to write the report.
#[derive(Debug, thiserror::Error)]
pub enum ReportError {
    /// A result directory given on the command line does not exist.
    #[error("{}: no such directory; give the --out directory of a `bilayer run`", path.display())]
    NoDirectory {
        /// The path as given.
        path: PathBuf,
    },
    /// A result directory lacks one of its files.
    #[error("{}: missing; {NOT_A_RUN}", path.display())]
    Missing {
        /// The file that is not there.
        path: PathBuf,
    },
    /// A file exists but cannot be read (or is not a regular file, or is larger than any
    /// bilayer writes).
    #[error("{}: cannot be read ({cause}){}", path.display(), unreadable_hint(.cause))]
    Unreadable {
        /// The file.
        path: PathBuf,
        /// The operating system's reason.
        cause: std::io::Error,
    },
    /// A file does not parse as what `bilayer run` writes.
    #[error("{}: malformed {what} ({message}); {REWRITE}", path.display())]
    Malformed {
        /// The file.
        path: PathBuf,
        /// What the file should hold ("statistics summary", "provenance record", "scene").
        what: &'static str,
        /// The parser's message.
        message: String,
    },
    /// A result directory is not marked complete in its run.json.
    #[error(
        "{}: not a complete result of `bilayer run` ({reason}); its files may be cut short or \
         from different runs, so it is not reported: run `bilayer run SCENE --out DIR` into it \
         again",
        dir.display()
    )]
    Incomplete {
        /// The result directory.
        dir: PathBuf,
        /// What run.json says, or that it says nothing.
        reason: String,
    },
    /// A name from a result directory (its scene name) or a figure name is not one plain
    /// path component.
    #[error(transparent)]
    Name(#[from] crate::output::UnsafeName),
    /// A stored reference could not be read or does not check (its summary.json against its
    /// recorder.json).
    #[error(transparent)]
    Reference(#[from] crate::reference::ReferenceError),
    /// A report file could not be written.
    #[error("{}: cannot be written ({cause}); check that the --out directory is writable", path.display())]
    Write {
        /// The file.
        path: PathBuf,
        /// The operating system's reason.
        cause: std::io::Error,
    },
}

/// What to do about a file that cannot be read: only a permission problem is one of
/// permissions; a FIFO, a device or an oversized file says what is wrong itself.
fn unreadable_hint(error: &std::io::Error) -> &'static str {
    match error.kind() {
        std::io::ErrorKind::PermissionDenied => "; check its permissions",
        _ => "",
    }
}
