//! The command line: parse arguments, call the library, show progress, write files.

mod bench;
mod emit;
mod reference;
mod report;
mod run;
mod scene;
mod tradeoff;
mod validate;

pub use validate::{CouldNotJudge, NOT_JUDGED_EXIT};

use clap::{Parser, Subcommand};
use std::path::PathBuf;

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
        /// Preset name or scene file.
        #[arg(default_value = "s46")]
        scene: String,
        /// Codes to time, comma-separated: native, liggghts, yade.
        #[arg(long, default_value = "native", value_delimiter = ',')]
        codes: Vec<String>,
        /// Simulated seconds per timing run.
        #[arg(long, default_value_t = 2.0)]
        seconds: f64,
        /// Timing runs per case (the median is reported).
        #[arg(long, default_value_t = 3)]
        repeats: usize,
        /// Also time the scene with each specialisation switched off.
        #[arg(long)]
        variants: bool,
        /// Native runs of an ensemble timed for the throughput line (0: skip).
        #[arg(long, default_value_t = 2)]
        throughput_runs: u64,
        /// Directory for bench.csv and bench.json.
        #[arg(long)]
        out: Option<PathBuf>,
    },
    /// Sweep time step, collision time and scheme; measure error and cost; write
    /// tradeoff.csv and tradeoff.svg (error against cost, Pareto front marked).
    Tradeoff(tradeoff::TradeoffArgs),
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

/// Runs the parsed command line.
pub fn main() -> anyhow::Result<()> {
    match Cli::parse().command {
        Command::Run(args) => run::run(args),
        Command::Report(args) => report::run(args),
        Command::Scene { action } => scene::run(action),
        Command::Liggghts {
            action: EmitAction::Emit { scene, out, run },
        } => emit::liggghts_deck(&scene, run, &out),
        Command::Yade {
            action: EmitAction::Emit { scene, out, run },
        } => emit::yade_script(&scene, run, &out),
        Command::Validate(args) => validate::run(args),
        Command::Reference { action } => reference::run(action),
        Command::Bench {
            scene,
            codes,
            seconds,
            repeats,
            variants,
            throughput_runs,
            out,
        } => bench::run(bench::BenchArgs {
            scene: &scene,
            codes: &codes,
            seconds,
            repeats,
            variants,
            throughput_runs,
            out: out.as_deref(),
        }),
        Command::Tradeoff(args) => tradeoff::run(args),
    }
}
