//! Running one chunk into `chunks/<id>/` atomically, reading it back with every check, and the
//! state of every chunk of a plan.

use super::{host_name, sha256_hex, ChunkSpec, JobError, Plan, FORMAT};
use crate::codes::RunRecord;
use crate::ensemble;
use crate::stats::{recorder_json_bound, Recorder, RecorderState};
use serde::{Deserialize, Serialize};
use std::path::{Path, PathBuf};

/// A chunk that failed this many times is reported and not run again (until its
/// `state/<id>.failed.json` is removed).
pub const MAX_ATTEMPTS: u32 = 3;

/// `chunks/<id>/result.json`: which chunk of which plan, its run record, and the hash of
/// `recorder.json`.
#[derive(Debug, Clone, Serialize, Deserialize)]
struct ChunkResult {
    format: u32,
    bilayer_version: String,
    plan_id: String,
    chunk: ChunkSpec,
    record: RunRecord,
    recorder_sha256: String,
    host: String,
    /// Wall time of the chunk (s).
    wall_seconds: f64,
}

/// `state/<id>.failed.json`.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct Failure {
    /// Failed attempts so far.
    pub attempts: u32,
    /// The last error.
    pub error: String,
    /// Where the last attempt's output went, if known.
    pub log: Option<PathBuf>,
}

impl Failure {
    /// The record with its error and log path made printable
    /// ([`crate::files::printable_line`]): a failed.json is a file anyone may have edited, and
    /// what it says is shown on a terminal.
    pub fn printable(self) -> Failure {
        Failure {
            attempts: self.attempts,
            error: crate::files::printable_line(&self.error),
            log: self
                .log
                .map(|l| PathBuf::from(crate::files::printable_line(&l.to_string_lossy()))),
        }
    }
}

/// What became of a request to run a chunk.
#[derive(Debug, Clone, PartialEq)]
pub enum ChunkOutcome {
    /// It ran and its result is stored.
    Ran,
    /// Its result was already stored.
    AlreadyDone,
}

/// Where a chunk stands.
#[derive(Debug, Clone)]
pub enum ChunkState {
    /// Its result is stored and checks out.
    Done,
    /// A live process (pid, host) is running it.
    Running(u32, String),
    /// It failed; attempts and last error.
    Failed(Failure),
    /// Not run yet (or its runner died).
    Missing,
    /// A stored result that is refused.
    Refused(String),
}

impl ChunkState {
    /// One word for tables.
    pub fn word(&self) -> &'static str {
        match self {
            ChunkState::Done => "done",
            ChunkState::Running(..) => "running",
            ChunkState::Failed(_) => "failed",
            ChunkState::Missing => "missing",
            ChunkState::Refused(_) => "refused",
        }
    }

    /// Whether an executor should (re)run the chunk.
    pub fn runnable(&self) -> bool {
        match self {
            ChunkState::Missing => true,
            ChunkState::Failed(f) => f.attempts < MAX_ATTEMPTS,
            _ => false,
        }
    }
}

/// A chunk and where it stands.
#[derive(Debug, Clone)]
pub struct ChunkStatus {
    /// The chunk.
    pub chunk: ChunkSpec,
    /// Its state.
    pub state: ChunkState,
}

/// The largest result.json or failed.json of a chunk bilayer reads (bytes): a generous fixed
/// cap, as their one unbounded field (a run record's code detail, a failure's message) has no
/// better bound here; bilayer writes a few hundred bytes to a few KB.
pub const MAX_RECORD_BYTES: u64 = 1 << 20;

/// The largest `state/<id>.running` ("pid host"; a host name is at most 255 bytes) or
/// `state/<id>.progress` (a step count) bilayer reads (bytes).
pub const MAX_STATE_BYTES: u64 = 4096;

/// `path` parsed as JSON, None when missing; a regular file of at most `limit` bytes.
fn read_json<T: for<'de> Deserialize<'de>>(
    path: &Path,
    limit: u64,
    what: &str,
) -> Result<Option<T>, String> {
    match crate::files::read_bounded(path, limit, what) {
        Ok(bytes) => serde_json::from_slice(&bytes)
            .map(Some)
            .map_err(|e| format!("{}: {e}", path.display())),
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => Ok(None),
        Err(e) => Err(format!("{}: {e}", path.display())),
    }
}

