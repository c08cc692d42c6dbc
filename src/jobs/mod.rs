//! Long computations as jobs: a **plan** is a directory whose `plan.json` lists independent
//! **chunks** (one run of the scene with one code and one seed stream); each chunk's exact
//! accumulators are stored atomically in `chunks/<id>/`, so a plan resumes where it stopped,
//! runs spread over processes or Slurm array tasks, and the merge gives bit for bit the
//! statistics of `bilayer run --runs K`.
//!
//! Layout of a plan directory:
//! - `plan.json`: format and bilayer version, the scene (TOML text and sha256), the chunks;
//! - `chunks/<id>/result.json` + `recorder.json`: a finished chunk (the directory appears by
//!   one rename, complete or not at all);
//! - `state/<id>.running` (pid and host of the process running it), `state/<id>.failed.json`
//!   (attempts, last error, log);
//! - `logs/`: one log per chunk (local executor) or per array task (Slurm);
//! - `slurm/`: the sbatch scripts submitted.

mod chunk;
pub mod execute;
pub mod local;
mod plan;
pub mod progress;
pub mod slurm;

pub use chunk::{
    load_chunk, record_lost, run_chunk, state_of, status, ChunkOutcome, ChunkState, ChunkStatus,
    Failure, MAX_ATTEMPTS,
};
pub use plan::{ChunkSpec, Plan, FORMAT};

use std::path::PathBuf;

/// Why a plan or chunk was refused or did not run.
#[derive(Debug, thiserror::Error)]
pub enum JobError {
    /// A file could not be read or written.
    #[error("{}: {error}", path.display())]
    Io {
        /// The file.
        path: PathBuf,
        /// Why.
        error: std::io::Error,
    },
    /// The plan directory was written by another plan format.
    #[error(
        "{}: plan format {found} (written by bilayer {writer}); this bilayer {} reads format \
         {FORMAT} only: make the plan again with `bilayer jobs plan`",
        path.display(), env!("CARGO_PKG_VERSION")
    )]
    Format {
        /// plan.json.
        path: PathBuf,
        /// Its format number.
        found: String,
        /// Its bilayer version.
        writer: String,
    },
    /// plan.json is malformed, edited or inconsistent.
    #[error("{}: {why}", path.display())]
    BadPlan {
        /// plan.json.
        path: PathBuf,
        /// What is wrong.
        why: String,
    },
    /// A stored chunk result is corrupt or belongs to another plan or chunk.
    #[error("{}: refused chunk result: {why} (remove the directory to run the chunk again)", path.display())]
    BadChunk {
        /// The chunk directory.
        path: PathBuf,
        /// What is wrong.
        why: String,
    },
    /// A chunk's run failed.
    #[error("chunk {index}: {why}")]
    Failed {
        /// Chunk index.
        index: usize,
        /// The error.
        why: String,
    },
}

impl JobError {
    /// A closure for `map_err` naming `path`.
    pub fn io(path: &std::path::Path) -> impl FnOnce(std::io::Error) -> JobError + '_ {
        move |error| JobError::Io {
            path: path.to_path_buf(),
            error,
        }
    }
}

/// SHA-256 of `bytes` as 64 hex digits.
pub fn sha256_hex(bytes: &[u8]) -> String {
    use sha2::{Digest, Sha256};
    Sha256::digest(bytes)
        .iter()
        .map(|b| format!("{b:02x}"))
        .collect()
}

/// This machine's short host name (for `running` markers), or "unknown".
pub fn host_name() -> String {
    let mut buf = [0u8; 256];
    // SAFETY: the buffer is valid for its length; gethostname NUL-terminates within it or
    // truncates, and the last byte stays 0.
    let rc = unsafe { libc::gethostname(buf.as_mut_ptr().cast(), buf.len() - 1) };
    if rc != 0 {
        return "unknown".to_string();
    }
    let end = buf.iter().position(|&b| b == 0).unwrap_or(buf.len());
    let name = String::from_utf8_lossy(&buf[..end]).into_owned();
    name.split('.').next().unwrap_or("unknown").to_string()
}

