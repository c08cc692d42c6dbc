//! `bilayer reference regenerate`: rerun and rewrite the stored references.

use super::bars::ChunkBar;
use super::{note, SlurmArgs};
use bilayer::codes::Code;
use bilayer::jobs::execute::{all_done, execute, Executor};
use bilayer::output::{OutputError, WhenLocked};
use bilayer::reference::{self, default_size, PlanStart, ReferenceError, ReferenceSize, PRESETS};
use std::path::PathBuf;

/// What `bilayer reference` can do.
#[derive(Debug, clap::Subcommand)]
pub enum ReferenceAction {
    /// Rerun scenes through codes and rewrite `reference/<scene>/<code>/`, each as a job plan
    /// of one chunk per run in `<scene>/.<code>.plan/` (an interrupted regeneration resumes
    /// with the runs it finished). Each reference is locked while it is regenerated: a second
    /// regeneration of it refuses, naming the first one's process id (or waits, with --wait).
    Regenerate(RegenerateArgs),
    /// Rewrite the derived files (stats.csv, summary.json, pdf.csv) of stored references
    /// from their accumulators (recorder.json), without rerunning: after a change of the
    /// statistics or of the output format. The provenance is kept; each swap is atomic.
    Rederive(RederiveArgs),
    /// Write the index of the stored references (`<root>/README.md`): per scene and code the
    /// samples, runs, errors, whether each target is met, the regeneration command and its
    /// recorded cost.
    Index(IndexArgs),
}

/// Options of `bilayer reference rederive`.
#[derive(Debug, clap::Args)]
pub struct RederiveArgs {
    /// Reference directories (`<root>/<scene>/<code>`); default: every reference under
    /// --root that has a recorder.json.
    pub dirs: Vec<PathBuf>,
    /// Directory holding the references.
    #[arg(long, default_value = "reference")]
    pub root: PathBuf,
}

/// Options of `bilayer reference index`.
#[derive(Debug, clap::Args)]
pub struct IndexArgs {
    /// Directory holding the references (`<root>/<scene>/<code>/`).
    #[arg(long, default_value = "reference")]
    pub root: PathBuf,
    /// File to write (default: `<root>/README.md`).
    #[arg(long)]
    pub out: Option<PathBuf>,
}

/// Options of `bilayer reference regenerate`.
#[derive(Debug, clap::Args)]
pub struct RegenerateArgs {
    /// Preset name or scene file (default: every preset).
    #[arg(long)]
    pub scene: Option<String>,
    /// Code (default: native, liggghts and yade).
    #[arg(long, value_enum)]
    pub code: Option<Code>,
    /// Recorded time per run (s, simulated); default: the committed plan for the scene and code.
    #[arg(long, value_parser = super::seconds)]
    pub duration: Option<f64>,
    /// Independent runs (1 to 10000); default: the committed plan.
    #[arg(long, value_parser = super::runs_parser())]
    pub runs: Option<u64>,
    /// Replace a reference made from a different scene (hash), a directory that is not a
    /// bilayer reference, or a plan left by another regeneration (`<scene>/.<code>.plan`).
    #[arg(long)]
    pub force: bool,
    /// Keep the stored reference's runs 0..n and add runs n..N (N: --runs, or the committed
    /// plan) instead of running every run again; bit-identical to a whole regeneration. The
    /// stored reference must be of the same scene and durations, generated inputs and code
    /// version (native: this clean git commit), with its accumulators (recorder.json).
    #[arg(long)]
    pub extend: bool,
    /// Wait for a regeneration of the same reference by another process to finish instead
    /// of refusing.
    #[arg(long)]
    pub wait: bool,
    /// Directory holding the references (`<root>/<scene>/<code>/`).
    #[arg(long, default_value = "reference")]
    pub root: PathBuf,
    /// Where the runs go: child processes here, or a Slurm job array (this process waits
    /// for it, holding the lock).
    #[arg(long, value_enum, default_value_t = Executor::Local)]
    pub executor: Executor,
    /// Runs at once (local: default 1, one run at a time; Slurm: the array's %N, default 64).
    #[arg(long, value_parser = clap::builder::RangedU64ValueParser::<usize>::new().range(1..=4096))]
    pub jobs: Option<usize>,
    #[command(flatten)]
    pub slurm: SlurmArgs,
    #[command(flatten)]
    pub external: super::ExternalArgs,
    #[command(flatten)]
    pub quiet: super::QuietArgs,
}

pub fn run(action: ReferenceAction) -> anyhow::Result<()> {
    match action {
        ReferenceAction::Regenerate(args) => regenerate(&args),
        ReferenceAction::Rederive(args) => rederive(&args),
        ReferenceAction::Index(args) => index(&args),
    }
}

fn rederive(args: &RederiveArgs) -> anyhow::Result<()> {
    let dirs = if args.dirs.is_empty() {
        let mut found = Vec::new();
        for scene in PRESETS {
            for code in Code::ALL {
                let dir = reference::reference_dir(&args.root, scene, code)?;
                if dir.join(reference::RECORDER_FILE).is_file() {
                    found.push(dir);
                }
            }
        }
        if found.is_empty() {
            anyhow::bail!(
                "no reference under {} has a {}; regenerate them first",
                args.root.display(),
                reference::RECORDER_FILE
            );
        }
        found
    } else {
        args.dirs.clone()
    };
    for dir in dirs {
        let dir = reference::rederive(&dir)?;
        note!(
            "{}: derived files rewritten from its accumulators",
            dir.display()
        );
    }
    Ok(())
}

