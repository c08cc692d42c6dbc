//! Running a scene with one code over an ensemble of independent runs (seed streams
//! 0..runs), in parallel, and merging their statistics in run order, so the result does not
//! depend on the number of threads.

use crate::codes::{liggghts, yade};
use crate::dem::{self, NativeRun, SimError};
use crate::scene::{placement, Scene};
use crate::stats::{Recorder, Summary};
use crate::trajectory::{Frame, FrameSink, TrajectoryHeader};
use rayon::prelude::*;
use serde::Serialize;

/// The codes a scene can be run with.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, clap::ValueEnum)]
#[serde(rename_all = "snake_case")]
pub enum Code {
    /// bilayer's own engine.
    Native,
    /// LIGGGHTS 3.8.0 (Debian package `liggghts`).
    Liggghts,
    /// YADE 2023.02a (Debian package `yade`).
    Yade,
}

impl Code {
    /// Lower-case name, as on the command line.
    pub fn name(self) -> &'static str {
        match self {
            Code::Native => "native",
            Code::Liggghts => "liggghts",
            Code::Yade => "yade",
        }
    }
}

/// Why an ensemble produced no statistics.
#[derive(Debug, thiserror::Error)]
pub enum EnsembleError {
    #[error("native run {run}: {source}")]
    /// The native engine stopped.
    Native {
        /// Seed stream of the run.
        run: u64,
        /// Why.
        source: SimError,
    },
    #[error("LIGGGHTS run {run}: {source}")]
    /// LIGGGHTS gave no usable output.
    Liggghts {
        /// Seed stream of the run.
        run: u64,
        /// Why.
        source: liggghts::LiggghtsError,
    },
    #[error("YADE run {run}: {source}")]
    /// YADE gave no usable output.
    Yade {
        /// Seed stream of the run.
        run: u64,
        /// Why.
        source: yade::YadeError,
    },
}

/// What one run of the ensemble reports about itself.
#[derive(Debug, Clone, Serialize)]
pub struct RunRecord {
    /// Seed stream of the run.
    pub run: u64,
    /// Code version or engine specialisation.
    pub detail: String,
    /// Steps in all phases.
    pub steps: u64,
    /// Frames recorded.
    pub frames: u64,
    /// Wall time of the step loop as the code measures it (s).
    pub wall_seconds: f64,
    /// Largest overlap / radius (native only).
    pub max_overlap_ratio: Option<f64>,
}

/// Merged statistics and per-run records.
#[derive(Debug, Clone, Serialize)]
pub struct Ensemble {
    /// Which code ran.
    pub code: Code,
    /// The merged statistics.
    pub summary: Summary,
    /// One record per run, in run order.
    pub runs: Vec<RunRecord>,
}

/// Runs `runs` independent runs of `scene` with `code`; `progress` is told how many more
/// steps have been done (from any thread). `trajectory`, if given, receives run 0's frames.
pub fn run(
    scene: &Scene,
    code: Code,
    runs: u64,
    progress: &(dyn Fn(u64) + Sync),
    trajectory: Option<&mut (dyn FrameSink + Send)>,
) -> Result<Ensemble, EnsembleError> {
    let trajectory = std::sync::Mutex::new(trajectory);
    let results: Vec<Result<(Recorder, RunRecord), EnsembleError>> = (0..runs)
        .into_par_iter()
        .map(|k| {
            let mut recorder = Recorder::new(scene);
            let record = if k == 0 {
                let mut guard = trajectory.lock().expect("trajectory sink");
                match guard.as_deref_mut() {
                    Some(extra) => {
                        run_one(scene, code, k, &mut Tee(&mut recorder, extra), progress)
                    }
                    None => run_one(scene, code, k, &mut recorder, progress),
                }
            } else {
                run_one(scene, code, k, &mut recorder, progress)
            }?;
            Ok((recorder, record))
        })
        .collect();
    let mut recorders = Vec::with_capacity(results.len());
    let mut records = Vec::with_capacity(results.len());
    for result in results {
        let (recorder, record) = result?;
        recorders.push(recorder);
        records.push(record);
    }
    let summary = Summary::of_runs(&recorders).expect("at least one run");
    Ok(Ensemble {
        code,
        summary,
        runs: records,
    })
}

