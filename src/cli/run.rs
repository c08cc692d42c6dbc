//! `bilayer run`: one scene, one code, an ensemble of runs -> statistics files and a table.

use super::bars::SimulatedBar;
use super::{note, out};
use bilayer::codes::Code;
use bilayer::ensemble::{self, Ensemble};
use bilayer::output::{
    join_name, Completeness, Radii, RunOutput, TrajectoryFiles, TrajectoryFormat,
};
use bilayer::scene::Scene;
use bilayer::stats::{Cut, Recorder, Species, Summary, VelocityKind};
use bilayer::valid::ValidScene;
use indicatif::{ProgressBar, ProgressStyle};
use serde::Serialize;
use std::path::Path;
use std::sync::atomic::{AtomicBool, AtomicUsize, Ordering};
use std::sync::Arc;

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
    /// Also write run 0's frames: `--trajectory` alone is trajectory.csv; or a list of
    /// csv (trajectory.csv), lammps (trajectory.lammpstrj, a LAMMPS-style dump for OVITO),
    /// vtk (trajectory.pvd + trajectory_vtu/, a VTK series for ParaView), e.g.
    /// `--trajectory=lammps,vtk`.
    #[arg(long, value_enum, num_args = 0..=1, require_equals = true,
          default_missing_value = "csv", value_delimiter = ',')]
    pub trajectory: Option<Vec<TrajectoryFormat>>,
    /// Also show the instantaneous velocities (the code's own at each frame) in the table;
    /// the default shows the camera velocities only (all are in stats.csv).
    #[arg(long)]
    pub instantaneous: bool,
    /// Worker threads (default: all cores); results do not depend on it.
    #[arg(long)]
    pub threads: Option<usize>,
    #[command(flatten)]
    pub external: super::ExternalArgs,
    /// Add independent runs (a batch of one per worker thread at a time) until every target
    /// is met: a number is the standard error of the tracer's full-cell F; or a list such as
    /// `tracer.F=0.03,lower.v2=1%` (species tracer|lower, quantity F|v2, full cell; a value
    /// with % is relative to the value itself). --runs is ignored.
    #[arg(long, value_parser = parse_targets)]
    pub target_error: Option<Targets>,
    #[command(flatten)]
    pub overrides: super::SetArgs,
    /// With --target-error: stop adding runs once this much wall time (s) has passed.
    #[arg(long, default_value_t = 3600.0, value_parser = super::seconds)]
    pub max_duration: f64,
    #[command(flatten)]
    pub flags: super::RunFlags,
}

/// The targets of `--target-error`.
#[derive(Debug, Clone, PartialEq)]
pub struct Targets(pub Vec<Target>);

/// One error target of `--target-error`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Target {
    /// Which particles (full cell).
    pub species: Species,
    /// Flatness (true) or <v^2> (false).
    pub flatness: bool,
    /// The largest acceptable standard error: absolute (F dimensionless, <v^2> in m^2/s^2)
    /// or, if `relative`, a fraction of the value.
    pub value: f64,
    /// Whether `value` is a fraction of the measured value.
    pub relative: bool,
}

impl Target {
    fn label(&self) -> String {
        let q = if self.flatness { "F" } else { "v2" };
        let v = if self.relative {
            format!("{}%", 100.0 * self.value)
        } else {
            self.value.to_string()
        };
        format!("{}.{q}={v}", self.species.name())
    }

    /// The group's current quoted error and whether it meets the target.
    fn status(&self, summary: &Summary) -> (Option<f64>, bool) {
        let Some(g) = summary.group(VelocityKind::Camera, self.species, Cut::All) else {
            return (None, false);
        };
        let (value, err) = if self.flatness {
            (g.flatness, g.quoted.flatness_err)
        } else {
            (g.mean_v2, g.quoted.mean_v2_err)
        };
        let limit = if self.relative {
            self.value * value.abs()
        } else {
            self.value
        };
        (err, err.is_some_and(|e| e <= limit))
    }
}

/// Parses `0.03` or `tracer.F=0.03,lower.v2=1%`.
fn parse_targets(text: &str) -> Result<Targets, String> {
    parse_target_list(text).map(Targets)
}