/// A chunk's failure record (`state/<id>.failed.json`), None when missing.
fn read_failure(path: &Path) -> Result<Option<Failure>, String> {
    read_json(path, MAX_RECORD_BYTES, "a chunk's failed.json")
}

/// The text of a small state file of a chunk, None when missing or unreadable.
pub(crate) fn read_state(path: &Path) -> Option<String> {
    crate::files::read_text_bounded(path, MAX_STATE_BYTES, "a chunk's state file").ok()
}

/// The stored result of `chunk`, checked: None if there is none; refused if it is corrupt,
/// of another plan or another chunk, or does not fit the scene.
pub fn load_chunk(
    plan: &Plan,
    chunk: &ChunkSpec,
) -> Result<Option<(Recorder, RunRecord)>, JobError> {
    let dir = plan.chunk_dir(chunk);
    if dir.symlink_metadata().is_err() {
        return Ok(None);
    }
    let refuse = |why: String| JobError::BadChunk {
        path: dir.clone(),
        why,
    };
    let result: ChunkResult = read_json(
        &dir.join("result.json"),
        MAX_RECORD_BYTES,
        "a chunk's result.json",
    )
    .map_err(|e| refuse(format!("unreadable result.json ({e})")))?
    .ok_or_else(|| refuse("no result.json".to_string()))?;
    if result.format != FORMAT {
        return Err(refuse(format!(
            "format {} (this bilayer: {FORMAT})",
            result.format
        )));
    }
    if result.plan_id != plan.id() {
        return Err(refuse(format!(
            "it belongs to plan {}, not this plan {}",
            result.plan_id,
            plan.id()
        )));
    }
    if result.chunk != *chunk {
        return Err(refuse(format!(
            "it is chunk {} ({} run {}, id {}), not chunk {} ({} run {}, id {})",
            result.chunk.index,
            result.chunk.code.name(),
            result.chunk.run,
            result.chunk.id,
            chunk.index,
            chunk.code.name(),
            chunk.run,
            chunk.id
        )));
    }
    let recorder_path = dir.join("recorder.json");
    let bound = recorder_json_bound(Recorder::group_count(plan.scene()), 1);
    let bytes = crate::files::read_bounded(&recorder_path, bound, "a chunk's recorder.json")
        .map_err(|e| refuse(format!("{}: {e}", recorder_path.display())))?;
    let sha = sha256_hex(&bytes);
    if sha != result.recorder_sha256 {
        return Err(refuse(format!(
            "recorder.json has sha256 {sha}, result.json recorded {}: the file is corrupt",
            result.recorder_sha256
        )));
    }
    let state: RecorderState =
        serde_json::from_slice(&bytes).map_err(|e| refuse(format!("recorder.json: {e}")))?;
    let recorder = Recorder::restore(plan.scene(), state)
        .map_err(|e| refuse(format!("recorder.json does not fit the scene: {e}")))?;
    if result.record.run != chunk.run {
        return Err(refuse(format!(
            "its run record is of run {}",
            result.record.run
        )));
    }
    Ok(Some((recorder, result.record)))
}

/// Where every chunk of `plan` stands.
pub fn status(plan: &Plan) -> Vec<ChunkStatus> {
    plan.chunks()
        .iter()
        .map(|chunk| ChunkStatus {
            chunk: chunk.clone(),
            state: state_of(plan, chunk),
        })
        .collect()
}

/// Where `chunk` of `plan` stands now.
pub fn state_of(plan: &Plan, chunk: &ChunkSpec) -> ChunkState {
    match load_chunk(plan, chunk) {
        Ok(Some(_)) => return ChunkState::Done,
        Ok(None) => {}
        Err(e) => return ChunkState::Refused(e.to_string()),
    }
    if let Some((pid, host)) = running(plan, chunk) {
        return ChunkState::Running(pid, host);
    }
    let failed = plan.state_file(chunk, "failed.json");
    match read_failure(&failed) {
        Ok(Some(f)) => ChunkState::Failed(f.printable()),
        Ok(None) => ChunkState::Missing,
        Err(e) => ChunkState::Failed(Failure {
            attempts: 0,
            error: format!("unreadable failure record: {e}"),
            log: None,
        }),
    }
}

