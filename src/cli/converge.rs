//! `bilayer converge`: the dt study of a scene, a ladder of `time.steps_per_collision` run as
//! a sweep (the study directory is a sweep directory: resumed by the same command, grown with
//! `--extend`), or existing results given with `--points`; each full-cell observable fitted
//! against dt and judged at the scene's own dt ([`bilayer::converge`]).

use super::{note, out};
use bilayer::converge::{self, points, study, LadderPoint, Study, Tolerance};
use bilayer::sweep::{Axis, Combine};
use bilayer::valid::ValidScene;
use std::path::{Path, PathBuf};

/// Options of `bilayer converge`.
#[derive(Debug, clap::Args)]
pub struct ConvergeArgs {
    /// Preset name (s46, s52, ph, fz) or scene file whose dt is studied (not with --points).
    #[arg(required_unless_present = "points")]
    scene: Option<String>,
    /// The ladder of steps per collision t_c / dt, comma-separated (default: the scene's own
    /// n times 1, 2, 4 and 8); the scene's own n is always one of them.
    #[arg(long, value_delimiter = ',', value_parser = positive_number)]
    ladder: Vec<f64>,
    /// Analyse existing results instead of running: result directories of `bilayer run`,
    /// sweep points' `result` or stored references (stats.csv and provenance.json or
    /// run.json), whose scenes differ only in time.steps_per_collision (and time.sample).
    /// The scene's own dt is then the coarsest point's.
    #[arg(long, num_args = 1.., conflicts_with_all = ["scene", "ladder", "extend", "set"])]
    points: Vec<PathBuf>,
    /// A fixed override of every rung, `PATH=V` as the sweep takes it (repeatable; one
    /// value each).
    #[arg(long = "set", value_name = "PATH=V")]
    set: Vec<Axis>,
    /// Tolerance of the verdicts: a number (relative for <v^2>, absolute for F) or Ksigma,
    /// K standard errors of the scene-dt point (default: 0.5sigma, half its standard error).
    #[arg(long, default_value = "0.5sigma")]
    tolerance: Tolerance,
    #[command(flatten)]
    plans: super::PlanRunsArgs,
    /// The study directory (default: out/converge-<scene>; with --points, nothing is written
    /// without it); running the same command again resumes it.
    #[arg(long)]
    out: Option<PathBuf>,
    #[command(flatten)]
    executor: super::ExecutorArgs,
    #[command(flatten)]
    flags: super::RunFlags,
}

fn positive_number(text: &str) -> Result<f64, String> {
    match text.parse::<f64>() {
        Ok(x) if x.is_finite() && x > 0.0 => Ok(x),
        _ => Err(format!("`{text}` is not a number > 0")),
    }
}

pub fn run(args: ConvergeArgs) -> anyhow::Result<()> {
    args.executor.external.apply();
    args.flags.apply();
    let (study, out) = match &args.scene {
        None => {
            let points = points::load_all(&args.points)?;
            let coarsest = points
                .iter()
                .map(LadderPoint::steps_per_collision)
                .fold(f64::INFINITY, f64::min);
            (
                Study::of(points, coarsest, args.tolerance)?,
                args.out.clone(),
            )
        }
        Some(scene) => {
            let (study, out) = run_ladder(&args, scene)?;
            (study, Some(out))
        }
    };
    if let Some(out) = &out {
        study::write(out, &study)?;
        note!(
            "wrote converge.json, converge.csv and converge.svg in {}",
            out.display()
        );
    }
    if !args.flags.print_json(&study)? {
        out!("{}", study::text_table(&study))?;
    }
    Ok(())
}

/// The ladder of `args` over `base`'s own n (which it always holds), ascending.
fn ladder(args: &ConvergeArgs, own: f64) -> Vec<f64> {
    let mut ladder = match args.ladder.is_empty() {
        true => [1.0, 2.0, 4.0, 8.0].map(|k| k * own).to_vec(),
        false => args.ladder.clone(),
    };
    if !ladder.contains(&own) {
        note!(
            "adding the scene's own {} = {own} to the ladder",
            converge::LADDER_PATH
        );
        ladder.push(own);
    }
    ladder.sort_by(f64::total_cmp);
    ladder.dedup();
    ladder
}

/// Runs (or resumes, or extends) the ladder as a sweep in the study directory and reads its
/// points back.
fn run_ladder(args: &ConvergeArgs, scene: &str) -> anyhow::Result<(Study, PathBuf)> {
    let mut base = ValidScene::load(scene)?.into_scene();
    args.flags.apply_to(&mut base);
    let own = base.time.steps_per_collision.ok_or_else(|| {
        anyhow::anyhow!(
            "{scene}: gives time.dt; a dt study needs time.steps_per_collision (set it in place \
             of time.dt)"
        )
    })?;
    for axis in &args.set {
        anyhow::ensure!(
            axis.values.len() == 1 && axis.path != converge::LADDER_PATH,
            "--set {}: give one fixed value of a path other than {} (the ladder is --ladder)",
            axis.path,
            converge::LADDER_PATH
        );
    }
    let rungs = ladder(args, own);
    let mut axes = vec![Axis {
        path: converge::LADDER_PATH.to_string(),
        values: rungs.iter().map(|n| n.to_string()).collect(),
    }];
    axes.extend(args.set.iter().cloned());
    let out = match &args.out {
        Some(out) => out.clone(),
        None => bilayer::output::join_name(Path::new("out"), &format!("converge-{}", base.name))?,
    };
    let (sweep, rows) =
        args.plans
            .run_sweep((base, axes, Combine::Grid), out.clone(), &args.executor)?;
    let points = rows
        .iter()
        .zip(sweep.points())
        .map(|(row, point)| {
            let dir = sweep.out().join("points").join(&row.dir).join("result");
            LadderPoint::of_row(row, &point.scene, &dir)
        })
        .collect();
    Ok((Study::of(points, own, args.tolerance)?, out))
}