fn parse_target_list(text: &str) -> Result<Vec<Target>, String> {
    let number = |v: &str| -> Result<(f64, bool), String> {
        let (digits, relative) = match v.strip_suffix('%') {
            Some(d) => (d, true),
            None => (v, false),
        };
        let x: f64 = digits
            .trim()
            .parse()
            .map_err(|_| format!("`{v}` is not a number"))?;
        if !(x > 0.0 && x.is_finite()) {
            return Err(format!("target `{v}` must be positive"));
        }
        Ok((if relative { x / 100.0 } else { x }, relative))
    };
    if !text.contains('=') {
        let (value, relative) = number(text)?;
        return Ok(vec![Target {
            species: Species::Tracer,
            flatness: true,
            value,
            relative,
        }]);
    }
    text.split(',')
        .map(|item| {
            let (key, v) = item
                .split_once('=')
                .ok_or_else(|| format!("`{item}`: expected species.quantity=value"))?;
            let (species, quantity) = key
                .trim()
                .split_once('.')
                .ok_or_else(|| format!("`{key}`: expected species.quantity"))?;
            let species = match species {
                "tracer" => Species::Tracer,
                "lower" => Species::Lower,
                other => return Err(format!("unknown species `{other}` (tracer, lower)")),
            };
            let flatness = match quantity {
                "F" => true,
                "v2" => false,
                other => return Err(format!("unknown quantity `{other}` (F, v2)")),
            };
            let (value, relative) = number(v)?;
            Ok(Target {
                species,
                flatness,
                value,
                relative,
            })
        })
        .collect()
}

/// How a `--target-error` run ended, for `run.json`.
#[derive(Debug, Clone, Serialize)]
struct TargetOutcome {
    /// "targets met" or "max duration reached".
    stopped: &'static str,
    /// Per target: its text, the final quoted error and whether it was met.
    targets: Vec<(String, Option<f64>, bool)>,
    /// Runs made.
    runs: usize,
    /// The wall-time limit (s).
    max_duration_s: f64,
}

/// What `bilayer run` adds to run.json: the base seed of the runs' seed streams, with
/// `--target-error` `"target_error": {...}`, and the `--set` overrides as given.
#[derive(Serialize)]
struct RunRecord {
    /// The scene's seed, or `--seed`.
    seed: u64,
    #[serde(skip_serializing_if = "Option::is_none")]
    target_error: Option<TargetOutcome>,
    #[serde(skip_serializing_if = "Vec::is_empty")]
    overrides: Vec<String>,
}

/// `bilayer run --json`: where the result is and its summary.
#[derive(Serialize)]
struct RunJson<'a> {
    /// The result directory.
    out: String,
    scene: &'a str,
    code: &'static str,
    seed: u64,
    runs: usize,
    wall_seconds: f64,
    summary: &'a Summary,
}

