//! Everything that can stop a YADE emit, run or parse, in words that say what to do.

use super::parse::ParseError;
use crate::codes::process::ExternalError;

/// Why YADE gave no usable result.
#[derive(Debug, thiserror::Error)]
pub enum YadeError {
    /// The scene asks for something YADE's ViscEl contact law cannot do.
    #[error("YADE cannot run this scene: {0}")]
    Unsupported(String),
    /// A pair's contact constants cannot be expressed by `Ip2_ViscElMat_ViscElMat_ViscElPhys`.
    #[error("contact.{pair}: {message}")]
    Pair {
        /// The scene field of the pair (e.g. "lower_plate").
        pair: &'static str,
        /// What does not fit.
        message: String,
    },
    /// Finding, starting or time-limiting the binary failed.
    #[error(transparent)]
    External(#[from] ExternalError),
    /// The script raised a Python exception; `traceback` is YADE's own report.
    #[error("the YADE script raised a Python exception (log: {log}):\n{traceback}")]
    Python {
        /// The traceback as YADE printed it.
        traceback: String,
        /// Path of the kept log.
        log: String,
    },
    /// YADE exited without printing the script's final marker: the run did not complete.
    #[error("YADE ended without its completion marker (exit status {status:?}); the run is incomplete and no statistics are taken from it; its log is {log}")]
    Incomplete {
        /// Exit status (None: killed by a signal).
        status: Option<i32>,
        /// Path of the kept log.
        log: String,
    },
    /// The frame file holds fewer or more rows than the scene implies.
    #[error("{file}: {found} data rows, expected {expected} ({frames} frames of {particles} particles); the output is short or corrupt")]
    WrongLength {
        /// The frame file.
        file: String,
        /// Data rows found.
        found: u64,
        /// Data rows expected.
        expected: u64,
        /// Frames expected.
        frames: u64,
        /// Particles per frame.
        particles: usize,
    },
    /// A report line of the script (timing, completion) is missing or malformed.
    #[error("no valid `{marker}` line in YADE's output; its log is {log}")]
    BadMarker {
        /// The marker looked for.
        marker: &'static str,
        /// Path of the kept log.
        log: String,
    },
    /// The recorded output does not parse.
    #[error(transparent)]
    Parse(#[from] ParseError),
    /// A file of the run could not be written or read.
    #[error("{path}: {message}")]
    Io {
        /// The file or directory.
        path: String,
        /// The system's message.
        message: String,
    },
}

impl YadeError {
    /// An I/O error on `path`.
    pub(crate) fn io(path: &std::path::Path, e: std::io::Error) -> YadeError {
        YadeError::Io {
            path: path.display().to_string(),
            message: e.to_string(),
        }
    }
}
