//! Why a result directory could not be locked, staged, checked or swapped in.

use super::UnsafeName;
use std::path::PathBuf;

/// A failure to write a result directory as a whole.
#[derive(Debug, thiserror::Error)]
pub enum OutputError {
    /// A file or directory could not be read, written or renamed.
    #[error("{}: {cause}", path.display())]
    Io {
        /// The file or directory.
        path: PathBuf,
        /// The operating system's error.
        cause: std::io::Error,
    },
    /// A derived name is not a plain path component.
    #[error(transparent)]
    Name(#[from] UnsafeName),
    /// The target has no last component to name temporaries after (`.`, `..`, `/`).
    #[error("{}: give the directory by its name (not `.`, `..` or `/`)", path.display())]
    NoName {
        /// The target as given.
        path: PathBuf,
    },
    /// Another process holds the lock of the target.
    #[error(
        "{}: another bilayer process ({}) is writing it (lock {}); wait for it to finish, or \
         choose another directory",
        dir.display(),
        owner.map_or("pid unknown".to_string(), |p| format!("pid {p}")),
        lock.display()
    )]
    Locked {
        /// The directory being written.
        dir: PathBuf,
        /// The lock file.
        lock: PathBuf,
        /// The owner's process id as it wrote it into the lock file.
        owner: Option<u32>,
    },
    /// The target is a stored reference, which only `bilayer reference regenerate` writes.
    #[error(
        "{}: holds a stored reference (provenance.json); `bilayer run` does not write into \
         references: give another --out (e.g. out/NAME), or use `bilayer reference regenerate`",
        dir.display()
    )]
    StoredReference {
        /// The reference directory.
        dir: PathBuf,
    },
    /// The target holds files `bilayer run` did not write, which replacing it would delete.
    #[error(
        "{}: not a result directory of `bilayer run` (it holds {}); refusing to replace it: \
         give another --out, or move those files away",
        dir.display(),
        foreign.join(", ")
    )]
    NotAResult {
        /// The directory.
        dir: PathBuf,
        /// Entries that `bilayer run` does not write.
        foreign: Vec<String>,
    },
    /// The target is a file or a symbolic link, not a directory.
    #[error("{}: {what}, not a directory; give a directory for --out", dir.display())]
    NotADirectory {
        /// The path.
        dir: PathBuf,
        /// What it is ("a file", "a symbolic link").
        what: &'static str,
    },
    /// Foreign files appeared in the target while the run was going on; the new result was
    /// kept elsewhere rather than deleting them.
    #[error(
        "{}: files not written by bilayer appeared during the run ({}); nothing was replaced, \
         the new result is in {}",
        dir.display(),
        foreign.join(", "),
        kept.display()
    )]
    KeptAside {
        /// The target.
        dir: PathBuf,
        /// What appeared there.
        foreign: Vec<String>,
        /// Where the complete new result is.
        kept: PathBuf,
    },
    /// Entries of the old directory that bilayer did not write and could not carry into the
    /// new one (their names are taken there); they were kept, not deleted.
    #[error(
        "{}: replaced, but {} of the old directory, which bilayer did not write, could not be \
         carried into it (the new set has entries of the same names); they are kept in {}: \
         move them where you want them (the next write of this directory needs {} gone)",
        dir.display(),
        foreign.join(", "),
        left_in.display(),
        left_in.display()
    )]
    ForeignLeft {
        /// The directory that was replaced.
        dir: PathBuf,
        /// The entries left behind.
        foreign: Vec<String>,
        /// Where they are.
        left_in: PathBuf,
    },
}

impl OutputError {
    /// Wraps an I/O error with the path it concerns.
    pub(crate) fn io(path: &std::path::Path) -> impl FnOnce(std::io::Error) -> OutputError {
        let path = path.to_path_buf();
        move |source| OutputError::Io {
            path,
            cause: source,
        }
    }
}
