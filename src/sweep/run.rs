//! A sweep directory created, resumed or extended ([`Sweep::open`]), then run point by
//! point: each point's plans executed, merged into `points/pNN/result`, and the table and
//! figures rewritten after every point ([`Sweep::run`]).

use super::manifest::{Manifest, PointRecord, FORMAT};
use super::{figure, table, Axis, Combine, Point};
use crate::codes::Code;
use crate::jobs::execute::{all_done, execute, Execution, Progress};
use crate::jobs::Plan;
use crate::scene::Scene;
use std::path::{Path, PathBuf};

/// What a sweep is, as a command line gives it.
#[derive(Debug, Clone)]
pub struct SweepRequest {
    /// The base of every point.
    pub base: Scene,
    /// The swept parameters.
    pub axes: Vec<Axis>,
    /// How they combine.
    pub combine: Combine,
    /// Independent runs per point.
    pub runs: u64,
    /// Recorded duration of each run (s; default: the scene's).
    pub duration: Option<f64>,
    /// The code that simulates the points.
    pub code: Code,
    /// The sweep directory.
    pub out: PathBuf,
    /// Add runs to a stored sweep of fewer.
    pub extend: bool,
    /// The command line, recorded in sweep.json.
    pub command: String,
}

/// An opened sweep directory: its manifest written, its points and their plans (one per
/// stage of runs) ready to run.
pub struct Sweep {
    out: PathBuf,
    base_name: String,
    axes: Vec<Axis>,
    code: Code,
    points: Vec<Point>,
    dirs: Vec<String>,
    stages: Vec<std::ops::Range<u64>>,
    plans: Vec<Vec<Plan>>,
}

impl Sweep {
    /// Creates the sweep of `request` in its directory, or resumes (or with `extend`,
    /// extends) the same sweep stored there; every point is built and validated before
    /// anything is written. Tells `progress` which.
    pub fn open(request: &SweepRequest, progress: &dyn Progress) -> anyhow::Result<Sweep> {
        let points = super::expand(
            &request.base,
            &request.axes,
            request.combine,
            request.duration,
        )?;
        let out = &request.out;
        let dirs: Vec<String> = points.iter().map(|p| p.dir_name(points.len())).collect();
        let manifest = continued_manifest(manifest_of(request, &points, &dirs), request, progress)?;
        crate::output::write_json(&out.join("sweep.json"), &manifest)?;
        let stages = manifest.stages();
        let plans = points
            .iter()
            .zip(&dirs)
            .map(|(p, dir)| {
                stages
                    .iter()
                    .map(|runs| point_plan(out, dir, p, request.code, runs.clone()))
                    .collect::<anyhow::Result<Vec<Plan>>>()
            })
            .collect::<anyhow::Result<Vec<Vec<Plan>>>>()?;
        let time = &points[0].scene.time;
        progress.note(&format!(
            "{}: {} point(s) x {} run(s) of {} + {} + {} s ({}), code {}",
            out.display(),
            points.len(),
            request.runs,
            time.settle,
            time.transient,
            time.sample,
            match request.combine {
                Combine::Grid => "grid",
                Combine::Zip => "zip",
            },
            request.code.name()
        ));
        Ok(Sweep {
            out: out.clone(),
            base_name: request.base.name.clone(),
            axes: request.axes.clone(),
            code: request.code,
            points,
            dirs,
            stages,
            plans,
        })
    }

    /// The sweep directory.
    pub fn out(&self) -> &Path {
        &self.out
    }

    /// The points, in order.
    pub fn points(&self) -> &[Point] {
        &self.points
    }

