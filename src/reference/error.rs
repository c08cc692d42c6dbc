//! What can go wrong with a stored reference.

use std::path::PathBuf;

/// Why a reference could not be made, written or read.
#[derive(Debug, thiserror::Error)]
pub enum ReferenceError {
    /// A file could not be read or written.
    #[error("{path}: {cause}")]
    Io {
        /// The file or directory.
        path: PathBuf,
        /// The operating system's error.
        cause: std::io::Error,
    },
    /// A stored JSON file does not have the expected fields.
    #[error("{path}: not a bilayer reference file ({message}); regenerate it with `bilayer reference regenerate`")]
    Format {
        /// The file.
        path: PathBuf,
        /// serde's description of the problem.
        message: String,
    },
    /// The reference on disk was made from a different scene.
    #[error("{dir}: the stored reference was made from scene sha256 {stored}, the scene now hashes to {current}; pass --force to replace it")]
    SceneChanged {
        /// The reference directory.
        dir: PathBuf,
        /// Hash recorded in provenance.json.
        stored: String,
        /// Hash of the scene being stored.
        current: String,
    },
    /// The directory to be replaced is not a bilayer reference of this code.
    #[error("{dir}: not a bilayer reference of this code ({reason}); refusing to replace it: move it away, or pass --force")]
    NotAReference {
        /// The directory.
        dir: PathBuf,
        /// What it is instead.
        reason: String,
    },
    /// The job plan beside the reference is not the plan of this regeneration.
    #[error("{}: a plan of another regeneration is here ({why}); it is kept so that its regeneration can resume: pass --force to start a fresh plan", dir.display())]
    PlanMismatch {
        /// The plan directory.
        dir: PathBuf,
        /// What differs.
        why: String,
    },
    /// `--extend` was asked for, but the stored reference cannot be extended.
    #[error("{}: cannot be extended: {why}", dir.display())]
    NotExtendable {
        /// The reference directory.
        dir: PathBuf,
        /// Why, and what to do.
        why: String,
    },
    /// The plan could not be made, opened, run or merged.
    #[error(transparent)]
    Job(#[from] crate::jobs::JobError),
    /// The reference directory could not be locked, named or swapped.
    #[error(transparent)]
    Output(#[from] crate::output::OutputError),
    /// A derived name is not a plain path component.
    #[error(transparent)]
    Name(#[from] crate::output::UnsafeName),
    /// The scene could not be loaded or the changed durations are invalid.
    #[error(transparent)]
    Scene(#[from] crate::scene::SceneError),
    /// The ensemble failed.
    #[error(transparent)]
    Ensemble(#[from] crate::codes::EnsembleError),
    /// The YADE script could not be emitted (for the input hash).
    #[error(transparent)]
    Yade(#[from] crate::codes::yade::YadeError),
}

impl ReferenceError {
    /// Wraps an I/O error with the path it concerns.
    pub(crate) fn io(path: &std::path::Path) -> impl FnOnce(std::io::Error) -> ReferenceError {
        let path = path.to_path_buf();
        move |source| ReferenceError::Io {
            path,
            cause: source,
        }
    }
}
