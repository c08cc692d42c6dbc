//! `bilayer sweep`: one scene, parameters overridden along `--set PATH=V1,V2,...` axes; one
//! job plan per point, run locally or on Slurm, resumed, merged per point, tabulated in
//! sweep.csv and drawn against each parameter ([`bilayer::sweep`]).

use super::bars::ChunkBar;
use bilayer::ensemble::Code;
use bilayer::scene::Scene;
use bilayer::sweep::{table, Axis, Combine, Sweep, SweepRequest};
use serde::Serialize;
use std::path::{Path, PathBuf};

/// Options of `bilayer sweep`.
#[derive(Debug, clap::Args)]
pub struct SweepArgs {
    /// Preset name (s46, s52, ph, fz) or scene file: the base of every point.
    scene: String,
    /// A swept parameter: a TOML path and its values, e.g.
    /// `--set contact.lower_lower.friction=0,0.1,0.3` (repeatable; a single value fixes it).
    #[arg(long = "set", value_name = "PATH=V1,V2,...", required = true)]
    set: Vec<Axis>,
    /// Every combination of the --set values (the default).
    #[arg(long, conflicts_with = "zip")]
    grid: bool,
    /// The k-th values of every --set together (equal lengths).
    #[arg(long)]
    zip: bool,
    /// Independent runs (chunks) per point, 1 to 10000.
    #[arg(long, default_value_t = 2, value_parser = super::runs_parser())]
    runs: u64,
    /// Add runs to the stored sweep in --out: with a --runs above its own, every point keeps
    /// the runs it has and gets a plan of the new ones (seed streams R..N), merged after them
    /// into the result a sweep of N runs gives, bit for bit. Everything else must be the
    /// stored sweep's.
    #[arg(long)]
    extend: bool,
    /// Recorded (sample) duration of each run in simulated seconds (default: the scene's).
    #[arg(long, value_parser = super::seconds)]
    duration: Option<f64>,
    /// Which code simulates the points.
    #[arg(long, value_enum, default_value_t = Code::Native)]
    code: Code,
    /// The sweep directory (default: out/sweep-<scene>); running the same command again
    /// resumes it.
    #[arg(long)]
    out: Option<PathBuf>,
    #[command(flatten)]
    executor: super::ExecutorArgs,
    #[command(flatten)]
    flags: super::RunFlags,
}

/// `bilayer sweep --json`: where the sweep is and every point's row of sweep.csv.
#[derive(Serialize)]
struct SweepJson<'a> {
    /// The sweep directory.
    out: String,
    scene: &'a str,
    code: &'static str,
    /// The swept TOML paths: each point's `values` are in this order.
    axes: Vec<&'a str>,
    points: &'a [table::Row],
}

pub fn run(args: SweepArgs) -> anyhow::Result<()> {
    args.executor.external.apply();
    args.flags.apply();
    let mut base = Scene::load(&args.scene)?;
    args.flags.apply_to(&mut base);
    let out = match &args.out {
        Some(out) => out.clone(),
        None => bilayer::output::join_name(Path::new("out"), &format!("sweep-{}", base.name))?,
    };
    let request = SweepRequest {
        base,
        axes: args.set.clone(),
        combine: if args.zip {
            Combine::Zip
        } else {
            Combine::Grid
        },
        runs: args.runs,
        duration: args.duration,
        code: args.code,
        out,
        extend: args.extend,
        command: std::env::args().collect::<Vec<_>>().join(" "),
    };
    let progress = ChunkBar::default();
    let sweep = Sweep::open(&request, &progress)?;
    let execution = args.executor.execution()?;
    let rows = sweep.run(&execution, &progress)?;
    args.flags.print_json(&SweepJson {
        out: sweep.out().display().to_string(),
        scene: &request.base.name,
        code: args.code.name(),
        axes: args.set.iter().map(|a| a.path.as_str()).collect(),
        points: &rows,
    })?;
    Ok(())
}