fn index(args: &IndexArgs) -> anyhow::Result<()> {
    anyhow::ensure!(
        args.root.is_dir(),
        "{}: no such directory; give the references' directory with --root",
        args.root.display()
    );
    let out = args
        .out
        .clone()
        .unwrap_or_else(|| args.root.join("README.md"));
    let text = bilayer::report::index::reference_index(&args.root);
    bilayer::output::write_text(&out, &text)?;
    note!("wrote {}", out.display());
    Ok(())
}

fn regenerate(args: &RegenerateArgs) -> anyhow::Result<()> {
    args.external.apply();
    args.quiet.apply();
    let scenes: Vec<String> = match &args.scene {
        Some(s) => vec![s.clone()],
        None => PRESETS.iter().map(|s| s.to_string()).collect(),
    };
    let codes = match args.code {
        Some(c) => vec![c],
        None => Code::ALL.to_vec(),
    };
    for name in &scenes {
        for &code in &codes {
            let default = default_size(name, code);
            let size = ReferenceSize {
                sample_s: args.duration.unwrap_or(default.sample_s),
                runs: args.runs.unwrap_or(default.runs),
            };
            regenerate_one(name, code, size, args)?;
        }
    }
    Ok(())
}

fn regenerate_one(
    name: &str,
    code: Code,
    size: ReferenceSize,
    args: &RegenerateArgs,
) -> anyhow::Result<()> {
    let scene = reference::scene_for(name, size.sample_s)?;
    // Locked and checked before the long run; a concurrent regeneration of the same
    // reference refuses (or, with --wait, waits for us).
    let begin = |when_locked| {
        reference::Regeneration::begin(
            &args.root,
            &scene.name,
            &scene.hash_hex(),
            code,
            args.force,
            when_locked,
        )
    };
    let regeneration = match begin(WhenLocked::Refuse) {
        Err(ReferenceError::Output(OutputError::Locked { dir, owner, .. })) if args.wait => {
            let owner = owner.map_or("pid unknown".to_string(), |p| format!("pid {p}"));
            note!(
                "{}: being regenerated by {owner}; waiting for it to finish",
                dir.display()
            );
            begin(WhenLocked::Wait)?
        }
        Err(e @ ReferenceError::Output(OutputError::Locked { .. })) => {
            anyhow::bail!("{e}; or pass --wait to wait for it")
        }
        other => other?,
    };
    if let Some(pid) = regeneration.took_over_from() {
        note!(
            "{}: took over the lock of pid {pid}, which is no longer running",
            regeneration.dir().display()
        );
    }
    let started = std::time::Instant::now();
    let earlier = match args.extend {
        true => Some(reference::earlier_runs(
            regeneration.dir(),
            &scene,
            code,
            size.runs,
        )?),
        false => None,
    };
    let first = earlier.as_ref().map_or(0, |e| e.runs());
    if first > 0 {
        note!(
            "{}: keeping its {first} stored run(s), adding runs {first}..{}",
            regeneration.dir().display(),
            size.runs
        );
    }
    let (jobs_plan, start) =
        reference::prepare_plan(&regeneration, &scene, code, first..size.runs, args.force)?;
    let dir = jobs_plan.dir().display().to_string();
    let planned = size.runs - first;
    match &start {
        PlanStart::Created => note!("{dir}: plan {} of {planned} run(s)", jobs_plan.id()),
        PlanStart::Resumed { done } => note!(
            "{dir}: resuming plan {}: {done} of {planned} run(s) already done, skipped",
            jobs_plan.id()
        ),
        PlanStart::Replaced { why } => note!(
            "{dir}: replaced a plan of another regeneration ({why}) by plan {}",
            jobs_plan.id()
        ),
    }
    // The local default is one run at a time, as before plans: external codes are one
    // process per run, and the recorded run wall times stay comparable.
    let jobs = match args.executor {
        Executor::Local => Some(args.jobs.unwrap_or(1)),
        Executor::Slurm => args.jobs,
    };
    wait_for_orphaned_chunks(&jobs_plan);
    let execution = super::execution(args.executor, jobs, &args.slurm, &args.external)?;
    execute(&jobs_plan, &execution, &ChunkBar::default())?;
    all_done(&jobs_plan)?;
    let generated =
        reference::generated_from_plan(&jobs_plan, code, started.elapsed().as_secs_f64(), earlier)?;
    let dir = regeneration.store_then(&generated, || reference::remove_plan(&jobs_plan))?;
    note!(
        "{name} {}: {} run(s) x {} s recorded in {:.0} s wall -> {}",
        code.name(),
        size.runs,
        size.sample_s,
        generated.provenance.wall_seconds,
        dir.display()
    );
    Ok(())
}

/// Waits (up to 10 s) for chunk runners of an interrupted regeneration that are still alive on
/// this host: we hold the reference's lock, so no other regeneration runs them; they are the
/// children of a killed executor, told by their parent-death SIGTERM to stop, and would
/// otherwise be skipped as "running" by this one.
fn wait_for_orphaned_chunks(plan: &bilayer::jobs::Plan) {
    let host = bilayer::jobs::host_name();
    let deadline = std::time::Instant::now() + std::time::Duration::from_secs(10);
    loop {
        let alive: Vec<u32> = bilayer::jobs::status(plan)
            .into_iter()
            .filter_map(|s| match s.state {
                bilayer::jobs::ChunkState::Running(pid, h) if h == host => Some(pid),
                _ => None,
            })
            .collect();
        if alive.is_empty() || std::time::Instant::now() > deadline {
            if !alive.is_empty() {
                note!(
                    "chunk runner(s) of an earlier regeneration still alive (pid {alive:?}); \
                     their chunks are skipped this time"
                );
            }
            return;
        }
        std::thread::sleep(std::time::Duration::from_millis(100));
    }
}