/// The live runner of a chunk, from `state/<id>.running` ("pid host"): on this host the pid
/// must be alive; on another host it is believed.
fn running(plan: &Plan, chunk: &ChunkSpec) -> Option<(u32, String)> {
    let text = read_state(&plan.state_file(chunk, "running"))?;
    let (pid, host) = text.trim().split_once(' ')?;
    let pid: u32 = pid.parse().ok()?;
    let alive = host != host_name() || crate::output::process_alive(pid);
    alive.then(|| (pid, crate::files::printable_line(host)))
}

/// Runs `chunk` of `plan` in this process and stores its result, unless a result is already
/// stored (a refused one is an error: it is not overwritten). A failure is recorded in
/// `state/<id>.failed.json` with the attempt count; `log` is where this process's output goes.
/// `progress` is told the steps done (as they are done), which also go to the chunk's progress
/// file ([`super::progress`]).
pub fn run_chunk(
    plan: &Plan,
    chunk: &ChunkSpec,
    log: Option<&Path>,
    progress: &(dyn Fn(u64) + Sync),
) -> Result<ChunkOutcome, JobError> {
    if load_chunk(plan, chunk)?.is_some() {
        return Ok(ChunkOutcome::AlreadyDone);
    }
    let failed = plan.state_file(chunk, "failed.json");
    let previous = read_failure(&failed)
        .unwrap_or(None)
        .map(Failure::printable);
    let attempts = previous.as_ref().map_or(0, |f| f.attempts);
    if attempts >= MAX_ATTEMPTS {
        return Err(JobError::Failed {
            index: chunk.index,
            why: format!(
                "failed {attempts} times, last: {} (log {}); not retried: remove {} to try again",
                previous.map(|f| f.error).unwrap_or_default(),
                log.map_or("none".into(), |l| l.display().to_string()),
                failed.display()
            ),
        });
    }
    if let Some((pid, host)) = running(plan, chunk) {
        return Err(JobError::Failed {
            index: chunk.index,
            why: format!("already running (pid {pid} on {host})"),
        });
    }
    let marker = plan.state_file(chunk, "running");
    write_file(
        &marker,
        format!("{} {}\n", std::process::id(), host_name()).as_bytes(),
    )?;
    let started = std::time::Instant::now();
    let mut recorder = Recorder::new(plan.scene());
    let file = super::progress::ProgressFile::new(plan, chunk);
    let report = |steps: u64| {
        file.add(steps);
        progress(steps);
    };
    let outcome = ensemble::run_one(plan.scene(), chunk.code, chunk.run, &mut recorder, &report)
        .map_err(|e| e.to_string())
        .and_then(|record| {
            store(
                plan,
                chunk,
                &recorder,
                record,
                started.elapsed().as_secs_f64(),
            )
            .map_err(|e| e.to_string())
        });
    drop(file);
    let _ = std::fs::remove_file(&marker);
    match outcome {
        Ok(()) => {
            let _ = std::fs::remove_file(&failed);
            Ok(ChunkOutcome::Ran)
        }
        Err(why) => {
            write_failure(&failed, attempts + 1, &why, log)?;
            Err(JobError::Failed {
                index: chunk.index,
                why: format!("{why} (attempt {} of {MAX_ATTEMPTS})", attempts + 1),
            })
        }
    }
}

