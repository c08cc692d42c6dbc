//! The command line: parse arguments, call the library, show progress, write files.

mod bars;
mod bench;
mod converge;
mod emit;
mod jobs;
mod reference;
mod report;
mod run;
mod scene;
mod sweep;
mod tradeoff;
mod validate;

pub use validate::{CouldNotJudge, NOT_JUDGED_EXIT};

use clap::{Parser, Subcommand};
use std::io::Write as _;
use std::path::PathBuf;

/// Writes to stdout like `print!`, but returns the error instead of panicking; a closed
/// reader (`bilayer scene list | head -1`) gives [`StdoutClosed`], which `main` turns into a
/// quiet exit.
macro_rules! out {
    ($($arg:tt)*) => {
        $crate::cli::write_stdout(format_args!($($arg)*))
    };
}

/// `out!` with a line break.
macro_rules! outln {
    ($($arg:tt)*) => {
        $crate::cli::write_stdout(format_args!("{}\n", format_args!($($arg)*)))
    };
}

/// Writes a progress or diagnostic line to stderr like `eprintln!`, ignoring a failed write
/// (a closed stderr must not stop a run whose results go to files and whose exit status
/// says how it went). Nothing under `--quiet` ([`quiet`]).
macro_rules! note {
    ($($arg:tt)*) => {{
        use std::io::Write as _;
        if !$crate::cli::quiet() {
            let _ = writeln!(std::io::stderr(), $($arg)*);
        }
    }};
}

pub(crate) use {note, out, outln};

static QUIET: std::sync::atomic::AtomicBool = std::sync::atomic::AtomicBool::new(false);

/// Whether `--quiet` was given: no notes and no progress bars on stderr (errors still are).
pub fn quiet() -> bool {
    QUIET.load(std::sync::atomic::Ordering::Relaxed)
}

/// `bar`, hidden under `--quiet`.
pub fn progress(bar: indicatif::ProgressBar) -> indicatif::ProgressBar {
    if quiet() {
        bar.set_draw_target(indicatif::ProgressDrawTarget::hidden());
    }
    bar
}

/// Options of the commands that run codes: the base seed, the output on stderr and stdout.
#[derive(Debug, Clone, Default, clap::Args)]
pub struct RunFlags {
    /// Base seed of the seed streams (run k of an ensemble uses stream k of it), in place of
    /// the scene's `seed`; recorded in scene.toml and run.json. 0 to 2^63 - 1, the range a
    /// scene's `seed` has.
    #[arg(long, value_name = "N", value_parser = clap::builder::RangedU64ValueParser::<u64>::new().range(0..=bilayer::scene::MAX_SEED))]
    pub seed: Option<u64>,
    /// No progress bars and no notes on stderr (errors are still reported there).
    #[arg(long)]
    pub quiet: bool,
    /// Print the machine-readable summary as JSON on stdout, and nothing else there (the
    /// table goes away; notes stay on stderr unless --quiet).
    #[arg(long)]
    pub json: bool,
}

impl RunFlags {
    /// Makes `--quiet` the process's setting.
    pub fn apply(&self) {
        QUIET.store(self.quiet, std::sync::atomic::Ordering::Relaxed);
    }

    /// Puts `--seed` into the scene (which stays valid: --seed has the scene's range).
    pub fn apply_to(&self, scene: &mut bilayer::scene::Scene) {
        if let Some(seed) = self.seed {
            scene.seed = seed;
        }
    }

    /// Prints `value` as pretty JSON on stdout when `--json` was given; returns whether it did.
    pub fn print_json<T: serde::Serialize>(&self, value: &T) -> anyhow::Result<bool> {
        if self.json {
            outln!("{}", serde_json::to_string_pretty(value)?)?;
        }
        Ok(self.json)
    }
}

/// `--quiet` of the long commands whose results are files (reference regenerate, jobs run).
#[derive(Debug, Clone, Default, clap::Args)]
pub struct QuietArgs {
    /// No progress bars and no notes on stderr (errors are still reported there).
    #[arg(long)]
    pub quiet: bool,
}

impl QuietArgs {
    /// Makes `--quiet` the process's setting.
    pub fn apply(&self) {
        QUIET.store(self.quiet, std::sync::atomic::Ordering::Relaxed);
    }
}

