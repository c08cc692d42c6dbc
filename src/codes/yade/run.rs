//! Running a scene in YADE: emit into a temporary directory, run `yade -n -j1 -x`, check that
//! the script completed, then stream its frames to a sink.
//!
//! A run counts only when the script printed its final marker and the frame file holds exactly
//! the rows the scene implies; anything else is an error, never partial statistics. The run
//! directory (script, log, frames) is kept when asked, and always when the run failed.

use super::emit::{emit, write_script, DONE_MARKER, FRAMES_FILE, TIMING_MARKER};
use super::parse::{parse_frames, ParseError};
use super::YADE;
use crate::codes::bounds::{self, OutputBounds};
use crate::codes::error::CodeError;
use crate::codes::process::{debian_version, RunOutput};
use crate::codes::shared::run_dir;
use crate::files::printable;
use crate::scene::placement::Placement;
use crate::scene::Scene;
use crate::trajectory::{FrameSink, TrajectoryHeader};
use std::io::BufReader;
use std::path::{Path, PathBuf};
use std::time::Duration;

/// Name of the log (stdout then stderr) in the run directory.
pub const LOG_FILE: &str = "yade.log";

/// How to run YADE.
#[derive(Debug, Clone, PartialEq)]
pub struct RunOptions {
    /// The YADE executable; None: `$BILAYER_YADE`, else `yade` on PATH.
    pub binary: Option<PathBuf>,
    /// Wall-clock limit of the YADE process; it is killed, with everything it started, after
    /// this (`--time-limit`, i.e. [`crate::codes::process::set_time_limit`], overrides it).
    pub time_limit: Duration,
    /// Keep the run directory after a successful run (it is always kept after a failure).
    pub keep_dir: bool,
}

/// What a completed YADE run reports.
#[derive(Debug, Clone, PartialEq)]
pub struct YadeRun {
    /// Frames handed to the sink.
    pub frames: u64,
    /// YADE's own wall time of the sample phase, recording included (s).
    pub sample_wall_seconds: f64,
    /// Steps of the sample phase.
    pub sample_steps: u64,
    /// YADE's own wall time from building the scene to the last frame (s).
    pub total_wall_seconds: f64,
    /// Steps of the whole run.
    pub total_steps: u64,
    /// Plate height at the end minus A sin(w t + phase) (m): checks the kinematic drive.
    pub plate_error: f64,
    /// Wall time of the whole process seen from here, start-up included (s).
    pub process_wall_seconds: f64,
    /// Installed Debian version of `yade`, if dpkg knows it.
    pub version: Option<String>,
    /// The run directory, when kept.
    pub run_dir: Option<PathBuf>,
    /// The log (stdout then stderr), when the run directory is kept.
    pub log_path: Option<PathBuf>,
}

impl YadeRun {
    /// YADE's wall time per step in the sample phase (s).
    pub fn seconds_per_step(&self) -> f64 {
        self.sample_wall_seconds / self.sample_steps as f64
    }
}

/// The trajectory header of a scene's run.
pub fn trajectory_header(scene: &Scene) -> TrajectoryHeader {
    TrajectoryHeader::of(scene)
}

/// Runs `scene` from `placement` in YADE and streams the recorded frames to `sink`.
pub fn run_scene(
    scene: &Scene,
    placement: &Placement,
    opts: &RunOptions,
    sink: &mut impl FrameSink,
) -> Result<YadeRun, CodeError> {
    run_scene_with_progress(scene, placement, opts, sink, &mut |_| {})
}

/// [`run_scene`], telling `progress` the step the run has reached (counted from the start of
/// the settle phase) while YADE runs, as the rows of its frame file show it (none during the
/// settle and transient phases; [`crate::codes::progress`]).
pub fn run_scene_with_progress(
    scene: &Scene,
    placement: &Placement,
    opts: &RunOptions,
    sink: &mut impl FrameSink,
    progress: &mut dyn FnMut(u64),
) -> Result<YadeRun, CodeError> {
    let script = emit(scene, placement)?;
    let binary = match &opts.binary {
        Some(path) => path.clone(),
        None => YADE.locate()?,
    };
    let dir = run_dir("bilayer-yade-").map_err(|(tmp, e)| CodeError::io(&tmp, e))?;
    let removed_on_exit = crate::codes::process_group::remove_on_exit(dir.path());
    let result = execute(scene, &binary, dir.path(), &script, opts, sink, progress);
    drop(removed_on_exit);
    // A run stopped by SIGINT or SIGTERM is no failure to look into: its directory goes.
    let failed = result.as_ref().is_err_and(|e| !e.is_stopped());
    let kept = (opts.keep_dir || failed).then(|| dir.keep());
    let mut run = result?;
    run.log_path = kept.as_ref().map(|d| d.join(LOG_FILE));
    run.run_dir = kept;
    Ok(run)
}