pub fn run(args: RunArgs) -> anyhow::Result<()> {
    args.external.apply();
    args.flags.apply();
    let mut scene = args.overrides.load(&args.scene)?;
    args.flags.apply_to(&mut scene);
    if let Some(d) = args.duration {
        scene.time.sample = d;
    }
    let scene = scene.validated()?;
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
    super::set_threads(args.threads)?;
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
    let (ensemble, outcome, signal) = match &args.target_error {
        Some(targets) => {
            let (e, o) = run_to_target(&scene, &args, &targets.0)?;
            (e, Some(o), None)
        }
        None => {
            let (e, signal) = run_with_progress(&scene, &args, staged.path())?;
            (e, None, signal)
        }
    };
    let wall = start.elapsed().as_secs_f64();
    let finished = ensemble.runs.len() as u64;
    let stopped = outcome.is_none() && finished < args.runs;
    let completeness = match stopped {
        true => Completeness::Partial {
            reason: stopped_reason(finished, args.runs),
        },
        false => Completeness::Complete,
    };
    // Files first: a closed stdout (`| head`) must not lose the run.
    bilayer::output::write_marked_results(
        &scene,
        &ensemble.summary,
        &bilayer::reference::Provenance::of_run(&scene, &ensemble, wall),
        staged.path(),
        Some(RunRecord {
            seed: scene.seed,
            target_error: outcome.clone(),
            overrides: args.overrides.set.iter().map(|o| o.text.clone()).collect(),
        }),
        completeness,
    )?;
    let out = staged.commit()?;
    if stopped {
        return Err(super::Interrupted {
            signal: signal.unwrap_or(libc::SIGINT),
            message: format!(
                "{}; they are in {} (run.json: \"status\": \"partial\")",
                stopped_reason(finished, args.runs),
                out.display()
            ),
        }
        .into());
    }
    if let Some(o) = &outcome {
        note!("{} after {} runs and {wall:.0} s", o.stopped, o.runs);
    }
    note_accepted_overlap(&scene, &ensemble);
    let trajectory: String = args
        .trajectory
        .iter()
        .flatten()
        .map(|f| format!(", {}", f.file_name()))
        .collect();
    note!(
        "wrote summary.json, stats.csv, pdf.csv, run.json, scene.toml{trajectory} in {}",
        out.display()
    );
    let json = RunJson {
        out: out.display().to_string(),
        scene: &scene.name,
        code: args.code.name(),
        seed: scene.seed,
        runs: ensemble.runs.len(),
        wall_seconds: wall,
        summary: &ensemble.summary,
    };
    if !args.flags.print_json(&json)? {
        let kinds: &[VelocityKind] = match args.instantaneous {
            true => &VelocityKind::ALL,
            false => &[VelocityKind::Camera],
        };
        out!("{}", bilayer::stats::table_of(&ensemble.summary, kinds))?;
        out!("{}", bilayer::paper::beside(&scene.name, &ensemble.summary))?;
    }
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

/// The ensemble of `--runs`, with a bar; stopped by SIGINT or SIGTERM, the runs that finished
/// and the signal (stopped before any finished: [`super::Interrupted`]).
fn run_with_progress(
    scene: &ValidScene,
    args: &RunArgs,
    out: &Path,
) -> anyhow::Result<(Ensemble, Option<i32>)> {
    let total_steps = bilayer::dem::total_steps(scene) * args.runs;
    let bar = SimulatedBar::new(total_steps, scene.dt(), runs_label(args.code, args.runs));
    let flags = stop_on_signal(args.code)?;
    let stop = &flags.stop;
    let progress = |steps: u64| {
        let stopping = match stop.load(Ordering::SeqCst) {
            true => " | stopping: keeping the runs that finish (again: quit, no results)",
            false => "",
        };
        bar.advance(steps, stopping);
    };
    let (code, runs) = (args.code, args.runs);
    let result = if let Some(formats) = &args.trajectory {
        let mut files = TrajectoryFiles::create(out, formats, Radii::of(scene))?;
        let r = ensemble::run_until(scene, code, runs, &progress, Some(&mut files), stop)
            .map(|(_, ensemble)| ensemble);
        files.finish()?;
        r
    } else {
        ensemble::run_until(scene, code, runs, &progress, None, stop).map(|(_, ensemble)| ensemble)
    };
    bar.finish();
    match (result, flags.signal()) {
        (Err(e @ bilayer::codes::EnsembleError::Stopped { .. }), Some(signal)) => {
            Err(super::Interrupted {
                signal,
                message: e.to_string(),
            }
            .into())
        }
        (result, signal) => Ok((result?, signal)),
    }
}

/// "liggghts, 4 runs" for a bar.
pub(super) fn runs_label(code: Code, runs: u64) -> String {
    match runs {
        1 => format!("{}, 1 run", code.name()),
        n => format!("{}, {n} runs", code.name()),
    }
}

/// What the first SIGINT or SIGTERM sets: the flag the ensemble watches (it then claims no
/// more runs and keeps the ones that finish) and the signal's number.
struct StopFlags {
    stop: Arc<AtomicBool>,
    signal: Arc<AtomicUsize>,
}

impl StopFlags {
    /// The signal that stopped the run, if one did.
    fn signal(&self) -> Option<i32> {
        match self.signal.load(Ordering::SeqCst) {
            0 => None,
            n => i32::try_from(n).ok(),
        }
    }
}

/// Sets up [`StopFlags`]. Native runs in progress finish; a second signal ends the process
/// at once with 128 + its number and no result (the staged directory is never swapped in).
/// An external code's live runs are ended at the first signal by its handler
/// ([`bilayer::codes::process_group::keep_finished_runs`]), which also exits at the second.
fn stop_on_signal(code: Code) -> anyhow::Result<StopFlags> {
    use signal_hook::consts::{SIGINT, SIGTERM};
    let flags = StopFlags {
        stop: Arc::new(AtomicBool::new(false)),
        signal: Arc::new(AtomicUsize::new(0)),
    };
    let in_process = code.capabilities().in_process;
    for signal in [SIGINT, SIGTERM] {
        if in_process {
            // Registered first, so it sees the flag the first signal set only at the second.
            signal_hook::flag::register_conditional_shutdown(
                signal,
                128 + signal,
                Arc::clone(&flags.stop),
            )?;
        }
        signal_hook::flag::register_usize(signal, Arc::clone(&flags.signal), signal as usize)?;
        signal_hook::flag::register(signal, Arc::clone(&flags.stop))?;
    }
    if !in_process {
        bilayer::codes::process_group::keep_finished_runs();
    }
    Ok(flags)
}

/// What a stopped `bilayer run` kept.
fn stopped_reason(finished: u64, asked: u64) -> String {
    format!(
        "stopped by SIGINT or SIGTERM after {finished} of {asked} runs: the statistics are \
         those of runs 0..{finished}, the runs that finished"
    )
}

/// Batches of one run per worker thread, merged as they finish, until every target is met or
/// `--max-duration` has passed; the bar shows each target's current error and an ETA from
/// err ~ 1 / sqrt(runs).
fn run_to_target(
    scene: &ValidScene,
    args: &RunArgs,
    targets: &[Target],
) -> anyhow::Result<(Ensemble, TargetOutcome)> {
    anyhow::ensure!(
        args.trajectory.is_none(),
        "--trajectory is not available with --target-error"
    );
    let batch = rayon::current_num_threads().max(1) as u64;
    let bar = super::progress(ProgressBar::new_spinner());
    bar.set_style(
        ProgressStyle::with_template("{spinner} {msg} | elapsed {elapsed}").expect("template"),
    );
    bar.enable_steady_tick(std::time::Duration::from_millis(500));
    let started = std::time::Instant::now();
    let mut merged: Option<Recorder> = None;
    let mut records = Vec::new();
    let mut next = 0u64;
    let (summary, stopped) = loop {
        bar.set_message(format!(
            "runs {next}..{}: simulating{}",
            next + batch,
            merged.as_ref().map_or(String::new(), |m| target_message(
                targets,
                &m.finish(),
                next,
                started
            ))
        ));
        for (recorder, record) in
            ensemble::run_batch(scene, args.code, next..next + batch, &|_| {})?
        {
            match &mut merged {
                Some(m) => m
                    .merge(&recorder)
                    .expect("recorders of live runs count far below u64::MAX"),
                None => merged = Some(recorder),
            }
            records.push(record);
        }
        next += batch;
        let summary = merged.as_ref().expect("a batch ran").finish();
        if targets.iter().all(|t| t.status(&summary).1) {
            break (summary, "targets met");
        }
        if started.elapsed().as_secs_f64() >= args.max_duration {
            break (summary, "max duration reached");
        }
    };
    bar.finish_and_clear();
    let outcome = TargetOutcome {
        stopped,
        targets: targets
            .iter()
            .map(|t| {
                let (err, met) = t.status(&summary);
                (t.label(), err, met)
            })
            .collect(),
        runs: records.len(),
        max_duration_s: args.max_duration,
    };
    let ensemble = Ensemble {
        code: args.code,
        summary,
        runs: records,
    };
    Ok((ensemble, outcome))
}

/// "; tracer.F=0.03: err 0.041 | ETA 3m" for the bar.
fn target_message(
    targets: &[Target],
    summary: &Summary,
    runs: u64,
    started: std::time::Instant,
) -> String {
    let mut worst_ratio: f64 = 0.0;
    let parts: Vec<String> = targets
        .iter()
        .map(|t| {
            let (err, met) = t.status(summary);
            let limit = match (
                t.relative,
                summary.group(VelocityKind::Camera, t.species, Cut::All),
            ) {
                (true, Some(g)) => t.value * if t.flatness { g.flatness } else { g.mean_v2 }.abs(),
                _ => t.value,
            };
            if let Some(e) = err.filter(|_| !met) {
                worst_ratio = worst_ratio.max((e / limit).powi(2));
            }
            format!(
                "{}: err {}",
                t.label(),
                err.map_or("none yet".to_string(), |e| format!("{e:.3e}"))
            )
        })
        .collect();
    let elapsed = started.elapsed().as_secs_f64();
    let eta = if worst_ratio > 1.0 {
        format!("ETA {:.0} s", elapsed * (worst_ratio - 1.0))
    } else {
        "ETA unknown".to_string()
    };
    format!(" after {runs} runs; {} | {eta}", parts.join(", "))
}
