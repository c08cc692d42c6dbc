//! `bilayer sweep`: one scene, parameters overridden along `--set PATH=V1,V2,...` axes; one
//! job plan per point, run locally or on Slurm, resumed, merged per point, tabulated in
//! sweep.csv and drawn against each parameter ([`bilayer::sweep`]).

use super::jobs::{all_done, execute, merge_into, Executor, SlurmArgs};
use super::note;
use bilayer::ensemble::Code;
use bilayer::jobs::Plan;
use bilayer::scene::Scene;
use bilayer::sweep::{self, figure, table, Axis, Combine, Point};
use serde::{Deserialize, Serialize};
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
    /// Where the chunks run.
    #[arg(long, value_enum, default_value_t = Executor::Local)]
    executor: Executor,
    /// Chunks at once (local: default all cores; Slurm: the array's %N, default 64).
    #[arg(long, value_parser = clap::builder::RangedU64ValueParser::<usize>::new().range(1..=4096))]
    jobs: Option<usize>,
    #[command(flatten)]
    slurm: SlurmArgs,
    #[command(flatten)]
    external: super::ExternalArgs,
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

/// Version of `sweep.json`.
const FORMAT: u32 = 1;

/// `sweep.json`: what the sweep is. A second run of the same sweep must compute the same
/// manifest; `command` (how it was last started) is not compared.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
struct Manifest {
    format: u32,
    base_scene: String,
    base_scene_sha256: String,
    axes: Vec<Axis>,
    combine: Combine,
    code: String,
    runs: u64,
    sample_s: f64,
    points: Vec<PointRecord>,
    #[serde(default)]
    command: String,
}

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
struct PointRecord {
    dir: String,
    values: Vec<String>,
    overrides: Vec<String>,
    scene_sha256: String,
}

impl Manifest {
    fn same_sweep(&self, other: &Manifest) -> bool {
        Manifest {
            command: String::new(),
            ..self.clone()
        } == Manifest {
            command: String::new(),
            ..other.clone()
        }
    }
}

