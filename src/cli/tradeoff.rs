//! `bilayer tradeoff`: the speed/accuracy sweep, written as tradeoff.csv and tradeoff.svg.

use super::{note, out};
use bilayer::codes::Code;
use bilayer::scene::{Integrator, Scene};
use bilayer::tradeoff::{self, GridConfig, PlotPoint, TradeoffPoint};
use bilayer::valid::ValidScene;
use std::path::PathBuf;

/// Options of `bilayer tradeoff` (durations in simulated seconds).
#[derive(Debug, clap::Args)]
pub struct TradeoffArgs {
    /// Preset name or scene file.
    #[arg(default_value = "s46")]
    pub scene: String,
    /// Output directory (default: out/<scene>-tradeoff).
    #[arg(long)]
    pub out: Option<PathBuf>,
    /// n of dt = t_c / n, comma-separated (default 5,10,15,25,50,100; with --impacts
    /// 10,25,50,100,200).
    #[arg(long, value_delimiter = ',')]
    pub steps_per_collision: Option<Vec<f64>>,
    /// Collision times t_c (s), comma-separated.
    #[arg(long, value_delimiter = ',', default_value = "1e-4,2e-5,5e-6")]
    pub collision_times: Vec<f64>,
    /// Impacts per pair at different onset phases.
    #[arg(long, default_value_t = 4)]
    pub phases: usize,
    /// Simulated seconds of each native cost run.
    #[arg(long, default_value_t = 0.1, value_parser = super::short_seconds)]
    pub cost_seconds: f64,
    /// Settling time of each short ensemble (s).
    #[arg(long, default_value_t = 0.2, value_parser = super::seconds_or_zero)]
    pub ensemble_settle: f64,
    /// Recorded time per run of each short ensemble (s); 0 skips the ensembles.
    #[arg(long, default_value_t = 0.5, value_parser = super::seconds_or_zero)]
    pub ensemble_sample: f64,
    /// Runs per short ensemble, up to 10000 (0 skips the ensembles).
    #[arg(long, default_value_t = 2,
          value_parser = clap::builder::RangedU64ValueParser::<u64>::new()
              .range(0..=bilayer::codes::MAX_RUNS))]
    pub ensemble_runs: u64,
    /// External codes to sweep at the scene's t_c, comma-separated (liggghts, yade; "none").
    #[arg(long, value_delimiter = ',', default_value = "liggghts,yade")]
    pub codes: Vec<String>,
    /// Simulated seconds of each external cost run.
    #[arg(long, default_value_t = 0.05, value_parser = super::short_seconds)]
    pub external_cost_seconds: f64,
    /// Observable trade instead of the sweep: finished job plans (one scene variant each, made
    /// with `bilayer jobs plan`), compared with the plan given by --reference.
    #[arg(long, num_args = 1.., requires = "reference")]
    pub plans: Vec<PathBuf>,
    /// The converged reference plan of the observable trade (e.g. velocity Verlet at n = 100).
    #[arg(long)]
    pub reference: Option<PathBuf>,
    /// Impact accuracy beyond binary instead of the sweep: head-on, oblique and multi-contact
    /// impacts of both native schemes at each n, written as impacts.csv and impacts.svg.
    #[arg(long, conflicts_with = "plans")]
    pub impacts: bool,
    #[command(flatten)]
    pub external: super::ExternalArgs,
    #[command(flatten)]
    pub flags: super::RunFlags,
    #[command(flatten)]
    pub threads: super::ThreadArgs,
}

/// The load average a plan driver recorded in `<plan>/load.txt` (numbers, one per line):
/// their mean.
fn recorded_load(dir: &std::path::Path) -> Option<f64> {
    // A few load averages a line: 64 KiB is far more than a driver writes.
    let text =
        bilayer::files::read_text_bounded(&dir.join("load.txt"), 64 << 10, "a load.txt").ok()?;
    let loads: Vec<f64> = text
        .split_whitespace()
        .filter_map(|w| w.parse().ok())
        .collect();
    (!loads.is_empty()).then(|| loads.iter().sum::<f64>() / loads.len() as f64)
}

