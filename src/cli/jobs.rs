//! `bilayer jobs`: plans of independent chunks, run locally or as a Slurm job array, resumed
//! and merged exactly (`bilayer::jobs`).

use super::bars::SimulatedBar;
use super::{note, out, outln};
use bilayer::ensemble::Code;
use bilayer::files::printable_line;
use bilayer::jobs::{self, local, slurm, ChunkState, Plan};
use bilayer::output::RunOutput;
use serde::Serialize;
use std::path::{Path, PathBuf};

/// `bilayer jobs ...`.
#[derive(Debug, clap::Subcommand)]
pub enum JobsAction {
    /// Write a plan: --chunks independent runs (seed streams 0..N) of the scene per code.
    Plan {
        /// Preset name (s46, s52, ph, fz) or scene file.
        scene: String,
        /// The plan directory to create.
        #[arg(long)]
        out: PathBuf,
        /// Codes, each run --chunks times (repeat or comma-separate).
        #[arg(long = "code", value_enum, value_delimiter = ',', default_values_t = [Code::Native])]
        codes: Vec<Code>,
        /// Chunks (runs) per code, 1 to 10000.
        #[arg(long, value_parser = super::runs_parser())]
        chunks: u64,
        /// Recorded (sample) duration of each chunk in simulated seconds (overrides the
        /// scene's time.sample).
        #[arg(long, value_parser = super::seconds)]
        duration: Option<f64>,
        #[command(flatten)]
        overrides: super::SetArgs,
    },
    /// Run the chunks that are not done (failed ones up to 3 attempts).
    Run(RunJobsArgs),
    /// Each chunk's state (done, running, failed, missing, refused) and a summary line.
    Status {
        /// The plan directory.
        plan: PathBuf,
    },
    /// Merge the done chunks into the files `bilayer run` writes (one directory per code).
    Merge {
        /// The plan directory.
        plan: PathBuf,
        /// Output directory (default: PLAN/merged; with several codes, one subdirectory each).
        #[arg(long)]
        out: Option<PathBuf>,
    },
}

/// Where the chunks run.
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum Executor {
    /// Child processes on this machine.
    Local,
    /// A Slurm job array (sbatch).
    Slurm,
}

/// Options of `bilayer jobs run`.
#[derive(Debug, clap::Args)]
pub struct RunJobsArgs {
    /// The plan directory.
    plan: PathBuf,
    /// Where the chunks run.
    #[arg(long, value_enum, default_value_t = Executor::Local)]
    executor: Executor,
    /// Chunks at once (local: default all cores; Slurm: the array's %N, default 64).
    #[arg(long, value_parser = clap::builder::RangedU64ValueParser::<usize>::new().range(1..=4096))]
    jobs: Option<usize>,
    /// Run only the chunk with this index, in this process (what a Slurm array task runs).
    #[arg(long)]
    chunk: Option<usize>,
    /// With --chunk: the log this process writes to (recorded with a failure).
    #[arg(long, hide = true)]
    log: Option<PathBuf>,
    /// Slurm: return after submitting instead of waiting for the array.
    #[arg(long)]
    no_wait: bool,
    #[command(flatten)]
    slurm: SlurmArgs,
    #[command(flatten)]
    external: super::ExternalArgs,
    #[command(flatten)]
    quiet: super::QuietArgs,
}

/// sbatch's options that pass through (`--executor slurm`).
#[derive(Debug, Clone, clap::Args)]
pub struct SlurmArgs {
    /// Slurm: --partition.
    #[arg(long)]
    partition: Option<String>,
    /// Slurm: --time of each array task (e.g. 1:00:00).
    #[arg(long)]
    time: Option<String>,
    /// Slurm: --mem (e.g. 2G).
    #[arg(long)]
    mem: Option<String>,
    /// Slurm: --account.
    #[arg(long)]
    account: Option<String>,
}

pub fn run(action: JobsAction) -> anyhow::Result<()> {
    match action {
        JobsAction::Plan {
            scene,
            out,
            codes,
            chunks,
            duration,
            overrides,
        } => {
            let mut scene = overrides.load(&scene)?;
            if let Some(d) = duration {
                scene.time.sample = d;
            }
            let plan = Plan::create(&out, &scene, &codes, chunks)?;
            note!(
                "{}: plan {} of {} chunk(s) ({} x {}) of {}, {} + {} + {} s each; run it with \
                 `bilayer jobs run {}`",
                plan.dir().display(),
                plan.id(),
                plan.chunks().len(),
                codes.iter().map(|c| c.name()).collect::<Vec<_>>().join(","),
                chunks,
                scene.name,
                scene.time.settle,
                scene.time.transient,
                scene.time.sample,
                plan.dir().display()
            );
            Ok(())
        }
        JobsAction::Run(args) => run_plan(args),
        JobsAction::Status { plan } => print_status(&Plan::open(&plan)?),
        JobsAction::Merge { plan, out } => merge(&Plan::open(&plan)?, out),
    }
}

