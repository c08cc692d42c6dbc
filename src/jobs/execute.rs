//! Running a plan's chunks that are not done: an [`Executor`], child processes on this
//! machine ([`super::local`]) or a Slurm job array ([`super::slurm`]), chosen by an enum
//! and driven by [`execute`], which reports its progress (steps done, notes) through a
//! [`Progress`] the caller gives: the command line draws a bar, a library caller may pass
//! [`Silent`]. [`all_done`] then says whether every chunk is done.

use super::{local, slurm, ChunkSpec, ChunkState, Plan};
use crate::files::printable_line;
use std::path::PathBuf;
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::Mutex;
use std::time::Duration;

/// Where the chunks run.
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum Executor {
    /// Child processes on this machine.
    Local,
    /// A Slurm job array (sbatch).
    Slurm,
}

/// sbatch's options that pass through (`Executor::Slurm`).
#[derive(Debug, Clone, Default)]
pub struct SlurmSettings {
    /// `--partition`.
    pub partition: Option<String>,
    /// `--time` of each array task (e.g. `1:00:00`).
    pub time: Option<String>,
    /// `--mem` (e.g. `2G`).
    pub mem: Option<String>,
    /// `--account`.
    pub account: Option<String>,
}

/// How to run a plan's chunks.
#[derive(Debug, Clone)]
pub struct Execution {
    /// Where.
    pub executor: Executor,
    /// Chunks at once (local: default all cores; Slurm: the array's %N, default 64).
    pub jobs: Option<usize>,
    /// sbatch's options.
    pub slurm: SlurmSettings,
    /// Wall-clock limit of each external run in a chunk (`--time-limit` of its runner).
    pub time_limit: Option<Duration>,
    /// The bilayer binary whose `jobs run PLAN --chunk INDEX` runs one chunk.
    pub exe: PathBuf,
    /// Slurm: return after submitting instead of waiting for the array.
    pub no_wait: bool,
}

impl Execution {
    /// Chunks run by `executor`, `jobs` at a time, by the running bilayer binary.
    pub fn new(executor: Executor, jobs: Option<usize>) -> std::io::Result<Execution> {
        Ok(Execution {
            executor,
            jobs,
            slurm: SlurmSettings::default(),
            time_limit: None,
            exe: std::env::current_exe()?,
            no_wait: false,
        })
    }

    /// The arguments added to each chunk runner's command line.
    fn child_args(&self) -> Vec<String> {
        self.time_limit
            .map(|t| vec!["--time-limit".to_string(), t.as_secs_f64().to_string()])
            .unwrap_or_default()
    }
}

/// What [`execute`] tells as it goes.
pub trait Progress: Sync {
    /// A line of news: nothing to run, a chunk failed, a job submitted, how a task ended.
    fn note(&self, line: &str);
    /// Work of `total_steps` time steps of `dt` (s) begins, described by `label`.
    fn begin(&self, total_steps: u64, dt: f64, label: &str);
    /// `done` steps of the work are done; `message` says what has ended.
    fn steps(&self, done: u64, message: &str);
    /// The work has ended.
    fn end(&self);
}

/// A [`Progress`] that tells nothing.
pub struct Silent;

impl Progress for Silent {
    fn note(&self, _line: &str) {}
    fn begin(&self, _total_steps: u64, _dt: f64, _label: &str) {}
    fn steps(&self, _done: u64, _message: &str) {}
    fn end(&self) {}
}

/// How [`execute`] returned.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum Executed {
    /// It waited for the chunks (done or failed: [`all_done`] tells).
    Waited,
    /// It submitted a Slurm array and returned (`no_wait`).
    Submitted {
        /// Slurm's job id.
        job_id: String,
    },
}

/// Runs the chunks of `plan` that are not done as `execution` says. Does not check that
/// every chunk is done: [`all_done`] does.
pub fn execute(
    plan: &Plan,
    execution: &Execution,
    progress: &dyn Progress,
) -> anyhow::Result<Executed> {
    let todo = local::runnable(plan);
    if todo.is_empty() {
        progress.note(&format!(
            "{}: nothing to run (every chunk of this plan is done or has failed)",
            plan.dir().display()
        ));
        return Ok(Executed::Waited);
    }
    match execution.executor {
        Executor::Local => run_locally(plan, execution, &todo, progress),
        Executor::Slurm => return run_on_slurm(plan, execution, &todo, progress),
    }
    Ok(Executed::Waited)
}

