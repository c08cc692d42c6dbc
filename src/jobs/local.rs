//! The local executor: the runnable chunks of a plan, `jobs` at a time, each in a child
//! process `bilayer jobs run PLAN --chunk INDEX` (the same entry point a Slurm array task
//! uses) with its output in the chunk's log. A failed chunk does not stop the others; a
//! child is sent SIGTERM when its executor dies (PR_SET_PDEATHSIG), on which it ends its
//! external code's processes and exits, and since a chunk's result appears by one
//! rename, killing the executor keeps every completed chunk and leaves no half-written one.

use super::{status, ChunkSpec, Plan};
use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};
use std::sync::atomic::{AtomicUsize, Ordering};
use std::sync::Mutex;

/// The end of one chunk's child process.
#[derive(Debug, Clone)]
pub struct Finished {
    /// The chunk.
    pub chunk: ChunkSpec,
    /// Whether it exited successfully.
    pub ok: bool,
    /// Its log.
    pub log: PathBuf,
    /// Exit status or the spawn error.
    pub detail: String,
    /// Not run here: when its turn came the chunk was no longer runnable (another process on
    /// the same plan had finished it or was running it); its state then, as one word.
    pub skipped: Option<&'static str>,
}

/// The chunks the executor will run: those not done, not running and not failed
/// [`super::MAX_ATTEMPTS`] times.
pub fn runnable(plan: &Plan) -> Vec<ChunkSpec> {
    status(plan)
        .into_iter()
        .filter(|s| s.state.runnable())
        .map(|s| s.chunk)
        .collect()
}

/// Runs `chunks` of `plan` with the bilayer binary `exe`, at most `jobs` at a time, calling
/// `finished` as each ends (from worker threads); `child_args` are added to each child's
/// command line (e.g. `--time-limit`). A chunk that is no longer runnable when its turn comes
/// (done or running by another process on the plan) is skipped, and its end says so. Returns
/// every end, in completion order.
pub fn run(
    plan: &Plan,
    exe: &Path,
    chunks: &[ChunkSpec],
    jobs: usize,
    child_args: &[String],
    finished: &(dyn Fn(&Finished) + Sync),
) -> Vec<Finished> {
    // SIGINT/SIGTERM then exit with 130/143 (not death by the signal), and the children
    // learn of it through their parent-death signal.
    crate::codes::process_group::install_signal_handler();
    let next = AtomicUsize::new(0);
    let ends = Mutex::new(Vec::new());
    std::thread::scope(|s| {
        for _ in 0..jobs.clamp(1, chunks.len().max(1)) {
            s.spawn(|| loop {
                let i = next.fetch_add(1, Ordering::SeqCst);
                let Some(chunk) = chunks.get(i) else {
                    return;
                };
                // Another executor or `jobs run` on the same plan may have taken the chunk since
                // `chunks` was listed: it is left to them, not failed here.
                let state = super::state_of(plan, chunk);
                let end = match state.runnable() {
                    true => run_child(plan, exe, chunk, child_args),
                    false => Finished {
                        chunk: chunk.clone(),
                        ok: true,
                        log: plan.log_file(chunk),
                        detail: format!("{} by another process; not run here", state.word()),
                        skipped: Some(state.word()),
                    },
                };
                finished(&end);
                ends.lock().unwrap_or_else(|e| e.into_inner()).push(end);
            });
        }
    });
    ends.into_inner().unwrap_or_else(|e| e.into_inner())
}

fn run_child(plan: &Plan, exe: &Path, chunk: &ChunkSpec, child_args: &[String]) -> Finished {
    let log = plan.log_file(chunk);
    let end = |ok: bool, detail: String| Finished {
        chunk: chunk.clone(),
        ok,
        log: log.clone(),
        detail,
        skipped: None,
    };
    if let Err(e) = plan.make_work_dirs() {
        return end(false, e.to_string());
    }
    let file = match crate::files::open_for_write(&log, crate::files::WriteMode::Append) {
        Ok(f) => f,
        Err(e) => return end(false, format!("cannot open the log {}: {e}", log.display())),
    };
    let err_file = match file.try_clone() {
        Ok(f) => f,
        Err(e) => return end(false, format!("log {}: {e}", log.display())),
    };
    let mut command = Command::new(exe);
    command
        .arg("jobs")
        .arg("run")
        .arg(plan.dir())
        .arg("--chunk")
        .arg(chunk.index.to_string())
        .arg("--log")
        .arg(&log)
        .args(child_args)
        .stdin(Stdio::null())
        .stdout(file)
        .stderr(err_file);
    #[cfg(target_os = "linux")]
    {
        use std::os::unix::process::CommandExt;
        // SAFETY: prctl is async-signal-safe; nothing else runs between fork and exec.
        unsafe {
            command.pre_exec(|| {
                // SIGTERM, not SIGKILL: the chunk's handler then ends its LIGGGHTS or YADE
                // session (their own sessions, which nothing else would end) before exiting.
                if libc::prctl(libc::PR_SET_PDEATHSIG, libc::SIGTERM) != 0 {
                    return Err(std::io::Error::last_os_error());
                }
                Ok(())
            });
        }
    }
    match command.status() {
        Ok(s) if s.success() => end(true, "done".to_string()),
        Ok(s) => end(false, format!("exited with {s}")),
        Err(e) => end(false, format!("could not start {}: {e}", exe.display())),
    }
}