fn run_one(
    scene: &Scene,
    code: Code,
    k: u64,
    sink: &mut dyn FrameSink,
    progress: &(dyn Fn(u64) + Sync),
) -> Result<RunRecord, EnsembleError> {
    let mut done = 0u64;
    let mut report = |step: u64| {
        progress(step.saturating_sub(done));
        done = step.max(done);
    };
    match code {
        Code::Native => {
            let mut frames = 0u64;
            let mut counted = |h: &TrajectoryHeader, f: &Frame| {
                frames += 1;
                sink.frame(h, f);
            };
            let r: NativeRun = dem::run(scene, k, &mut counted, &mut report)
                .map_err(|source| EnsembleError::Native { run: k, source })?;
            Ok(RunRecord {
                run: k,
                detail: r.specialisation,
                steps: r.steps,
                frames,
                wall_seconds: r.wall_seconds,
                max_overlap_ratio: Some(r.max_overlap_ratio),
            })
        }
        Code::Liggghts => {
            let placement = placement::place(scene, k);
            let opts = liggghts::RunOptions {
                time_limit: time_limit(scene, 1e-4),
                ..liggghts::RunOptions::default()
            };
            let mut sink = SinkRef(sink);
            let r = liggghts::run_scene(scene, &placement, &opts, &mut sink)
                .map_err(|source| EnsembleError::Liggghts { run: k, source })?;
            report(r.steps());
            Ok(RunRecord {
                run: k,
                detail: format!("LIGGGHTS {}", r.version.clone().unwrap_or_default()),
                steps: r.steps(),
                frames: r.frames,
                wall_seconds: r.loop_seconds(),
                max_overlap_ratio: None,
            })
        }
        Code::Yade => {
            let placement = placement::place(scene, k);
            let opts = yade::RunOptions {
                binary: None,
                time_limit: time_limit(scene, 1e-3),
                keep_dir: false,
            };
            let mut sink = SinkRef(sink);
            let r = yade::run_scene(scene, &placement, &opts, &mut sink)
                .map_err(|source| EnsembleError::Yade { run: k, source })?;
            report(r.total_steps);
            Ok(RunRecord {
                run: k,
                detail: format!("YADE {}", r.version.clone().unwrap_or_default()),
                steps: r.total_steps,
                frames: r.frames,
                wall_seconds: r.total_wall_seconds,
                max_overlap_ratio: None,
            })
        }
    }
}

/// A wall-clock limit for an external run: an hour, or `seconds_per_step` (s, some 30 times
/// the code's measured cost here) times the run's steps if that is longer.
fn time_limit(scene: &Scene, seconds_per_step: f64) -> std::time::Duration {
    std::time::Duration::from_secs_f64(
        (dem::total_steps(scene) as f64 * seconds_per_step).max(3600.0),
    )
}

/// Feeds every frame to two sinks.
struct Tee<'a>(&'a mut dyn FrameSink, &'a mut dyn FrameSink);

impl FrameSink for Tee<'_> {
    fn frame(&mut self, header: &TrajectoryHeader, frame: &Frame) {
        self.0.frame(header, frame);
        self.1.frame(header, frame);
    }
}

/// A sized wrapper for a `dyn FrameSink`, for APIs generic over the sink.
struct SinkRef<'a>(&'a mut dyn FrameSink);

impl FrameSink for SinkRef<'_> {
    fn frame(&mut self, header: &TrajectoryHeader, frame: &Frame) {
        self.0.frame(header, frame);
    }
}

/// Runs the independent runs `runs` (seed streams) of `scene` with `code` in parallel and
/// returns their recorders and records in run order, unmerged: `bilayer run --target-error`
/// adds batches of runs to an ensemble until its errors are small enough.
pub fn run_batch(
    scene: &Scene,
    code: Code,
    runs: std::ops::Range<u64>,
    progress: &(dyn Fn(u64) + Sync),
) -> Result<Vec<(Recorder, RunRecord)>, EnsembleError> {
    runs.into_par_iter()
        .map(|k| {
            let mut recorder = Recorder::new(scene);
            let record = run_one(scene, code, k, &mut recorder, progress)?;
            Ok((recorder, record))
        })
        .collect()
}
