//! How far a running chunk is: its runner writes the steps done so far to
//! `state/<id>.progress` (at most every [`WRITE_INTERVAL`], atomically), and an executor reads
//! it back to show the plan's progress in simulated time, whichever process (or Slurm node on
//! a shared file system) runs the chunk. The file is removed when the chunk ends; it only
//! drives a display, never a result.

use super::{ChunkSpec, Plan};
use std::path::PathBuf;
use std::sync::atomic::{AtomicU64, Ordering};
use std::sync::Mutex;
use std::time::{Duration, Instant};

/// Least time between two writes of a chunk's progress file.
pub const WRITE_INTERVAL: Duration = Duration::from_secs(1);

/// The progress file of a chunk being run here.
pub(crate) struct ProgressFile {
    path: PathBuf,
    steps: AtomicU64,
    written: Mutex<Option<Instant>>,
}

impl ProgressFile {
    /// The progress file of `chunk` (not written until steps are reported).
    pub(crate) fn new(plan: &Plan, chunk: &ChunkSpec) -> ProgressFile {
        ProgressFile {
            path: plan.state_file(chunk, "progress"),
            steps: AtomicU64::new(0),
            written: Mutex::new(None),
        }
    }

    /// Adds `steps` steps done, and writes the total if the last write is old enough (a
    /// failed write only costs the display).
    pub(crate) fn add(&self, steps: u64) {
        let total = self.steps.fetch_add(steps, Ordering::SeqCst) + steps;
        let mut written = self.written.lock().unwrap_or_else(|e| e.into_inner());
        if written.is_none_or(|at| at.elapsed() >= WRITE_INTERVAL) {
            *written = Some(Instant::now());
            let _ = crate::output::write_atomic(&self.path, format!("{total}\n").as_bytes());
        }
    }
}

impl Drop for ProgressFile {
    fn drop(&mut self) {
        let _ = std::fs::remove_file(&self.path);
    }
}

/// The steps done by the runner of `chunk`, as it last wrote them; None when no runner has
/// written any (not started, finished, or between writes of its first second).
pub fn steps_done(plan: &Plan, chunk: &ChunkSpec) -> Option<u64> {
    super::chunk::read_state(&plan.state_file(chunk, "progress"))?
        .trim()
        .parse()
        .ok()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_chunk_progress_file_is_written_read_back_and_removed() {
        let dir = tempfile::tempdir().unwrap();
        let mut scene = crate::scene::presets::load("s46").unwrap();
        scene.time.sample = 0.01;
        let plan = Plan::create(
            &dir.path().join("plan"),
            &scene,
            &[crate::codes::Code::Native],
            2,
        )
        .unwrap();
        let (first, second) = (&plan.chunks()[0], &plan.chunks()[1]);
        let file = ProgressFile::new(&plan, first);
        assert_eq!(steps_done(&plan, first), None, "nothing reported yet");
        file.add(1000);
        assert_eq!(
            steps_done(&plan, first),
            Some(1000),
            "the first report is written"
        );
        file.add(500);
        assert_eq!(
            steps_done(&plan, first),
            Some(1000),
            "the next waits {WRITE_INTERVAL:?}"
        );
        assert_eq!(steps_done(&plan, second), None, "another chunk's file");
        drop(file);
        assert_eq!(
            steps_done(&plan, first),
            None,
            "removed when the chunk ends"
        );
    }
}