    /// Runs every point's plans with `execution`, merges each complete point into
    /// `points/pNN/result` and rewrites sweep.csv and the figures after each; returns the
    /// rows of every point, or fails naming the points that are not complete.
    pub fn run(
        &self,
        execution: &Execution,
        progress: &dyn Progress,
    ) -> anyhow::Result<Vec<table::Row>> {
        // The paper's full-cell values of a preset; other scenes' figures mark none.
        let paper = &figure::paper_values(&self.base_name);
        let mut rows = Vec::new();
        let mut failed = Vec::new();
        for ((point, dir), stage_plans) in self.points.iter().zip(&self.dirs).zip(&self.plans) {
            let label: Vec<String> = point.overrides.iter().map(|o| o.text.clone()).collect();
            progress.note(&format!("{dir}: {}", label.join(" ")));
            if let Some(e) = self.run_stages(dir, stage_plans, execution, progress)? {
                progress.note(&format!("{dir}: {e:#}"));
                failed.push(dir.clone());
                continue;
            }
            let target = self.out.join("points").join(dir).join("result");
            let (ensemble, _) = super::merge::merge_stages_into(stage_plans, self.code, &target)?;
            rows.push(table::row(point, dir, &ensemble));
            // The table and figures after every point, so an interrupted sweep shows what it
            // has.
            write_table_and_figures(&self.out, &self.axes, &rows, paper)?;
        }
        anyhow::ensure!(
            failed.is_empty(),
            "{} of {} points are not complete ({}): run the same command again to retry them",
            failed.len(),
            self.points.len(),
            failed.join(", ")
        );
        progress.note(&format!(
            "wrote sweep.csv, {} figure(s) and points/*/result in {}",
            self.axes.len(),
            self.out.display()
        ));
        Ok(rows)
    }

    /// Runs one point's stages in order; returns why the point is not complete (at the first
    /// stage that is not), or None. An error of the executor itself stops the sweep.
    fn run_stages(
        &self,
        dir: &str,
        stage_plans: &[Plan],
        execution: &Execution,
        progress: &dyn Progress,
    ) -> anyhow::Result<Option<anyhow::Error>> {
        for (plan, runs) in stage_plans.iter().zip(&self.stages) {
            if self.stages.len() > 1 {
                progress.note(&format!("{dir}: runs {} to {}", runs.start, runs.end - 1));
            }
            execute(plan, execution, progress)?;
            if let Err(e) = all_done(plan) {
                return Ok(Some(e));
            }
        }
        Ok(None)
    }
}

/// The manifest the request computes (before it is compared with a stored one).
fn manifest_of(request: &SweepRequest, points: &[Point], dirs: &[String]) -> Manifest {
    Manifest {
        format: FORMAT,
        base_scene: request.base.to_toml_string(),
        base_scene_sha256: request.base.hash_hex(),
        axes: request.axes.clone(),
        combine: request.combine,
        code: request.code.name().to_string(),
        runs: request.runs,
        sample_s: points[0].scene.time.sample,
        points: points
            .iter()
            .zip(dirs)
            .map(|(p, dir)| PointRecord {
                dir: dir.clone(),
                values: p.values.clone(),
                overrides: p.overrides.iter().map(|o| o.text.clone()).collect(),
                scene_sha256: p.scene.hash_hex(),
            })
            .collect(),
        command: request.command.clone(),
        extended_from: Vec::new(),
    }
}

/// `manifest` as it continues the sweep stored in the request's directory, if any (resumed
/// or extended), or as a new sweep (the directory made).
fn continued_manifest(
    manifest: Manifest,
    request: &SweepRequest,
    progress: &dyn Progress,
) -> anyhow::Result<Manifest> {
    let out = &request.out;
    let manifest_path = out.join("sweep.json");
    if !manifest_path.exists() {
        anyhow::ensure!(
            !request.extend,
            "--extend: {} holds no sweep to extend (no sweep.json); drop --extend to start one",
            out.display()
        );
        crate::files::ensure_dir(out).map_err(|e| anyhow::anyhow!("{}: {e}", out.display()))?;
        return Ok(manifest);
    }
    let stored = Manifest::load(&manifest_path)?;
    let manifest = manifest.continuing(&stored, request.extend, out)?;
    if manifest.runs > stored.runs {
        progress.note(&format!(
            "{}: extending the sweep from {} to {} run(s) a point",
            out.display(),
            stored.runs,
            manifest.runs
        ));
    } else {
        progress.note(&format!("{}: resuming the sweep", out.display()));
    }
    Ok(manifest)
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
    crate::files::ensure_dir_within(out, &plan_dir)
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

/// sweep.csv and one figure per axis, rewritten from `rows`.
fn write_table_and_figures(
    out: &Path,
    axes: &[Axis],
    rows: &[table::Row],
    paper: &[crate::paper::PaperValue],
) -> anyhow::Result<()> {
    table::write(out, axes, rows)?;
    for k in 0..axes.len() {
        let svg = figure::svg(axes, k, rows, paper);
        crate::output::write_text(&out.join(figure::file_name(&axes[k].path)), &svg)?;
    }
    Ok(())
}