/// Submits `todo` as an array and, unless `no_wait`, waits for it.
fn run_on_slurm(
    plan: &Plan,
    execution: &Execution,
    todo: &[ChunkSpec],
    progress: &dyn Progress,
) -> anyhow::Result<Executed> {
    let settings = &execution.slurm;
    let options = slurm::SlurmOptions {
        partition: settings.partition.clone(),
        time: settings.time.clone(),
        mem: settings.mem.clone(),
        account: settings.account.clone(),
        max_parallel: execution.jobs.unwrap_or(64),
        child_args: execution.child_args(),
    };
    let submitted = slurm::submit(plan, &execution.exe, todo, &options)?;
    progress.note(&format!(
        "submitted Slurm job {} ({} array task(s), script {})",
        submitted.job_id,
        submitted.chunks.len(),
        submitted.script.display()
    ));
    if execution.no_wait {
        return Ok(Executed::Submitted {
            job_id: submitted.job_id,
        });
    }
    wait_for_slurm(plan, &submitted, progress)?;
    Ok(Executed::Waited)
}

/// Begins the progress of `chunks` chunks of `plan`.
fn begin_chunks(plan: &Plan, chunks: usize, progress: &dyn Progress) {
    let steps = crate::dem::total_steps(plan.scene()) * chunks as u64;
    let label = match chunks {
        1 => "1 chunk".to_string(),
        n => format!("{n} chunks"),
    };
    progress.begin(steps, plan.scene().dt(), &label);
}

/// The steps done of `chunks`: a whole chunk's for one that `ended`, else what its runner last
/// wrote to its progress file ([`super::progress`]).
fn steps_of(plan: &Plan, chunks: &[ChunkSpec], ended: impl Fn(&ChunkSpec) -> bool) -> u64 {
    let per_chunk = crate::dem::total_steps(plan.scene());
    chunks
        .iter()
        .map(|c| match ended(c) {
            true => per_chunk,
            false => super::progress::steps_done(plan, c)
                .unwrap_or(0)
                .min(per_chunk),
        })
        .sum()
}

/// " | 2/5 chunks ended" for the bar.
fn ended_message(ended: usize, of: usize) -> String {
    format!(" | {ended}/{of} chunks ended")
}

/// Runs `todo` in child processes, `jobs` at a time (default: all cores).
fn run_locally(plan: &Plan, execution: &Execution, todo: &[ChunkSpec], progress: &dyn Progress) {
    let workers = execution.jobs.unwrap_or_else(|| {
        std::thread::available_parallelism().map_or(1, std::num::NonZeroUsize::get)
    });
    begin_chunks(plan, todo.len(), progress);
    let ended = Mutex::new(Vec::<usize>::new());
    let show = || {
        let ended = ended.lock().unwrap_or_else(|e| e.into_inner());
        let steps = steps_of(plan, todo, |c| ended.contains(&c.index));
        progress.steps(steps, &ended_message(ended.len(), todo.len()));
    };
    let running = AtomicBool::new(true);
    let child_args = execution.child_args();
    std::thread::scope(|s| {
        s.spawn(|| {
            while running.load(Ordering::SeqCst) {
                show();
                std::thread::sleep(Duration::from_millis(250));
            }
        });
        local::run(plan, &execution.exe, todo, workers, &child_args, &|end| {
            if let Some(word) = end.skipped {
                progress.note(&format!(
                    "chunk {} ({} run {}) was {word} by another process when its turn came: \
                     not run here",
                    end.chunk.index,
                    end.chunk.code.name(),
                    end.chunk.run
                ));
            } else if !end.ok {
                progress.note(&format!(
                    "chunk {} ({} run {}) failed: {}; log {}",
                    end.chunk.index,
                    end.chunk.code.name(),
                    end.chunk.run,
                    printable_line(&end.detail),
                    printable_line(&end.log.display().to_string())
                ));
            }
            ended
                .lock()
                .unwrap_or_else(|e| e.into_inner())
                .push(end.chunk.index);
            show();
        });
        running.store(false, Ordering::SeqCst);
    });
    progress.end();
}

