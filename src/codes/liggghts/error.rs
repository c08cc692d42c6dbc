//! Why a LIGGGHTS run or impact gave no usable result.

use super::parse::DumpError;
use crate::codes::process::ExternalError;

/// Every way a LIGGGHTS run can fail. Partial output is never returned as a result.
#[derive(Debug, thiserror::Error)]
pub enum LiggghtsError {
    /// The binary is missing, could not start, or hit the time limit.
    #[error(transparent)]
    External(#[from] ExternalError),
    /// A file of the run directory could not be written or read.
    #[error("{path}: {message}")]
    Io { path: String, message: String },
    /// LIGGGHTS stopped with an `ERROR:` line; `deck_line` is the input line it was executing.
    #[error(
        "LIGGGHTS refused the deck: {message}\n  at {deck}:{line_no}: {deck_line}\n  full log: {log}"
    )]
    Deck {
        message: String,
        deck: String,
        line_no: usize,
        deck_line: String,
        log: String,
    },
    /// LIGGGHTS exited with a failure status but printed no `ERROR:` line.
    #[error("LIGGGHTS exited with status {status:?} without an ERROR line; last output:\n{tail}\n  full log: {log}")]
    Failed {
        status: Option<i32>,
        tail: String,
        log: String,
    },
    /// The dump file is malformed.
    #[error(transparent)]
    Dump(#[from] DumpError),
    /// The dump ended before every expected frame was written: the run is incomplete.
    #[error(
        "{path} holds {got} frames, the run should have written {expected}; the run is \
         incomplete and its statistics would be partial (log: {log})"
    )]
    ShortDump {
        path: String,
        expected: u64,
        got: u64,
        log: String,
    },
    /// The log has no "Loop time" line, so LIGGGHTS did not finish its run.
    #[error("{log} has no \"Loop time\" line: LIGGGHTS did not complete a run")]
    NoLoopTime { log: String },
    /// An impact run did not produce a complete collision.
    #[error("LIGGGHTS impact of {pair}: {detail} (log: {log})")]
    Impact {
        pair: &'static str,
        detail: String,
        log: String,
    },
}

impl LiggghtsError {
    /// An I/O error on `path`.
    pub(crate) fn io(path: &std::path::Path, e: std::io::Error) -> Self {
        LiggghtsError::Io {
            path: path.display().to_string(),
            message: e.to_string(),
        }
    }
}