/// Merges the stored chunks of `code` in run order into the ensemble `bilayer run --runs K`
/// gives for the same runs; every chunk of the code must be done.
pub fn merge(plan: &Plan, code: crate::codes::Code) -> Result<crate::ensemble::Ensemble, JobError> {
    merge_exact(plan, code).map(|(_, ensemble)| ensemble)
}

/// Merges plans that hold consecutive runs of one scene (runs 0..a, a..b, ..., as an
/// extended sweep point keeps them) in run order: the ensemble one plan of all those runs
/// gives, bit for bit (the merge is a left fold in run order). Every chunk must be done, and
/// each plan's runs must start where the previous plan's end.
pub fn merge_stages(
    plans: &[Plan],
    code: crate::codes::Code,
) -> Result<crate::ensemble::Ensemble, JobError> {
    let runs_of = |plan: &Plan| {
        let runs = plan
            .chunks()
            .iter()
            .filter(|c| c.code == code)
            .map(|c| c.run);
        (runs.clone().min(), runs.max())
    };
    let mut merged: Option<(crate::stats::Recorder, crate::ensemble::Ensemble)> = None;
    let mut next = None;
    for plan in plans {
        let (first, last) = runs_of(plan);
        if next.is_some() && first != next {
            return Err(JobError::BadPlan {
                path: plan.dir().join("plan.json"),
                why: format!(
                    "its {} runs start at {}, but the plan before it ends before run {}",
                    code.name(),
                    first.map_or("(none)".to_string(), |r| r.to_string()),
                    next.unwrap_or(0)
                ),
            });
        }
        next = last.map(|r| r + 1);
        let earlier = merged.map(|(recorder, ensemble)| (recorder, ensemble.runs));
        merged = Some(merge_exact_onto(plan, code, earlier)?);
    }
    merged
        .map(|(_, ensemble)| ensemble)
        .ok_or_else(|| JobError::BadPlan {
            path: std::path::PathBuf::from("plan.json"),
            why: "no plan to merge".to_string(),
        })
}

/// [`merge`], also returning the merged recorder (the exact accumulators the statistics are
/// finished from, e.g. to store beside a reference).
pub fn merge_exact(
    plan: &Plan,
    code: crate::codes::Code,
) -> Result<(crate::stats::Recorder, crate::ensemble::Ensemble), JobError> {
    merge_exact_onto(plan, code, None)
}

/// [`merge_exact`] continuing `earlier`: the merged accumulators and run records of the
/// runs before the plan's (e.g. a stored reference the plan extends), which the plan's
/// chunks are merged onto in run order. The result is bit-identical to merging every run's
/// chunk in one plan: the merge is a left fold in run order.
pub fn merge_exact_onto(
    plan: &Plan,
    code: crate::codes::Code,
    earlier: Option<(crate::stats::Recorder, Vec<crate::codes::RunRecord>)>,
) -> Result<(crate::stats::Recorder, crate::ensemble::Ensemble), JobError> {
    let mut chunks: Vec<&ChunkSpec> = plan.chunks().iter().filter(|c| c.code == code).collect();
    chunks.sort_by_key(|c| c.run);
    let (mut merged, mut records) = match earlier {
        Some((recorder, records)) => (Some(recorder), records),
        None => (None, Vec::with_capacity(chunks.len())),
    };
    let mut missing = Vec::new();
    for chunk in chunks {
        match load_chunk(plan, chunk)? {
            Some((recorder, record)) => {
                match &mut merged {
                    None => merged = Some(recorder),
                    Some(m) => m.merge(&recorder).map_err(|e| JobError::BadChunk {
                        path: plan.chunk_dir(chunk).join("recorder.json"),
                        why: e.to_string(),
                    })?,
                }
                records.push(record);
            }
            None => missing.push(chunk.index.to_string()),
        }
    }
    if !missing.is_empty() {
        return Err(JobError::BadPlan {
            path: plan.dir().join("plan.json"),
            why: format!(
                "{} chunk(s) of {} not done (index {}): run `bilayer jobs run {}` first",
                missing.len(),
                code.name(),
                missing.join(", "),
                plan.dir().display()
            ),
        });
    }
    let merged = merged.expect("a plan has chunks of each of its codes");
    let ensemble = crate::ensemble::Ensemble {
        code,
        summary: merged.finish(),
        runs: records,
    };
    Ok((merged, ensemble))
}