/// `--set PATH=VALUE` of the commands that load one scene (run, validate, jobs plan).
#[derive(Debug, Clone, Default, clap::Args)]
pub struct SetArgs {
    /// Override a scene field by its TOML path, e.g. `--set contact.lower_lower.friction=0.1`
    /// (repeatable, applied in order; the result is validated before anything runs and is the
    /// scene the results record).
    #[arg(long = "set", value_name = "PATH=VALUE")]
    pub set: Vec<bilayer::scene::Override>,
}

impl SetArgs {
    /// The scene `name` (preset or file) with the overrides applied; an override that names
    /// no field, or gives a value the field refuses, is an error naming its path.
    pub fn load(&self, name: &str) -> anyhow::Result<bilayer::scene::Scene> {
        let scene = bilayer::valid::ValidScene::load(name)?;
        Ok(bilayer::scene::overrides::apply(&scene, &self.set)?)
    }
}

/// `--threads` of the commands that run the native engine in parallel.
#[derive(Debug, Clone, Default, clap::Args)]
pub struct ThreadArgs {
    /// Worker threads (default: all cores); results do not depend on it.
    #[arg(long, value_parser = clap::builder::RangedU64ValueParser::<usize>::new().range(1..=4096))]
    pub threads: Option<usize>,
}

impl ThreadArgs {
    /// Sizes the process's worker pool.
    pub fn apply(&self) -> anyhow::Result<()> {
        set_threads(self.threads)
    }
}

/// Sizes the process's rayon pool to `threads` (None: all cores).
pub fn set_threads(threads: Option<usize>) -> anyhow::Result<()> {
    if let Some(n) = threads {
        rayon::ThreadPoolBuilder::new()
            .num_threads(n)
            .build_global()
            .map_err(|e| anyhow::anyhow!("--threads {n}: {e}"))?;
    }
    Ok(())
}

/// bilayer stopped on SIGINT or SIGTERM (after keeping what was complete, or with nothing
/// written): `main` exits with 128 + the signal's number, 130 or 143.
#[derive(Debug, thiserror::Error)]
#[error("{message}")]
pub struct Interrupted {
    /// The signal's number.
    pub signal: i32,
    /// What was kept, and where.
    pub message: String,
}

/// Stdout was closed by its reader before everything was written.
#[derive(Debug, thiserror::Error)]
#[error("stdout closed by its reader")]
pub struct StdoutClosed;

/// Writes and flushes `args` to stdout; a broken pipe becomes [`StdoutClosed`].
pub fn write_stdout(args: std::fmt::Arguments) -> anyhow::Result<()> {
    let mut stdout = std::io::stdout().lock();
    match stdout.write_fmt(args).and_then(|()| stdout.flush()) {
        Ok(()) => Ok(()),
        Err(e) if e.kind() == std::io::ErrorKind::BrokenPipe => Err(StdoutClosed.into()),
        Err(e) => Err(anyhow::Error::new(e).context("writing to stdout")),
    }
}

/// Whether `error` is (or wraps) [`StdoutClosed`].
pub fn is_stdout_closed(error: &anyhow::Error) -> bool {
    error.chain().any(|e| e.is::<StdoutClosed>())
}

/// Parses a duration in simulated seconds: finite and > 0. (Upper bounds depend on the
/// scene's dt: scene validation refuses more than `bilayer::scene::MAX_STEPS` steps.)
pub fn seconds(text: &str) -> Result<f64, String> {
    let value: f64 = text
        .parse()
        .map_err(|e| format!("'{text}' is not a number of seconds: {e}"))?;
    if value.is_finite() && value > 0.0 {
        Ok(value)
    } else {
        Err(format!(
            "must be a finite number of seconds > 0, got {text}"
        ))
    }
}

/// Parses a duration in simulated seconds that may be 0: finite and >= 0.
pub fn seconds_or_zero(text: &str) -> Result<f64, String> {
    let value: f64 = text
        .parse()
        .map_err(|e| format!("'{text}' is not a number of seconds: {e}"))?;
    if value.is_finite() && value >= 0.0 {
        Ok(value)
    } else {
        Err(format!(
            "must be a finite number of seconds >= 0, got {text}"
        ))
    }
}