fn execute(
    scene: &Scene,
    binary: &Path,
    dir: &Path,
    script: &super::Script,
    opts: &RunOptions,
    sink: &mut dyn FrameSink,
    progress: &mut dyn FnMut(u64),
) -> Result<YadeRun, CodeError> {
    write_script(dir, script)?;
    let args = ["-n", "-j1", "-x", script.main_file()];
    let mut watch = || {
        if let Some(step) = crate::codes::progress::yade_step(dir, FRAMES_FILE) {
            progress(step);
        }
    };
    let bounds = OutputBounds::for_scene(scene);
    let limits = (opts.time_limit, bounds.max_run_bytes());
    let out = YADE.run_watched(binary, &args, dir, limits, LOG_FILE, &mut watch)?;
    check_completed(&out)?;
    let timing = marker_fields(out.stdout_lines(), TIMING_MARKER)
        .ok_or_else(|| bad_marker(&out, TIMING_MARKER))?;
    let done = marker_fields(out.stdout_lines(), DONE_MARKER)
        .ok_or_else(|| bad_marker(&out, DONE_MARKER))?;
    let field = |fields: &[(String, f64)], name: &'static str, marker: &'static str| {
        fields
            .iter()
            .find(|(k, _)| k == name)
            .map(|&(_, v)| v)
            .ok_or_else(|| bad_marker(&out, marker))
    };
    let frames_path = dir.join(FRAMES_FILE);
    check_length(&frames_path, bounds.frames, bounds.particles)?;
    let file = std::fs::File::open(&frames_path).map_err(|e| CodeError::io(&frames_path, e))?;
    let header = trajectory_header(scene);
    let name = frames_path.display().to_string();
    let frames = parse_frames(BufReader::new(file), &name, &bounds, &header, sink)?;
    Ok(YadeRun {
        frames,
        sample_wall_seconds: field(&timing, "sample_wall_s", TIMING_MARKER)?,
        sample_steps: field(&timing, "sample_steps", TIMING_MARKER)? as u64,
        total_wall_seconds: field(&timing, "total_wall_s", TIMING_MARKER)?,
        total_steps: field(&timing, "total_steps", TIMING_MARKER)? as u64,
        plate_error: field(&done, "plate_error_m", DONE_MARKER)?,
        process_wall_seconds: out.wall_seconds,
        version: debian_version(YADE.debian_package),
        run_dir: None,
        log_path: None,
    })
}

/// A Python traceback or a missing final marker makes the run an error. The output is read
/// streaming; the traceback quoted is made printable.
pub(crate) fn check_completed(out: &RunOutput) -> Result<(), CodeError> {
    let log = out.log_path.display().to_string();
    let traceback = traceback_in(out.stderr_lines()).or_else(|| traceback_in(out.stdout_lines()));
    if let Some(traceback) = traceback {
        return Err(CodeError::Rejected {
            code: YADE.name,
            report: format!(
                "the YADE script raised a Python exception:\n{}",
                printable(&traceback)
            ),
            log,
        });
    }
    if !out.stdout_lines().any(|l| l.starts_with(DONE_MARKER)) {
        return Err(CodeError::Incomplete {
            code: YADE.name,
            status: out.status,
            detail: format!("it ended without the script's `{DONE_MARKER}` line"),
            log,
        });
    }
    Ok(())
}

/// The first Python traceback of `lines`: its first 40 lines.
fn traceback_in(lines: impl Iterator<Item = String>) -> Option<String> {
    let mut lines = lines.skip_while(|l| !l.contains("Traceback (most recent call last)"));
    let first = lines.next()?;
    let start = &first[first.find("Traceback (most recent call last)")?..];
    let rest: Vec<String> = lines.take(39).collect();
    Some(
        std::iter::once(start.to_string())
            .chain(rest)
            .collect::<Vec<_>>()
            .join("\n"),
    )
}

/// The error of a missing or malformed report line `marker` of the script.
fn bad_marker(out: &RunOutput, marker: &str) -> CodeError {
    CodeError::Incomplete {
        code: YADE.name,
        status: out.status,
        detail: format!("no valid `{marker}` line in its output"),
        log: out.log_path.display().to_string(),
    }
}

/// The `key=value` fields of the last line of stdout (given as its lines) starting with
/// `marker`.
pub(crate) fn marker_fields<S: AsRef<str>>(
    stdout: impl IntoIterator<Item = S>,
    marker: &str,
) -> Option<Vec<(String, f64)>> {
    let line = stdout
        .into_iter()
        .filter(|l| l.as_ref().starts_with(marker))
        .last()?;
    let line = line.as_ref();
    line[marker.len()..]
        .split_whitespace()
        .map(|kv| {
            let (k, v) = kv.split_once('=')?;
            Some((
                k.to_string(),
                v.parse().ok().filter(|v: &f64| v.is_finite())?,
            ))
        })
        .collect()
}

/// Refuses a frame file whose row count is not `frames * particles` before any frame is used.
/// Reads lines of bounded length, so memory stays bounded whatever the file holds.
fn check_length(path: &Path, frames: u64, particles: usize) -> Result<(), CodeError> {
    let file = std::fs::File::open(path).map_err(|e| CodeError::io(path, e))?;
    let mut reader = BufReader::new(file);
    let expected = frames * particles as u64;
    let mut line = String::new();
    let mut line_no = 0u64;
    let mut rows = 0u64;
    loop {
        line_no += 1;
        let more = bounds::read_line(&mut reader, &mut line).map_err(|e| ParseError {
            file: path.display().to_string(),
            line: line_no,
            problem: e.into(),
        })?;
        if !more {
            break;
        }
        rows += u64::from(line_no > 1 && !line.trim().is_empty());
    }
    if rows != expected {
        return Err(CodeError::WrongLength {
            path: path.display().to_string(),
            unit: "data rows",
            found: rows,
            expected,
            detail: format!(" ({frames} frames of {particles} particles)"),
        });
    }
    Ok(())
}
