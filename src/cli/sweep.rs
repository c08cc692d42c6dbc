//! `bilayer sweep`: one scene, parameters overridden along `--set PATH=V1,V2,...` axes; one
//! job plan per point, run locally or on Slurm, resumed, merged per point, tabulated in
//! sweep.csv and drawn against each parameter ([`bilayer::sweep`]).

use super::jobs::{all_done, execute, merge_stages_into, Executor, SlurmArgs};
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

/// The largest `sweep.json` read (bytes): a generous fixed cap, as its command line and
/// overrides have no better bound here; at most [`sweep::MAX_POINTS`] points of a few hundred
/// bytes each and a command line (ARG_MAX, 2 MiB) make a few MiB.
const MAX_MANIFEST_BYTES: u64 = 64 << 20;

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
    /// The sweep's run counts before each `--extend`, ascending: the points' runs are staged
    /// 0..e1, e1..e2, ..., ..runs, one plan per stage. Empty for a sweep never extended.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    extended_from: Vec<u64>,
}

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
struct PointRecord {
    dir: String,
    values: Vec<String>,
    overrides: Vec<String>,
    scene_sha256: String,
}

impl Manifest {
    /// The manifest without what a resumed or extended sweep may change: how it was started,
    /// its run count and its extensions.
    fn identity(&self) -> Manifest {
        Manifest {
            command: String::new(),
            runs: 0,
            extended_from: Vec::new(),
            ..self.clone()
        }
    }

    /// The runs of each stage: 0..e1, e1..e2, ..., ..runs.
    fn stages(&self) -> Vec<std::ops::Range<u64>> {
        let mut bounds = vec![0];
        bounds.extend(&self.extended_from);
        bounds.push(self.runs);
        bounds.windows(2).map(|w| w[0]..w[1]).collect()
    }

    /// This manifest (made from the command line) as it continues `stored`: the same sweep
    /// resumed, or, with `extend`, grown to more runs; else why not.
    fn continuing(
        mut self,
        stored: &Manifest,
        extend: bool,
        out: &Path,
    ) -> anyhow::Result<Manifest> {
        anyhow::ensure!(
            stored.identity() == self.identity(),
            "{} holds a different sweep (started as `{}`): give the same scene, --seed, --set, \
             --grid/--zip, --duration and --code to resume or extend it, or choose another --out",
            out.display(),
            stored.command
        );
        if self.runs == stored.runs {
            self.extended_from = stored.extended_from.clone();
            return Ok(self);
        }
        anyhow::ensure!(
            extend && self.runs > stored.runs,
            "{} holds {} run(s) a point, not {}: give --runs {} to resume it{}",
            out.display(),
            stored.runs,
            self.runs,
            stored.runs,
            if self.runs > stored.runs {
                ", or add --extend to add the runs"
            } else {
                " (a sweep is extended, never shrunk)"
            }
        );
        self.extended_from = stored.extended_from.clone();
        self.extended_from.push(stored.runs);
        Ok(self)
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
        extended_from: Vec::new(),
    };
    let manifest_path = out.join("sweep.json");
    let manifest = if manifest_path.exists() {
        let text =
            bilayer::files::read_text_bounded(&manifest_path, MAX_MANIFEST_BYTES, "a sweep.json")
                .map_err(|e| anyhow::anyhow!("{}: {e}", manifest_path.display()))?;
        let stored: Manifest = serde_json::from_str(&text).map_err(|e| {
            anyhow::anyhow!(
                "{}: not a sweep manifest of this bilayer ({e}); choose another --out",
                manifest_path.display()
            )
        })?;
        let manifest = manifest.continuing(&stored, args.extend, &out)?;
        if manifest.runs > stored.runs {
            note!(
                "{}: extending the sweep from {} to {} run(s) a point",
                out.display(),
                stored.runs,
                manifest.runs
            );
        } else {
            note!("{}: resuming the sweep", out.display());
        }
        manifest
    } else {
        anyhow::ensure!(
            !args.extend,
            "--extend: {} holds no sweep to extend (no sweep.json); drop --extend to start one",
            out.display()
        );
        bilayer::files::ensure_dir(&out).map_err(|e| anyhow::anyhow!("{}: {e}", out.display()))?;
        manifest
    };
    bilayer::output::write_json(&manifest_path, &manifest)?;
    let stages = manifest.stages();
    let plans = points
        .iter()
        .zip(&dirs)
        .map(|(p, dir)| {
            stages
                .iter()
                .map(|runs| point_plan(&out, dir, p, args.code, runs.clone()))
                .collect::<anyhow::Result<Vec<Plan>>>()
        })
        .collect::<anyhow::Result<Vec<Vec<Plan>>>>()?;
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
    for ((point, dir), stage_plans) in points.iter().zip(&dirs).zip(&plans) {
        let label: Vec<String> = point.overrides.iter().map(|o| o.text.clone()).collect();
        note!("{dir}: {}", label.join(" "));
        let mut incomplete = None;
        for (plan, runs) in stage_plans.iter().zip(&stages) {
            if stages.len() > 1 {
                note!("{dir}: runs {} to {}", runs.start, runs.end - 1);
            }
            execute(
                plan,
                args.executor,
                args.jobs,
                &args.slurm,
                false,
                &args.external,
            )?;
            if let Err(e) = all_done(plan) {
                incomplete = Some(e);
                break;
            }
        }
        if let Some(e) = incomplete {
            note!("{dir}: {e:#}");
            failed.push(dir.clone());
            continue;
        }
        let target = out.join("points").join(dir).join("result");
        let (ensemble, _) = merge_stages_into(stage_plans, args.code, &target)?;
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

/// The plan of one point's runs `runs` (a stage of the sweep, [`Manifest::stages`]): created,
/// or opened and checked against the point's scene. The first stage's plan is `plan`, an
/// extension's `plan-runs-A-B`.
fn point_plan(
    out: &Path,
    dir: &str,
    point: &Point,
    code: Code,
    runs: std::ops::Range<u64>,
) -> anyhow::Result<Plan> {
    let name = if runs.start == 0 {
        "plan".to_string()
    } else {
        format!("plan-runs-{}-{}", runs.start, runs.end)
    };
    let plan_dir = out.join("points").join(dir).join(name);
    // `points/`, a point's directory or its plan linked elsewhere would put runs outside.
    bilayer::files::ensure_dir_within(out, &plan_dir)
        .map_err(|e| anyhow::anyhow!("{}: {e}", plan_dir.display()))?;
    if !plan_dir.join("plan.json").exists() {
        return Ok(Plan::create_runs(&plan_dir, &point.scene, &[code], runs)?);
    }
    let plan = Plan::open(&plan_dir)?;
    let stored: Vec<u64> = plan.chunks().iter().map(|c| c.run).collect();
    anyhow::ensure!(
        plan.scene().hash_hex() == point.scene.hash_hex()
            && plan.codes() == [code]
            && stored == runs.clone().collect::<Vec<u64>>(),
        "{}: the stored plan is not this point's runs {}..{} ({} chunk(s) of scene {}); \
         remove it or choose another --out",
        plan_dir.display(),
        runs.start,
        runs.end,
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
        bilayer::output::write_text(&out.join(figure::file_name(&axes[k].path)), &svg)?;
    }
    Ok(())
}