fn run_plan(args: RunJobsArgs) -> anyhow::Result<()> {
    args.external.apply();
    args.quiet.apply();
    let plan = Plan::open(&args.plan)?;
    if let Some(index) = args.chunk {
        let chunk = plan.chunks().get(index).ok_or_else(|| {
            anyhow::anyhow!(
                "--chunk {index}: the plan has chunks 0 to {}",
                plan.chunks().len() - 1
            )
        })?;
        let started = std::time::Instant::now();
        let outcome = jobs::run_chunk(&plan, chunk, args.log.as_deref(), &|_| {})?;
        note!(
            "chunk {index} ({} run {}, id {}): {} in {:.1} s",
            chunk.code.name(),
            chunk.run,
            chunk.id,
            match outcome {
                jobs::ChunkOutcome::Ran => "done",
                jobs::ChunkOutcome::AlreadyDone => "already done",
            },
            started.elapsed().as_secs_f64()
        );
        return Ok(());
    }
    let started = std::time::Instant::now();
    let waited = execute(
        &plan,
        args.executor,
        args.jobs,
        &args.slurm,
        args.no_wait,
        &args.external,
    )?;
    if waited {
        note!("{:.1} s", started.elapsed().as_secs_f64());
        finished_or_failed(&plan)?;
    }
    Ok(())
}

/// Runs the chunks of `plan` that are not done with `executor`, `jobs` at a time (local:
/// default all cores; Slurm: default 64), each child or task with the time limit of
/// `external`. Returns whether it waited for them (false: submitted with `no_wait`, the job
/// id printed). Does not check that every chunk is done: [`finished_or_failed`] does.
pub(crate) fn execute(
    plan: &Plan,
    executor: Executor,
    jobs: Option<usize>,
    slurm_args: &SlurmArgs,
    no_wait: bool,
    external: &super::ExternalArgs,
) -> anyhow::Result<bool> {
    let todo = local::runnable(plan);
    let exe = std::env::current_exe()?;
    let child_args: Vec<String> = external
        .time_limit
        .map(|t| vec!["--time-limit".to_string(), t.as_secs_f64().to_string()])
        .unwrap_or_default();
    if todo.is_empty() {
        note!(
            "{}: nothing to run (every chunk of this plan is done or has failed)",
            plan.dir().display()
        );
        return Ok(true);
    }
    match executor {
        Executor::Local => run_locally(plan, &exe, &todo, jobs, &child_args),
        Executor::Slurm => {
            let options = slurm::SlurmOptions {
                partition: slurm_args.partition.clone(),
                time: slurm_args.time.clone(),
                mem: slurm_args.mem.clone(),
                account: slurm_args.account.clone(),
                max_parallel: jobs.unwrap_or(64),
                child_args,
            };
            let submitted = slurm::submit(plan, &exe, &todo, &options)?;
            note!(
                "submitted Slurm job {} ({} array task(s), script {})",
                submitted.job_id,
                submitted.chunks.len(),
                submitted.script.display()
            );
            if no_wait {
                outln!("{}", submitted.job_id)?;
                return Ok(false);
            }
            wait_for_slurm(plan, &submitted)?;
        }
    }
    Ok(true)
}

/// A bar of the simulated time of `chunks` chunks of `plan`.
fn chunk_bar(plan: &Plan, chunks: usize) -> SimulatedBar {
    let steps = bilayer::dem::total_steps(plan.scene()) * chunks as u64;
    let label = match chunks {
        1 => "1 chunk".to_string(),
        n => format!("{n} chunks"),
    };
    SimulatedBar::new(steps, plan.scene().dt(), label)
}

/// The steps done of `chunks`: a whole chunk's for one that `ended`, else what its runner last
/// wrote to its progress file ([`jobs::progress`]).
fn steps_of(
    plan: &Plan,
    chunks: &[jobs::ChunkSpec],
    ended: impl Fn(&jobs::ChunkSpec) -> bool,
) -> u64 {
    let per_chunk = bilayer::dem::total_steps(plan.scene());
    chunks
        .iter()
        .map(|c| match ended(c) {
            true => per_chunk,
            false => jobs::progress::steps_done(plan, c)
                .unwrap_or(0)
                .min(per_chunk),
        })
        .sum()
}