/// Largest duration (simulated s) of the short measurements of `bench` and `tradeoff`
/// (defaults 0.05 to 2 s): a bound on steps whatever dt the sweep chooses.
pub const MAX_SHORT_SECONDS: f64 = 1000.0;

/// Parses a short measurement's duration: as [`seconds`], and at most [`MAX_SHORT_SECONDS`].
pub fn short_seconds(text: &str) -> Result<f64, String> {
    let value = seconds(text)?;
    if value <= MAX_SHORT_SECONDS {
        Ok(value)
    } else {
        Err(format!(
            "at most {MAX_SHORT_SECONDS} simulated seconds for a timing run, got {text}"
        ))
    }
}

/// `--runs`: 1 to `bilayer::codes::MAX_RUNS`.
fn runs_parser() -> clap::builder::RangedU64ValueParser<u64> {
    clap::builder::RangedU64ValueParser::<u64>::new().range(1..=bilayer::codes::MAX_RUNS)
}

/// bilayer: a DEM of one tracer on a vibrated granular monolayer, cross-checked against
/// LIGGGHTS and YADE.
#[derive(Debug, Parser)]
#[command(name = "bilayer", version, about, long_about = None)]
pub struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Debug, Subcommand)]
enum Command {
    /// Simulate a scene (default: the s46 preset) and measure the tracer's and the lower
    /// layer's velocity statistics as the 955 fps camera sees them.
    Run(run::RunArgs),
    /// Long computations as plans of chunks: run locally or as a Slurm job array, resumed,
    /// merged exactly into the files `bilayer run` writes.
    Jobs {
        #[command(subcommand)]
        action: jobs::JobsAction,
    },
    /// Tables, SVG figures and provenance of result directories: report.html, report.md and
    /// figures/*.svg.
    Report(report::ReportArgs),
    /// Inspect the built-in scenes or check a scene file.
    Scene {
        #[command(subcommand)]
        action: scene::SceneAction,
    },
    /// LIGGGHTS input decks.
    Liggghts {
        #[command(subcommand)]
        action: EmitAction,
    },
    /// YADE scripts.
    Yade {
        #[command(subcommand)]
        action: EmitAction,
    },
    /// The cross-code ladder for a scene: impacts against closed forms, then scene statistics
    /// through each code compared by z-score (exit status 0: everything judged and agrees;
    /// 1: a disagreement; 2: nothing disagrees but something could not be judged).
    Validate(validate::ValidateArgs),
    /// Stored reference statistics (reference/<scene>/<code>/).
    Reference {
        #[command(subcommand)]
        action: reference::ReferenceAction,
    },
    /// Time the native engine (and LIGGGHTS/YADE) on a scene: ns per particle-step and wall
    /// seconds per simulated second, with the saving of each specialisation.
    Bench {
        /// Preset names or scene files, comma-separated (e.g. s46,s52,ph,fz): all timed in
        /// this one run.
        #[arg(default_value = "s46", value_delimiter = ',')]
        scene: Vec<String>,
        /// Codes to time, comma-separated.
        #[arg(long, value_enum, default_value = "native", value_delimiter = ',')]
        codes: Vec<bilayer::codes::Code>,
        /// Simulated seconds per timing run.
        #[arg(long, default_value_t = 2.0, value_parser = short_seconds)]
        seconds: f64,
        /// Timing runs per case (the median is reported), 1 to 1000.
        #[arg(long, default_value_t = 3,
              value_parser = clap::builder::RangedU64ValueParser::<usize>::new().range(1..=1000))]
        repeats: usize,
        /// Also time the scene with each specialisation switched off.
        #[arg(long)]
        variants: bool,
        /// Scaling series: time a periodic box of n x n lower spheres and the tracer of `ph`
        /// for each n given (e.g. 8,16,32,64,128: 65 to 16385 spheres) for --seconds each,
        /// natively, and print ns per particle-step against the system size.
        #[arg(long, value_delimiter = ',')]
        scaling: Vec<usize>,
        /// Layout of the scaling boxes: `lattice`, ph's close-packed layer (even n), which
        /// keeps its particles' row order; `random`, a fluid layer at coverage 0.5 whose
        /// particles start in random order.
        #[arg(long, value_enum, default_value = "lattice")]
        scaling_layout: bilayer::timing::ScalingLayout,
        /// Native runs of an ensemble timed for the throughput line (0: skip).
        #[arg(long, default_value_t = 2,
              value_parser = clap::builder::RangedU64ValueParser::<u64>::new()
                  .range(0..=bilayer::codes::MAX_RUNS))]
        throughput_runs: u64,
        /// Directory for bench.csv and bench.json.
        #[arg(long)]
        out: Option<PathBuf>,
        #[command(flatten)]
        external: ExternalArgs,
        #[command(flatten)]
        flags: RunFlags,
        #[command(flatten)]
        threads: ThreadArgs,
    },
    /// Sweep time step, collision time and scheme; measure error and cost; write
    /// tradeoff.csv and tradeoff.svg (error against cost, Pareto front marked).
    Tradeoff(tradeoff::TradeoffArgs),
    /// Sweep scene parameters (`--set PATH=V1,V2,...`): one job plan per point, run locally
    /// or on Slurm and resumed by the same command; each point merged into a result
    /// directory, all tabulated in sweep.csv and drawn against each parameter.
    Sweep(sweep::SweepArgs),
    /// The dt study of a scene: a ladder of time.steps_per_collision run as a sweep (or
    /// existing results, --points); each full-cell observable fitted against dt, its bias at
    /// the scene's own dt and a verdict; converge.json, converge.csv and converge.svg.
    Converge(converge::ConvergeArgs),
}

