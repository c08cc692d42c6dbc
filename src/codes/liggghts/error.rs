//! Why a LIGGGHTS run or impact gave no usable result.

use super::parse::DumpError;
use crate::codes::process::ExternalError;

/// Every way a LIGGGHTS run can fail. Partial output is never returned as a result.
#[derive(Debug, thiserror::Error)]
pub enum LiggghtsError {
    /// The binary is missing, could not start, or hit the time limit.
    #[error(transparent)]
    External(#[from] ExternalError),
    /// The scene asks for physics the deck cannot express.
    #[error("LIGGGHTS cannot run this scene: {0}")]
    Unsupported(String),
    /// A file of the run directory could not be written or read.
    #[error("{path}: {message}")]
    Io {
        /// The file or directory.
        path: String,
        /// The operating system's message.
        message: String,
    },
    /// LIGGGHTS stopped with an `ERROR:` line while executing a line of the deck.
    #[error(
        "LIGGGHTS refused the deck: {message}\n  at {deck}:{line_no}: {deck_line}\n  full log: {log}"
    )]
    Deck {
        /// LIGGGHTS's message, after `ERROR:`.
        message: String,
        /// The input script.
        deck: String,
        /// 1-based line of the input script that was executing (0 if none was echoed).
        line_no: usize,
        /// The text of that line.
        deck_line: String,
        /// The screen log.
        log: String,
    },
    /// LIGGGHTS exited with a failure status but printed no `ERROR:` line.
    #[error(
        "LIGGGHTS exited with status {status:?} without an ERROR line; last output:\n{tail}\n  \
         full log: {log}"
    )]
    Failed {
        /// Exit status (None: killed by a signal).
        status: Option<i32>,
        /// The last ten lines of its output.
        tail: String,
        /// The screen log.
        log: String,
    },
    /// The dump file is malformed.
    #[error(transparent)]
    Dump(#[from] DumpError),
    /// The dump holds fewer (or more) frames than the deck asks for: the run is incomplete.
    #[error(
        "{path} holds {got} frames, the run should have written {expected}; the run is \
         incomplete and its statistics would be partial (log: {log})"
    )]
    ShortDump {
        /// The dump file.
        path: String,
        /// Frames the deck writes.
        expected: u64,
        /// Frames found.
        got: u64,
        /// The screen log.
        log: String,
    },
    /// The output has no "Loop time" line, so LIGGGHTS did not complete a run.
    #[error("{log} has no \"Loop time\" line: LIGGGHTS did not complete a run")]
    NoLoopTime {
        /// The screen log.
        log: String,
    },
    /// An impact run did not produce a complete collision.
    #[error("LIGGGHTS impact of {pair}: {detail} (log: {log})")]
    Impact {
        /// The scene field of the pair (`lower_plate`, ...).
        pair: &'static str,
        /// What was wrong.
        detail: String,
        /// The screen log, if the run got that far.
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
