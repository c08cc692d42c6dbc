//! `bilayer run`: one scene, one code, an ensemble of runs -> statistics files and a table.

use super::{note, out};
use bilayer::ensemble::{self, Code, Ensemble};
use bilayer::output::{
    join_name, write_atomic, write_json, Completeness, RunOutput, TrajectoryCsv,
};
use bilayer::scene::Scene;
use indicatif::{ProgressBar, ProgressStyle};
use serde::Serialize;
use std::path::Path;

/// Options of `bilayer run`.
#[derive(Debug, clap::Args)]
pub struct RunArgs {
    /// Preset name (s46, s52, ph, fz) or scene file.
    #[arg(default_value = "s46")]
    pub scene: String,
    /// Recorded (sample) duration in simulated seconds, overriding the scene's time.sample.
    #[arg(long, value_parser = super::seconds)]
    pub duration: Option<f64>,
    /// Independent runs (seed streams 0..K), run in parallel and merged; 1 to 10000.
    #[arg(long, default_value_t = 1, value_parser = super::runs_parser())]
    pub runs: u64,
    /// Which code simulates the scene.
    #[arg(long, value_enum, default_value_t = Code::Native)]
    pub code: Code,
    /// Output directory (default: out/<scene>-<code>), replaced as a whole when the run is
    /// complete; never a stored reference or a directory with files `bilayer run` did not
    /// write.
    #[arg(long)]
    pub out: Option<std::path::PathBuf>,
    /// Also write run 0's frames to trajectory.csv.
    #[arg(long)]
    pub trajectory: bool,
    /// Worker threads (default: all cores); results do not depend on it.
    #[arg(long)]
    pub threads: Option<usize>,
    #[command(flatten)]
    pub external: super::ExternalArgs,
}

/// What `run.json` records next to the statistics.
#[derive(Serialize)]
struct Provenance<'a> {
    /// `"status": "complete"` (the directory is swapped in only when every file is written).
    #[serde(flatten)]
    completeness: Completeness,
    bilayer_version: &'static str,
    code: &'static str,
    scene: &'a str,
    scene_sha256: String,
    runs: &'a [ensemble::RunRecord],
    dt_s: f64,
    frame_interval_s: f64,
    settle_s: f64,
    transient_s: f64,
    sample_s: f64,
    wall_seconds: f64,
}

pub fn run(args: RunArgs) -> anyhow::Result<()> {
    args.external.apply();
    let mut scene = Scene::load(&args.scene)?;
    if let Some(d) = args.duration {
        scene.time.sample = d;
        scene.validate()?;
    }
    let out = match &args.out {
        Some(out) => out.clone(),
        None => join_name(
            Path::new("out"),
            &format!("{}-{}", scene.name, args.code.name()),
        )?,
    };
    // Checked and locked before the long run; written beside the target and swapped in.
    let staged = RunOutput::begin(&out)?;
    if let Some(pid) = staged.took_over_from() {
        note!(
            "{}: took over the lock of pid {pid}, which is no longer running",
            out.display()
        );
    }
    if let Some(n) = args.threads {
        rayon::ThreadPoolBuilder::new()
            .num_threads(n)
            .build_global()?;
    }
    note!(
        "{}: {} | code {} | dt = {:.3e} s | {} + {} + {} s (settle, transient, sample) | {} run(s)",
        scene.name,
        scene.description,
        args.code.name(),
        scene.dt(),
        scene.time.settle,
        scene.time.transient,
        scene.time.sample,
        args.runs
    );
    let start = std::time::Instant::now();
    let ensemble = run_with_progress(&scene, &args, staged.path())?;
    let wall = start.elapsed().as_secs_f64();
    // Files first: a closed stdout (`| head`) must not lose the run.
    write_results(&scene, &ensemble, staged.path(), wall)?;
    let out = staged.commit()?;
    note_accepted_overlap(&scene, &ensemble);
    note!(
        "wrote summary.json, stats.csv, pdf.csv, run.json, scene.toml{} in {}",
        if args.trajectory {
            ", trajectory.csv"
        } else {
            ""
        },
        out.display()
    );
    out!("{}", bilayer::stats::table(&ensemble.summary))?;
    Ok(())
}

/// Says so when a native run overlapped beyond the default limit and the scene's
/// `contact.max_overlap_ratio` accepted it (without that opt-in the ensemble is an error).
fn note_accepted_overlap(scene: &Scene, ensemble: &Ensemble) {
    let worst = ensemble
        .runs
        .iter()
        .filter_map(|r| r.max_overlap_ratio.map(|o| (r.run, o)))
        .max_by(|a, b| a.1.total_cmp(&b.1));
    let default = bilayer::scene::DEFAULT_MAX_OVERLAP_RATIO;
    if let (Some((run, ratio)), Some(limit)) = (worst, scene.contact.max_overlap_ratio) {
        if ratio > default {
            note!(
                "warning: largest overlap {:.1}% of a radius (run {run}) is beyond the default \
                 limit {:.0}%, accepted by contact.max_overlap_ratio = {limit}: the springs are \
                 soft enough to change the physics",
                100.0 * ratio,
                100.0 * default
            );
        }
    }
}

fn run_with_progress(scene: &Scene, args: &RunArgs, out: &Path) -> anyhow::Result<Ensemble> {
    let total_steps = bilayer::dem::total_steps(scene) * args.runs;
    let bar = ProgressBar::new(total_steps);
    let dt = scene.dt();
    bar.set_style(
        ProgressStyle::with_template(
            "{bar:40} {percent:>3}% simulated {msg} | elapsed {elapsed} | eta {eta}",
        )
        .expect("template"),
    );
    let started = std::time::Instant::now();
    let progress = |steps: u64| {
        bar.inc(steps);
        let simulated = bar.position() as f64 * dt;
        let speed = simulated / started.elapsed().as_secs_f64().max(1e-9);
        bar.set_message(format!("{simulated:.1} s ({speed:.2} sim s / wall s)"));
    };
    let result = if args.trajectory {
        let file = std::io::BufWriter::new(std::fs::File::create(out.join("trajectory.csv"))?);
        let mut csv = TrajectoryCsv::new(file)?;
        let r = ensemble::run(scene, args.code, args.runs, &progress, Some(&mut csv));
        csv.finish()?;
        r
    } else {
        ensemble::run(scene, args.code, args.runs, &progress, None)
    };
    bar.finish_and_clear();
    Ok(result?)
}

fn write_results(scene: &Scene, ensemble: &Ensemble, out: &Path, wall: f64) -> anyhow::Result<()> {
    bilayer::stats::write_outputs(&ensemble.summary, out)?;
    write_atomic(&out.join("scene.toml"), scene.to_toml_string().as_bytes())?;
    write_json(
        &out.join("run.json"),
        &Provenance {
            completeness: Completeness::Complete,
            bilayer_version: env!("CARGO_PKG_VERSION"),
            code: ensemble.code.name(),
            scene: &scene.name,
            scene_sha256: scene.hash_hex(),
            runs: &ensemble.runs,
            dt_s: scene.dt(),
            frame_interval_s: scene.frame_interval(),
            settle_s: scene.time.settle,
            transient_s: scene.time.transient,
            sample_s: scene.time.sample,
            wall_seconds: wall,
        },
    )
}