/// " | 2/5 chunks ended" for the bar.
fn ended_message(ended: usize, of: usize) -> String {
    format!(" | {ended}/{of} chunks ended")
}

fn run_locally(
    plan: &Plan,
    exe: &Path,
    todo: &[jobs::ChunkSpec],
    jobs: Option<usize>,
    child_args: &[String],
) {
    let workers = jobs.unwrap_or_else(|| {
        std::thread::available_parallelism().map_or(1, std::num::NonZeroUsize::get)
    });
    let bar = chunk_bar(plan, todo.len());
    bar.tick_every(std::time::Duration::from_secs(1));
    let ended = std::sync::Mutex::new(Vec::<usize>::new());
    let show = || {
        let ended = ended.lock().unwrap_or_else(|e| e.into_inner());
        let steps = steps_of(plan, todo, |c| ended.contains(&c.index));
        bar.set_steps(steps, &ended_message(ended.len(), todo.len()));
    };
    let running = std::sync::atomic::AtomicBool::new(true);
    std::thread::scope(|s| {
        s.spawn(|| {
            while running.load(std::sync::atomic::Ordering::SeqCst) {
                show();
                std::thread::sleep(std::time::Duration::from_millis(250));
            }
        });
        local::run(plan, exe, todo, workers, child_args, &|end| {
            if !end.ok {
                bar.suspend(|| {
                    note!(
                        "chunk {} ({} run {}) failed: {}; log {}",
                        end.chunk.index,
                        end.chunk.code.name(),
                        end.chunk.run,
                        printable_line(&end.detail),
                        printable_line(&end.log.display().to_string())
                    )
                });
            }
            ended
                .lock()
                .unwrap_or_else(|e| e.into_inner())
                .push(end.chunk.index);
            show();
        });
        running.store(false, std::sync::atomic::Ordering::SeqCst);
    });
    bar.finish();
}

fn wait_for_slurm(plan: &Plan, submitted: &slurm::Submitted) -> anyhow::Result<()> {
    let bar = chunk_bar(plan, submitted.chunks.len());
    let ours: Vec<jobs::ChunkSpec> = plan
        .chunks()
        .iter()
        .filter(|c| submitted.chunks.contains(&c.index))
        .cloned()
        .collect();
    loop {
        let active = slurm::job_active(&submitted.job_id)?;
        let statuses = jobs::status(plan);
        let ended = |c: &jobs::ChunkSpec| {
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
        bar.set_steps(steps_of(plan, &ours, ended), &message);
        if !active {
            break;
        }
        std::thread::sleep(std::time::Duration::from_millis(500));
    }
    bar.finish();
    account_for_ended_tasks(plan, submitted)
}

/// After the array has left the queue: every chunk of it that is not done lost its runner
/// (a task killed for its time limit or memory, cancelled, or on a failed node writes no
/// failure of its own), so it is recorded as a failed attempt with how Slurm says the task
/// ended and what to do, and the task's log.
fn account_for_ended_tasks(plan: &Plan, submitted: &slurm::Submitted) -> anyhow::Result<()> {
    let ends = slurm::task_ends(&submitted.job_id);
    for status in jobs::status(plan) {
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
            ChunkState::Running(_, ref host) if *host == jobs::host_name() => {}
            ChunkState::Running(..) | ChunkState::Missing => {
                note!("chunk {}: {how}, without storing a result", chunk.index);
                jobs::record_lost(plan, chunk, &format!("{how} without a result"), Some(&log))?;
            }
            // The chunk recorded its own failure; say how its task ended beside it.
            _ => note!("chunk {}: {how}", chunk.index),
        }
    }
    Ok(())
}

/// Fails unless every chunk is done, or says how to merge them.
fn finished_or_failed(plan: &Plan) -> anyhow::Result<()> {
    let n = all_done(plan)?;
    note!(
        "all {n} chunks done; merge with `bilayer jobs merge {}`",
        plan.dir().display()
    );
    Ok(())
}

/// The number of chunks of `plan` if every one is done; else fails listing those that are not,
/// with what to do.
pub(crate) fn all_done(plan: &Plan) -> anyhow::Result<usize> {
    let statuses = jobs::status(plan);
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
            jobs::MAX_ATTEMPTS
        )
    }
}