/// `bilayer tradeoff --plans ... --reference ...`: the observable trade.
fn observe(args: &TradeoffArgs, reference: &std::path::Path) -> anyhow::Result<()> {
    use bilayer::tradeoff::observables;
    let cores = std::thread::available_parallelism().map_or(1, |n| n.get());
    let rows = observables::observe(&args.plans, reference, &recorded_load, cores)?;
    let out = match &args.out {
        Some(out) => out.clone(),
        None => reference
            .parent()
            .unwrap_or(std::path::Path::new("."))
            .to_path_buf(),
    };
    ensure_out_dir(&out)?;
    bilayer::output::write_csv(&out.join("observables.csv"), &rows)?;
    let points: Vec<PlotPoint> = rows
        .iter()
        .map(|p| PlotPoint {
            series: p.scheme.clone(),
            cost: p.wall_to_paper_grade,
            error: observables::worst_bias(p),
            label: format!("n={} tc={:.0e}", p.steps_per_collision, p.collision_time),
            pareto: p.pareto,
        })
        .collect();
    let svg = tradeoff::error_cost_svg(
        &format!(
            "observable bias against {} (x: wall s to tracer F +- 0.03)",
            reference.display()
        ),
        "worst (|bias| + 2 sigma) / paper-grade error over lower/tracer <v^2> and F",
        &points,
    );
    bilayer::output::write_text(&out.join("observables.svg"), &svg)?;
    out!("{}", observables::table(&rows))?;
    note!(
        "wrote observables.csv and observables.svg in {}",
        out.display()
    );
    Ok(())
}

/// `--out`, or `out/<scene>-<suffix>`; created.
fn output_dir(args: &TradeoffArgs, scene: &Scene, suffix: &str) -> anyhow::Result<PathBuf> {
    let out = match &args.out {
        Some(out) => out.clone(),
        None => bilayer::output::join_name(
            std::path::Path::new("out"),
            &format!("{}-{suffix}", scene.name),
        )?,
    };
    ensure_out_dir(&out)?;
    Ok(out)
}

/// `bilayer tradeoff --impacts`: impact accuracy beyond binary.
fn impacts(args: &TradeoffArgs, scene: &Scene) -> anyhow::Result<()> {
    use bilayer::impact::accuracy;
    let steps = args
        .steps_per_collision
        .clone()
        .unwrap_or_else(|| accuracy::DEFAULT_STEPS.to_vec());
    if let Some(bad) = steps.iter().find(|n| !(n.is_finite() && **n >= 1.0)) {
        anyhow::bail!("--steps-per-collision: {bad} is not a number of steps >= 1");
    }
    let out = output_dir(args, scene, "impacts")?;
    let schemes = Integrator::ALL;
    let start = std::time::Instant::now();
    let rows = accuracy::measure(scene, &schemes, &steps, &mut |msg| {
        note!("[{:7.1} s] {msg}", start.elapsed().as_secs_f64())
    })?;
    bilayer::output::write_csv(&out.join("impacts.csv"), &rows)?;
    let svg = accuracy::plot::impacts_svg(
        &format!(
            "{}: impact error against steps per collision (t_c = {:.0e} s)",
            scene.name, scene.contact.collision_time
        ),
        &rows,
    );
    bilayer::output::write_text(&out.join("impacts.svg"), &svg)?;
    if !args.flags.print_json(&rows)? {
        out!("{}", accuracy::table(&rows))?;
    }
    note!(
        "wrote impacts.csv and impacts.svg in {} ({:.0} s)",
        out.display(),
        start.elapsed().as_secs_f64()
    );
    Ok(())
}