/// Records that the runner of `chunk` ended without a result and without recording why
/// (killed: a Slurm time limit, out of memory, cancelled, a node lost): its `running` marker
/// is removed (on another host it would otherwise be believed forever) and one failed attempt
/// is counted with `why` and the runner's `log`, so a chunk lost again and again is reported
/// after [`MAX_ATTEMPTS`] like any failing chunk. Does nothing to a chunk that is done.
pub fn record_lost(
    plan: &Plan,
    chunk: &ChunkSpec,
    why: &str,
    log: Option<&Path>,
) -> Result<(), JobError> {
    if load_chunk(plan, chunk)?.is_some() {
        return Ok(());
    }
    let _ = std::fs::remove_file(plan.state_file(chunk, "running"));
    let failed = plan.state_file(chunk, "failed.json");
    let attempts = read_failure(&failed)
        .unwrap_or(None)
        .map_or(0, |f| f.attempts);
    write_failure(&failed, attempts + 1, why, log)
}

/// Writes `state/<id>.failed.json`: `attempts` failed attempts so far, the last one's error
/// and log.
fn write_failure(
    failed: &Path,
    attempts: u32,
    why: &str,
    log: Option<&Path>,
) -> Result<(), JobError> {
    let record = Failure {
        attempts,
        error: why.to_string(),
        log: log.map(Path::to_path_buf),
    };
    crate::output::write_json_atomic(failed, &record).map_err(JobError::io(failed))
}

fn write_file(path: &Path, bytes: &[u8]) -> Result<(), JobError> {
    crate::output::write_atomic(path, bytes).map_err(JobError::io(path))
}

/// Writes the chunk's files into `chunks/.<id>.tmp-<pid>` and renames it to `chunks/<id>`.
fn store(
    plan: &Plan,
    chunk: &ChunkSpec,
    recorder: &Recorder,
    record: RunRecord,
    wall_seconds: f64,
) -> Result<(), JobError> {
    let target = plan.chunk_dir(chunk);
    let parent = target.parent().expect("chunks/<id> has a parent");
    // `chunks/` linked elsewhere would put the results outside the plan.
    crate::files::ensure_dir(parent).map_err(JobError::io(parent))?;
    clean_dead_temporaries(parent, &chunk.id);
    let temp = parent.join(format!(".{}.tmp-{}", chunk.id, std::process::id()));
    if temp.symlink_metadata().is_ok() {
        // A link is removed itself, never what it points to.
        std::fs::remove_dir_all(&temp).map_err(JobError::io(&temp))?;
    }
    std::fs::create_dir(&temp).map_err(JobError::io(&temp))?;
    let bytes = serde_json::to_vec(&recorder.state()).map_err(|e| JobError::Io {
        path: temp.join("recorder.json"),
        error: std::io::Error::other(e),
    })?;
    write_file(&temp.join("recorder.json"), &bytes)?;
    let result = ChunkResult {
        format: FORMAT,
        bilayer_version: env!("CARGO_PKG_VERSION").to_string(),
        plan_id: plan.id().to_string(),
        chunk: chunk.clone(),
        record,
        recorder_sha256: sha256_hex(&bytes),
        host: host_name(),
        wall_seconds,
    };
    let mut text = serde_json::to_string_pretty(&result).expect("a chunk result serialises");
    text.push('\n');
    write_file(&temp.join("result.json"), text.as_bytes())?;
    if let Err(e) =
        crate::files::refuse_link(&target).and_then(|()| std::fs::rename(&temp, &target))
    {
        let _ = std::fs::remove_dir_all(&temp);
        // Another runner of the same chunk may have finished first.
        if load_chunk(plan, chunk)?.is_none() {
            return Err(JobError::io(&target)(e));
        }
    }
    // The rename is durable once the directory entry is.
    if let Ok(d) = std::fs::File::open(parent) {
        let _ = d.sync_all();
    }
    Ok(())
}

/// Removes `chunks/.<id>.tmp-<pid>` directories whose writer is no longer running.
fn clean_dead_temporaries(chunks: &Path, id: &str) {
    let prefix = format!(".{id}.tmp-");
    let Ok(entries) = std::fs::read_dir(chunks) else {
        return;
    };
    for entry in entries.flatten() {
        let name = entry.file_name().to_string_lossy().into_owned();
        let Some(pid) = name
            .strip_prefix(&prefix)
            .and_then(|p| p.parse::<u32>().ok())
        else {
            continue;
        };
        if !crate::output::process_alive(pid) {
            let _ = std::fs::remove_dir_all(entry.path());
        }
    }
}