fn describe(plan: &Plan, state: &ChunkState) -> String {
    match state {
        ChunkState::Done => "done".to_string(),
        ChunkState::Running(pid, host) => format!("running (pid {pid} on {host})"),
        ChunkState::Failed(f) => format!(
            "failed {} time(s){}: {} (log {})",
            f.attempts,
            if f.attempts >= jobs::MAX_ATTEMPTS {
                ", not retried"
            } else {
                ""
            },
            f.error,
            f.log
                .as_ref()
                .map_or(plan.dir().join("logs").display().to_string(), |l| l
                    .display()
                    .to_string())
        ),
        ChunkState::Missing => "missing".to_string(),
        ChunkState::Refused(why) => format!("refused: {why}"),
    }
}

fn print_status(plan: &Plan) -> anyhow::Result<()> {
    let statuses = jobs::status(plan);
    outln!("{:>5} {:8} {:>5} {:16} state", "index", "code", "run", "id")?;
    let mut counts = std::collections::BTreeMap::new();
    for s in &statuses {
        *counts.entry(s.state.word()).or_insert(0usize) += 1;
        outln!(
            "{:>5} {:8} {:>5} {:16} {}",
            s.chunk.index,
            s.chunk.code.name(),
            s.chunk.run,
            s.chunk.id,
            printable_line(&describe(plan, &s.state))
        )?;
    }
    let summary: Vec<String> = ["done", "running", "failed", "missing", "refused"]
        .iter()
        .map(|w| format!("{} {w}", counts.get(w).copied().unwrap_or(0)))
        .collect();
    outln!("{} chunks: {}", statuses.len(), summary.join(", "))?;
    Ok(())
}

/// What `run.json` of a merged result adds: the plan it came from, and the plans that
/// extended it with more runs (an extended sweep point), in run order.
#[derive(Serialize)]
struct MergedFrom {
    plan: PlanRecord,
    #[serde(skip_serializing_if = "Vec::is_empty")]
    extended_by: Vec<PlanRecord>,
}

#[derive(Serialize)]
struct PlanRecord {
    dir: String,
    id: String,
    chunks: Vec<String>,
}

impl PlanRecord {
    fn of(plan: &Plan, code: Code) -> PlanRecord {
        PlanRecord {
            dir: plan.dir().display().to_string(),
            id: plan.id().to_string(),
            chunks: plan
                .chunks()
                .iter()
                .filter(|c| c.code == code)
                .map(|c| c.id.clone())
                .collect(),
        }
    }
}

/// Merges the done chunks of `code` into `target` (the files `bilayer run` writes, with the
/// plan recorded in run.json); returns the ensemble and the directory written.
pub(crate) fn merge_into(
    plan: &Plan,
    code: Code,
    target: &Path,
) -> anyhow::Result<(bilayer::ensemble::Ensemble, PathBuf)> {
    merge_stages_into(std::slice::from_ref(plan), code, target)
}

/// [`merge_into`] for plans of consecutive runs of one scene (the first, then the ones that
/// extended it: [`jobs::merge_stages`]), all recorded in run.json.
pub(crate) fn merge_stages_into(
    plans: &[Plan],
    code: Code,
    target: &Path,
) -> anyhow::Result<(bilayer::ensemble::Ensemble, PathBuf)> {
    let started = std::time::Instant::now();
    let ensemble = jobs::merge_stages(plans, code)?;
    let (first, later) = plans.split_first().expect("merge_stages refuses no plans");
    let staged = RunOutput::begin(target)?;
    let record = MergedFrom {
        plan: PlanRecord::of(first, code),
        extended_by: later.iter().map(|p| PlanRecord::of(p, code)).collect(),
    };
    let provenance = bilayer::reference::Provenance::of_run(
        first.scene(),
        &ensemble,
        started.elapsed().as_secs_f64(),
    );
    bilayer::output::write_results(
        first.scene(),
        &ensemble.summary,
        &provenance,
        staged.path(),
        Some(record),
    )?;
    Ok((ensemble, staged.commit()?))
}

fn merge(plan: &Plan, out: Option<PathBuf>) -> anyhow::Result<()> {
    let root = out.unwrap_or_else(|| plan.dir().join("merged"));
    let codes = plan.codes();
    for &code in &codes {
        let target = if codes.len() == 1 {
            root.clone()
        } else {
            root.join(code.name())
        };
        let (ensemble, written) = merge_into(plan, code, &target)?;
        note!(
            "{}: {} run(s) merged into {}",
            code.name(),
            ensemble.runs.len(),
            written.display()
        );
        out!("{}", bilayer::stats::table(&ensemble.summary))?;
    }
    Ok(())
}
