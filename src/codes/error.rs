//! The errors of the codes, written once below everything that returns them: why an external
//! code gave no usable result ([`CodeError`]), why an ensemble produced no statistics
//! ([`EnsembleError`]) and why a code's impacts gave no outcomes ([`ImpactError`]).

use super::process::ExternalError;
use crate::dem::SimError;
use std::path::Path;

/// Why an external code (LIGGGHTS or YADE) gave no usable result. Partial output is never
/// returned as a result. `code` is the code's human name (`LIGGGHTS`, `YADE`).
#[derive(Debug, thiserror::Error)]
pub enum CodeError {
    /// The binary is missing, could not start, or hit the time limit.
    #[error(transparent)]
    External(#[from] ExternalError),
    /// The scene asks for physics the code cannot express.
    #[error("{code} cannot run this scene: {message}")]
    Unsupported {
        /// The code.
        code: &'static str,
        /// What the code cannot do, and what to change.
        message: String,
    },
    /// A pair's contact constants cannot be expressed by the code's contact law.
    #[error("{code} cannot express contact.{pair}: {message}")]
    Pair {
        /// The code.
        code: &'static str,
        /// The scene field of the pair (e.g. "lower_plate").
        pair: &'static str,
        /// What does not fit.
        message: String,
    },
    /// A file of the run directory could not be written or read.
    #[error("{path}: {message}")]
    Io {
        /// The file or directory.
        path: String,
        /// The operating system's message.
        message: String,
    },
    /// The code refused its input: an `ERROR:` line of LIGGGHTS with the deck line it was
    /// executing, a Python exception of the YADE script with its traceback.
    #[error("{report}\n  full log: {log}")]
    Rejected {
        /// The code.
        code: &'static str,
        /// The code's own report, with the input line where known.
        report: String,
        /// The kept log.
        log: String,
    },
    /// The code ended without the sign of a completed run (a failure status without an error
    /// line, no "Loop time" line, no completion marker).
    #[error(
        "{code} did not complete the run ({}): {detail}; no statistics are taken from an \
         incomplete run; its log is {log}",
        exit_status(*.status)
    )]
    Incomplete {
        /// The code.
        code: &'static str,
        /// Exit status (None: killed by a signal).
        status: Option<i32>,
        /// What is missing, with the code's last output where it helps.
        detail: String,
        /// The kept log.
        log: String,
    },
    /// The output holds fewer (or more) records than the scene implies.
    #[error(
        "{path} holds {found} {unit}, the run should have written {expected}{detail}; the \
         output is short or corrupt and its statistics would be partial"
    )]
    WrongLength {
        /// The output file.
        path: String,
        /// What is counted ("frames", "data rows").
        unit: &'static str,
        /// Records found.
        found: u64,
        /// Records the scene implies.
        expected: u64,
        /// More context (how the count follows from the scene, the log).
        detail: String,
    },
    /// The code's output is malformed: a LIGGGHTS dump ([`super::liggghts::DumpError`]), a
    /// YADE frame file ([`super::yade::ParseError`]); file:line and what is wrong. Each
    /// parser converts its own error into this one, so this module names none of them.
    #[error("{0}")]
    Malformed(Box<dyn std::error::Error + Send + Sync>),
    /// An impact run did not produce a complete collision.
    #[error("{code} impact of {pair}: {detail} (log: {log})")]
    Impact {
        /// The code.
        code: &'static str,
        /// The scene field of the pair (`lower_plate`, ...).
        pair: &'static str,
        /// What was wrong.
        detail: String,
        /// The kept log, if the run got that far.
        log: String,
    },
}

impl CodeError {
    /// Whether the run was ended because bilayer is stopping (SIGINT or SIGTERM under
    /// [`super::process_group::keep_finished_runs`]): no result and no failure.
    pub fn is_stopped(&self) -> bool {
        matches!(self, CodeError::External(ExternalError::Stopped { .. }))
    }

    /// An I/O error on `path`.
    pub(crate) fn io(path: &Path, e: std::io::Error) -> CodeError {
        CodeError::Io {
            path: path.display().to_string(),
            message: e.to_string(),
        }
    }
}