pub fn run(args: SweepArgs) -> anyhow::Result<()> {
    args.external.apply();
    args.flags.apply();
    let mut base = Scene::load(&args.scene)?;
    args.flags.apply_to(&mut base);
    let combine = if args.zip {
        Combine::Zip
    } else {
        Combine::Grid
    };
    // Every point is built and validated here, before anything is written or run.
    let points = sweep::expand(&base, &args.set, combine, args.duration)?;
    let out = match &args.out {
        Some(out) => out.clone(),
        None => bilayer::output::join_name(Path::new("out"), &format!("sweep-{}", base.name))?,
    };
    let dirs: Vec<String> = points.iter().map(|p| p.dir_name(points.len())).collect();
    let manifest = Manifest {
        format: FORMAT,
        base_scene: base.to_toml_string(),
        base_scene_sha256: base.hash_hex(),
        axes: args.set.clone(),
        combine,
        code: args.code.name().to_string(),
        runs: args.runs,
        sample_s: points[0].scene.time.sample,
        points: points
            .iter()
            .zip(&dirs)
            .map(|(p, dir)| PointRecord {
                dir: dir.clone(),
                values: p.values.clone(),
                overrides: p.overrides.iter().map(|o| o.text.clone()).collect(),
                scene_sha256: p.scene.hash_hex(),
            })
            .collect(),
        command: std::env::args().collect::<Vec<_>>().join(" "),
    };
    let manifest_path = out.join("sweep.json");
    if manifest_path.exists() {
        let text = std::fs::read_to_string(&manifest_path)?;
        let stored: Manifest = serde_json::from_str(&text).map_err(|e| {
            anyhow::anyhow!(
                "{}: not a sweep manifest of this bilayer ({e}); choose another --out",
                manifest_path.display()
            )
        })?;
        anyhow::ensure!(
            stored.same_sweep(&manifest),
            "{} holds a different sweep (started as `{}`): give the same scene, --seed, --set, \
             --grid/--zip, --runs, --duration and --code to resume it, or choose another --out",
            out.display(),
            stored.command
        );
        note!("{}: resuming the sweep", out.display());
    } else {
        std::fs::create_dir_all(&out)?;
    }
    bilayer::output::write_json(&manifest_path, &manifest)?;
    let plans = points
        .iter()
        .zip(&dirs)
        .map(|(p, dir)| point_plan(&out, dir, p, args.code, args.runs))
        .collect::<anyhow::Result<Vec<Plan>>>()?;
    note!(
        "{}: {} point(s) x {} run(s) of {} + {} + {} s ({}), code {}",
        out.display(),
        points.len(),
        args.runs,
        points[0].scene.time.settle,
        points[0].scene.time.transient,
        points[0].scene.time.sample,
        match combine {
            Combine::Grid => "grid",
            Combine::Zip => "zip",
        },
        args.code.name()
    );
    // The paper's full-cell values of a preset; other scenes' figures mark none.
    let paper = &figure::paper_values(&base.name);
    let mut rows = Vec::new();
    let mut failed = Vec::new();
    for ((point, dir), plan) in points.iter().zip(&dirs).zip(&plans) {
        let label: Vec<String> = point.overrides.iter().map(|o| o.text.clone()).collect();
        note!("{dir}: {}", label.join(" "));
        execute(
            plan,
            args.executor,
            args.jobs,
            &args.slurm,
            false,
            &args.external,
        )?;
        if let Err(e) = all_done(plan) {
            note!("{dir}: {e:#}");
            failed.push(dir.clone());
            continue;
        }
        let target = out.join("points").join(dir).join("result");
        let (ensemble, _) = merge_into(plan, args.code, &target)?;
        rows.push(table::row(point, dir, &ensemble));
        // The table and figures after every point, so an interrupted sweep shows what it has.
        write_table_and_figures(&out, &args.set, &rows, paper)?;
    }
    anyhow::ensure!(
        failed.is_empty(),
        "{} of {} points are not complete ({}): run the same command again to retry them",
        failed.len(),
        points.len(),
        failed.join(", ")
    );
    note!(
        "wrote sweep.csv, {} figure(s) and points/*/result in {}",
        args.set.len(),
        out.display()
    );
    args.flags.print_json(&SweepJson {
        out: out.display().to_string(),
        scene: &base.name,
        code: args.code.name(),
        axes: args.set.iter().map(|a| a.path.as_str()).collect(),
        points: &rows,
    })?;
    Ok(())
}

/// The plan of one point: created, or opened and checked against the point's scene.
fn point_plan(out: &Path, dir: &str, point: &Point, code: Code, runs: u64) -> anyhow::Result<Plan> {
    let plan_dir = out.join("points").join(dir).join("plan");
    if !plan_dir.join("plan.json").exists() {
        return Ok(Plan::create(&plan_dir, &point.scene, &[code], runs)?);
    }
    let plan = Plan::open(&plan_dir)?;
    anyhow::ensure!(
        plan.scene().hash_hex() == point.scene.hash_hex()
            && plan.codes() == [code]
            && plan.chunks().len() as u64 == runs,
        "{}: the stored plan is not this point's ({} chunk(s) of scene {}); remove it or \
         choose another --out",
        plan_dir.display(),
        plan.chunks().len(),
        plan.scene().hash_hex()
    );
    Ok(plan)
}

fn write_table_and_figures(
    out: &Path,
    axes: &[Axis],
    rows: &[table::Row],
    paper: &[bilayer::paper::PaperValue],
) -> anyhow::Result<()> {
    table::write(out, axes, rows)?;
    for k in 0..axes.len() {
        let svg = figure::svg(axes, k, rows, paper);
        bilayer::output::write_atomic(&out.join(figure::file_name(&axes[k].path)), svg.as_bytes())?;
    }
    Ok(())
}
