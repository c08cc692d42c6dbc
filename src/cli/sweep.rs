//! `bilayer sweep`: one scene, parameters overridden along `--set PATH=V1,V2,...` axes; one
//! job plan per point, run locally or on Slurm, resumed, merged per point, tabulated in
//! sweep.csv and drawn against each parameter ([`bilayer::sweep`]).

use bilayer::sweep::{table, Axis, Combine};
use bilayer::valid::ValidScene;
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
    #[command(flatten)]
    plans: super::PlanRunsArgs,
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
    let mut base = ValidScene::load(&args.scene)?.into_scene();
    args.flags.apply_to(&mut base);
    let out = match &args.out {
        Some(out) => out.clone(),
        None => bilayer::output::join_name(Path::new("out"), &format!("sweep-{}", base.name))?,
    };
    let combine = if args.zip {
        Combine::Zip
    } else {
        Combine::Grid
    };
    let name = base.name.clone();
    let (sweep, rows) =
        args.plans
            .run_sweep((base, args.set.clone(), combine), out, &args.executor)?;
    args.flags.print_json(&SweepJson {
        out: sweep.out().display().to_string(),
        scene: &name,
        code: args.plans.code.name(),
        axes: args.set.iter().map(|a| a.path.as_str()).collect(),
        points: &rows,
    })?;
    Ok(())
}