/// "exit status N", or "killed by a signal" for None.
fn exit_status(status: Option<i32>) -> String {
    status.map_or_else(
        || "killed by a signal".to_string(),
        |s| format!("exit status {s}"),
    )
}

/// Why an ensemble produced no statistics.
#[derive(Debug, thiserror::Error)]
pub enum EnsembleError {
    #[error("native run {run}: {cause}")]
    /// The native engine stopped.
    Native {
        /// Seed stream of the run.
        run: u64,
        /// Why.
        cause: SimError,
    },
    #[error("{code} run {run}: {cause}")]
    /// An external code (LIGGGHTS, YADE) gave no usable output.
    External {
        /// The code's human name.
        code: &'static str,
        /// Seed stream of the run.
        run: u64,
        /// Why.
        cause: CodeError,
    },
    #[error(
        "native run {run}: the largest overlap, {:.1} % of the smaller radius, exceeds the \
         limit of {:.1} % (contact.max_overlap_ratio{}): the springs are too soft for the hard \
         spheres the scene describes. Lower contact.collision_time (the overlap falls in \
         proportion), or accept the overlap by setting contact.max_overlap_ratio (overlap / \
         smaller radius, below 0.5) above {:.3}",
        100.0 * ratio, 100.0 * limit, if *opted_in { "" } else { ", default" }, ratio
    )]
    /// A native run overlapped beyond the scene's limit ([`crate::scene::ContactSpec::overlap_limit`]).
    Overlap {
        /// Seed stream of the run.
        run: u64,
        /// The largest overlap / smaller radius measured.
        ratio: f64,
        /// The limit.
        limit: f64,
        /// Whether the scene set the limit itself.
        opted_in: bool,
    },
    #[error("stopped (SIGINT or SIGTERM) before any of the {runs} runs finished: no results")]
    /// Stopped before the first run finished ([`crate::ensemble::run_until`]).
    Stopped {
        /// Runs asked for.
        runs: u64,
    },
    #[error("an ensemble of {runs} runs was asked for (--runs); it needs 1 to {MAX_RUNS}")]
    /// Zero runs, or more than [`MAX_RUNS`].
    Runs {
        /// The number asked for.
        runs: u64,
    },
}

impl EnsembleError {
    /// Whether the run was ended because bilayer is stopping (an external code under
    /// [`crate::codes::process_group::keep_finished_runs`]): an unfinished run, not a failure.
    pub fn is_stopped(&self) -> bool {
        matches!(self, EnsembleError::External { cause: source, .. } if source.is_stopped())
    }
}

/// Why a code's impacts gave no outcomes.
#[derive(Debug, thiserror::Error)]
pub enum ImpactError {
    /// The native engine stopped on impact `index`.
    #[error("native impact {index}: {cause}")]
    Native {
        /// Which impact (of the slice given).
        index: usize,
        /// Why.
        cause: SimError,
    },
    /// An external code (LIGGGHTS, YADE) failed on impact `index`, or on its impacts as a
    /// whole (None: they run in one process).
    #[error("{code} {}: {cause}", impact_label(*.index))]
    External {
        /// The code's human name.
        code: &'static str,
        /// Which impact (of the slice given), None for all of them.
        index: Option<usize>,
        /// Why.
        cause: CodeError,
    },
}

/// "impact N" for one impact (`which`: its index or name), "impacts" for all of them.
pub fn impact_label(which: Option<impl std::fmt::Display>) -> String {
    which.map_or_else(|| "impacts".to_string(), |i| format!("impact {i}"))
}

/// Most runs of one ensemble: 10000. Runs are merged as they finish, so memory no longer
/// grows by a recorder (~3 MB) per run; what does grow is the per-run record and the moments
/// each run keeps for the seed scatter (~2 kB per run, 20 MB at the bound). Beyond it an
/// ensemble is a mistake rather than a measurement: 10000 runs of s46 are a week of one core.
pub const MAX_RUNS: u64 = 10_000;