/// The codes of `--codes` (clap's names of [`Code`]; "none" for no external code). The
/// native engine is swept separately, so it is not an external code here.
fn external_codes(names: &[String]) -> anyhow::Result<Vec<Code>> {
    names
        .iter()
        .filter(|n| n.as_str() != "none")
        .map(|n| match <Code as clap::ValueEnum>::from_str(n, true) {
            Ok(code) if !code.capabilities().in_process => Ok(code),
            _ => anyhow::bail!(
                "unknown external code '{n}' in --codes; use liggghts, yade or none (the native \
                 engine is always swept)"
            ),
        })
        .collect()
}

pub fn run(args: TradeoffArgs) -> anyhow::Result<()> {
    args.external.apply();
    args.flags.apply();
    args.threads.apply()?;
    if let Some(reference) = &args.reference {
        return observe(&args, reference);
    }
    let mut scene = ValidScene::load(&args.scene)?.into_scene();
    args.flags.apply_to(&mut scene);
    if args.impacts {
        return impacts(&args, &scene);
    }
    let config = GridConfig {
        steps_per_collision: args
            .steps_per_collision
            .clone()
            .unwrap_or_else(|| vec![5.0, 10.0, 15.0, 25.0, 50.0, 100.0]),
        collision_times: args.collision_times.clone(),
        integrators: Integrator::ALL.to_vec(),
        phases: args.phases,
        cost_seconds: args.cost_seconds,
        ensemble_settle: args.ensemble_settle,
        ensemble_sample: args.ensemble_sample,
        ensemble_runs: args.ensemble_runs,
        external: external_codes(&args.codes)?,
        external_cost_seconds: args.external_cost_seconds,
    };
    let out = output_dir(&args, &scene, "tradeoff")?;
    let start = std::time::Instant::now();
    let points = tradeoff::run(&scene, &config, &mut |msg| {
        note!("[{:7.1} s] {msg}", start.elapsed().as_secs_f64())
    })?;
    bilayer::output::write_csv(&out.join("tradeoff.csv"), &points)?;
    let svg = tradeoff::error_cost_svg(
        &format!("{}: restitution error against cost", scene.name),
        "worst relative restitution error over pairs and onset phases",
        &plot_points(&points),
    );
    bilayer::output::write_text(&out.join("tradeoff.svg"), &svg)?;
    if !args.flags.print_json(&points)? {
        out!("{}", pareto_table(&points))?;
    }
    note!(
        "wrote tradeoff.csv and tradeoff.svg in {} ({:.0} s)",
        out.display(),
        start.elapsed().as_secs_f64()
    );
    Ok(())
}

fn plot_points(points: &[TradeoffPoint]) -> Vec<PlotPoint> {
    points
        .iter()
        .filter_map(|p| {
            Some(PlotPoint {
                series: format!("{} {}", p.code, p.scheme),
                cost: p.cost?,
                error: p.restitution_worst?,
                label: format!("n={} tc={:.0e}", p.steps_per_collision, p.collision_time),
                pareto: p.pareto,
            })
        })
        .collect()
}

fn pareto_table(points: &[TradeoffPoint]) -> String {
    let mut out = format!(
        "{:<9} {:<16} {:>8} {:>5} {:>10} {:>10} {:>10} {:>10} {:>7}\n",
        "code", "scheme", "t_c s", "n", "dt s", "e worst", "e rms", "wall/sim", "pareto"
    );
    let show = |v: Option<f64>| v.map_or("-".to_string(), |v| format!("{v:.2e}"));
    for p in points {
        out.push_str(&format!(
            "{:<9} {:<16} {:>8.1e} {:>5} {:>10.2e} {:>10} {:>10} {:>10} {:>7}\n",
            p.code,
            p.scheme,
            p.collision_time,
            p.steps_per_collision,
            p.dt,
            show(p.restitution_worst),
            show(p.restitution_rms),
            show(p.cost),
            if p.pareto { "*" } else { "" }
        ));
    }
    out
}

/// Makes the output directory `out` (and missing parents), refusing it if it is a symbolic
/// link, with an error naming it.
fn ensure_out_dir(out: &std::path::Path) -> anyhow::Result<()> {
    bilayer::files::ensure_dir(out).map_err(|e| anyhow::anyhow!("{}: {e}", out.display()))
}