#[derive(Debug, Subcommand)]
enum EmitAction {
    /// Write the input files of a scene (LIGGGHTS: in.bilayer, atoms.data; YADE: a script).
    Emit {
        /// Preset name or scene file.
        scene: String,
        /// Directory to write into.
        #[arg(long, default_value = ".")]
        out: PathBuf,
        /// Ensemble member whose initial placement the deck uses.
        #[arg(long, default_value_t = 0)]
        run: u64,
    },
}

impl EmitAction {
    /// Runs the action for `code` (the command it was given under).
    fn run(self, code: bilayer::codes::Code) -> anyhow::Result<()> {
        match self {
            EmitAction::Emit { scene, out, run } => emit::inputs(code, &scene, run, &out),
        }
    }
}

/// Options of the commands that run external codes (LIGGGHTS, YADE).
#[derive(Debug, Clone, clap::Args)]
pub struct ExternalArgs {
    /// Wall-clock limit per external run (s): LIGGGHTS or YADE, with everything it started, is
    /// killed after it and the command fails. Default: 1 hour, or more for long runs.
    #[arg(long, value_name = "SECONDS", value_parser = positive_seconds)]
    pub time_limit: Option<std::time::Duration>,
}

impl ExternalArgs {
    /// Makes the limit the one of every external run of this process.
    pub fn apply(&self) {
        bilayer::codes::process::set_time_limit(self.time_limit);
    }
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

/// The runs of the commands that run one plan per point (sweep; converge, whose points are
/// the rungs of its ladder).
#[derive(Debug, Clone, clap::Args)]
pub struct PlanRunsArgs {
    /// Independent runs (chunks) per point, 1 to 10000.
    #[arg(long, default_value_t = 2, value_parser = runs_parser())]
    pub runs: u64,
    /// Add runs to the stored sweep or study in --out: with a --runs above its own, every
    /// point keeps the runs it has and gets a plan of the new ones (seed streams R..N), merged
    /// after them into the result N runs give, bit for bit. Everything else must be the
    /// stored one's.
    #[arg(long)]
    pub extend: bool,
    /// Recorded (sample) duration of each run in simulated seconds (default: the scene's).
    #[arg(long, value_parser = seconds)]
    pub duration: Option<f64>,
    /// Which code simulates the points.
    #[arg(long, value_enum, default_value_t = bilayer::codes::Code::Native)]
    pub code: bilayer::codes::Code,
}

impl PlanRunsArgs {
    /// Opens the sweep of `base` along `axes` in `out` (created, resumed or extended) and runs
    /// its plans where `executor` says, with a bar over the chunks; its points' rows.
    pub fn run_sweep(
        &self,
        (base, axes, combine): (
            bilayer::scene::Scene,
            Vec<bilayer::sweep::Axis>,
            bilayer::sweep::Combine,
        ),
        out: std::path::PathBuf,
        executor: &ExecutorArgs,
    ) -> anyhow::Result<(bilayer::sweep::Sweep, Vec<bilayer::sweep::table::Row>)> {
        let request = bilayer::sweep::SweepRequest {
            base,
            axes,
            combine,
            runs: self.runs,
            duration: self.duration,
            code: self.code,
            out,
            extend: self.extend,
            command: std::env::args().collect::<Vec<_>>().join(" "),
        };
        let progress = bars::ChunkBar::default();
        let sweep = bilayer::sweep::Sweep::open(&request, &progress)?;
        let rows = sweep.run(&executor.execution()?, &progress)?;
        Ok((sweep, rows))
    }
}

/// Where the chunks of the commands that run plans (sweep, converge) run.
#[derive(Debug, Clone, clap::Args)]
pub struct ExecutorArgs {
    /// Where the chunks run.
    #[arg(long, value_enum, default_value_t = bilayer::jobs::execute::Executor::Local)]
    pub executor: bilayer::jobs::execute::Executor,
    /// Chunks at once (local: default all cores; Slurm: the array's %N, default 64).
    #[arg(long, value_parser = clap::builder::RangedU64ValueParser::<usize>::new().range(1..=4096))]
    pub jobs: Option<usize>,
    #[command(flatten)]
    pub slurm: SlurmArgs,
    #[command(flatten)]
    pub external: ExternalArgs,
}

impl ExecutorArgs {
    /// How the chunks run ([`execution`]).
    pub fn execution(&self) -> anyhow::Result<bilayer::jobs::execute::Execution> {
        execution(self.executor, self.jobs, &self.slurm, &self.external)
    }
}

/// How chunks run: `executor`, `jobs` at a time, with sbatch's options and each external
/// run's time limit, by this bilayer binary.
pub fn execution(
    executor: bilayer::jobs::execute::Executor,
    jobs: Option<usize>,
    slurm: &SlurmArgs,
    external: &ExternalArgs,
) -> anyhow::Result<bilayer::jobs::execute::Execution> {
    let mut execution = bilayer::jobs::execute::Execution::new(executor, jobs)?;
    execution.slurm = bilayer::jobs::execute::SlurmSettings {
        partition: slurm.partition.clone(),
        time: slurm.time.clone(),
        mem: slurm.mem.clone(),
        account: slurm.account.clone(),
    };
    execution.time_limit = external.time_limit;
    Ok(execution)
}

fn positive_seconds(text: &str) -> Result<std::time::Duration, String> {
    match text.parse::<f64>() {
        Ok(s) if s > 0.0 && s.is_finite() => {
            std::time::Duration::try_from_secs_f64(s).map_err(|e| format!("{text} s: {e}"))
        }
        _ => Err(format!("`{text}` is not a positive number of seconds")),
    }
}

/// Runs the parsed command line.
pub fn main() -> anyhow::Result<()> {
    match Cli::parse().command {
        Command::Run(args) => run::run(args),
        Command::Report(args) => report::run(args),
        Command::Jobs { action } => jobs::run(action),
        Command::Scene { action } => scene::run(action),
        Command::Liggghts { action } => action.run(bilayer::codes::Code::Liggghts),
        Command::Yade { action } => action.run(bilayer::codes::Code::Yade),
        Command::Validate(args) => validate::run(args),
        Command::Reference { action } => reference::run(action),
        Command::Bench {
            scene,
            codes,
            seconds,
            repeats,
            variants,
            scaling,
            scaling_layout,
            throughput_runs,
            out,
            external,
            flags,
            threads,
        } => bench::run(bench::BenchArgs {
            scenes: &scene,
            codes: &codes,
            seconds,
            repeats,
            variants,
            scaling: &scaling,
            scaling_layout,
            throughput_runs,
            out: out.as_deref(),
            external,
            flags,
            threads,
        }),
        Command::Tradeoff(args) => tradeoff::run(args),
        Command::Sweep(args) => sweep::run(args),
        Command::Converge(args) => converge::run(args),
    }
}