/// Follows the submitted array until it leaves the queue, then accounts for its tasks.
fn wait_for_slurm(
    plan: &Plan,
    submitted: &slurm::Submitted,
    progress: &dyn Progress,
) -> anyhow::Result<()> {
    begin_chunks(plan, submitted.chunks.len(), progress);
    let ours: Vec<ChunkSpec> = plan
        .chunks()
        .iter()
        .filter(|c| submitted.chunks.contains(&c.index))
        .cloned()
        .collect();
    loop {
        let active = slurm::job_active(&submitted.job_id)?;
        let statuses = super::status(plan);
        let ended = |c: &ChunkSpec| {
            statuses.iter().any(|s| {
                s.chunk.index == c.index
                    && !matches!(s.state, ChunkState::Missing | ChunkState::Running(..))
            })
        };
        let done = ours.iter().filter(|c| ended(c)).count();
        let message = format!(
            "{} (Slurm job {})",
            ended_message(done, ours.len()),
            submitted.job_id
        );
        progress.steps(steps_of(plan, &ours, ended), &message);
        if !active {
            break;
        }
        std::thread::sleep(Duration::from_millis(500));
    }
    progress.end();
    account_for_ended_tasks(plan, submitted, progress)
}

/// After the array has left the queue: every chunk of it that is not done lost its runner
/// (a task killed for its time limit or memory, cancelled, or on a failed node writes no
/// failure of its own), so it is recorded as a failed attempt with how Slurm says the task
/// ended and what to do, and the task's log.
fn account_for_ended_tasks(
    plan: &Plan,
    submitted: &slurm::Submitted,
    progress: &dyn Progress,
) -> anyhow::Result<()> {
    let ends = slurm::task_ends(&submitted.job_id);
    for status in super::status(plan) {
        let chunk = &status.chunk;
        if !submitted.chunks.contains(&chunk.index) {
            continue;
        }
        let end = ends.iter().find(|e| e.task == chunk.index);
        let log = plan
            .dir()
            .join("logs")
            .join(format!("slurm-{}_{}.log", submitted.job_id, chunk.index));
        let how = match end {
            Some(end) => format!(
                "Slurm job {} task {} ended {}{}",
                submitted.job_id,
                chunk.index,
                end.state,
                match end.advice() {
                    "" => String::new(),
                    advice => format!(": {advice}"),
                }
            ),
            None => format!(
                "Slurm job {} task {} ended (Slurm no longer says how)",
                submitted.job_id, chunk.index
            ),
        };
        match status.state {
            ChunkState::Done => {}
            // A live runner on this host is another executor's, not the array's.
            ChunkState::Running(_, ref host) if *host == super::host_name() => {}
            ChunkState::Running(..) | ChunkState::Missing => {
                progress.note(&format!(
                    "chunk {}: {how}, without storing a result",
                    chunk.index
                ));
                super::record_lost(plan, chunk, &format!("{how} without a result"), Some(&log))?;
            }
            // The chunk recorded its own failure; say how its task ended beside it.
            _ => progress.note(&format!("chunk {}: {how}", chunk.index)),
        }
    }
    Ok(())
}

/// The number of chunks of `plan` if every one is done; else fails listing those that are not,
/// with what to do.
pub fn all_done(plan: &Plan) -> anyhow::Result<usize> {
    let statuses = super::status(plan);
    let problems: Vec<String> = statuses
        .iter()
        .filter(|s| !matches!(s.state, ChunkState::Done))
        .map(|s| format!("  chunk {}: {}", s.chunk.index, describe(plan, &s.state)))
        .collect();
    if problems.is_empty() {
        Ok(statuses.len())
    } else {
        anyhow::bail!(
            "{} of {} chunks are not done:\n{}\nre-run `bilayer jobs run {}` to retry (a chunk \
             is tried {} times)",
            problems.len(),
            statuses.len(),
            problems.join("\n"),
            plan.dir().display(),
            super::MAX_ATTEMPTS
        )
    }
}

/// A chunk's `state` in words, with its failure's log (default: the plan's `logs/`).
pub fn describe(plan: &Plan, state: &ChunkState) -> String {
    match state {
        ChunkState::Done => "done".to_string(),
        ChunkState::Running(pid, host) => format!("running (pid {pid} on {host})"),
        ChunkState::Failed(f) => format!(
            "failed {} time(s){}: {} (log {})",
            f.attempts,
            if f.attempts >= super::MAX_ATTEMPTS {
                ", not retried"
            } else {
                ""
            },
            f.error,
            f.log
                .as_deref()
                .map_or(log_dir(plan), |l| l.display().to_string())
        ),
        ChunkState::Missing => "missing".to_string(),
        ChunkState::Refused(why) => format!("refused: {why}"),
    }
}

/// The plan's log directory, as text.
fn log_dir(plan: &Plan) -> String {
    plan.dir().join("logs").display().to_string()
}
