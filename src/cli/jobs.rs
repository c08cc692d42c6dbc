//! `bilayer jobs`: plans of independent chunks, run locally or as a Slurm job array, resumed
//! and merged exactly (`bilayer::jobs`).

use super::bars::ChunkBar;
use super::{note, out, outln, SlurmArgs};
use bilayer::codes::Code;
use bilayer::files::printable_line;
use bilayer::jobs::execute::{all_done, describe, execute, Executed, Executor};
use bilayer::jobs::{self, Plan};
use bilayer::sweep::merge::merge_into;
use std::path::PathBuf;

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
    let execution = super::execution(args.executor, args.jobs, &args.slurm, &args.external)?;
    let execution = bilayer::jobs::execute::Execution {
        no_wait: args.no_wait,
        ..execution
    };
    match execute(&plan, &execution, &ChunkBar::default())? {
        Executed::Submitted { job_id } => outln!("{job_id}")?,
        Executed::Waited => {
            note!("{:.1} s", started.elapsed().as_secs_f64());
            finished_or_failed(&plan)?;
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
