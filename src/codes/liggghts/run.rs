//! Running a scene deck in LIGGGHTS and streaming its dump into a frame sink.

use super::emit::{emit, plate_motion, write_deck, DECK_INPUT, DUMP_FILE};
use super::log::{deck_line_of_error, loop_times, LoopTime};
use super::parse::read_dump;
use super::{LIGGGHTS, MPIRUN};
use crate::codes::bounds::OutputBounds;
use crate::codes::error::CodeError;
use crate::codes::process::{debian_version, RunOutput};
use crate::files::printable_line;
use crate::scene::placement::Placement;
use crate::scene::{Frame as SceneFrame, Scene};
use crate::trajectory::{Frame, FrameSink, TrajectoryHeader};
use std::path::{Path, PathBuf};
use std::time::Duration;

/// The screen output of the run (stdout, then stderr), kept in the run directory.
pub const SCREEN_LOG: &str = "screen.log";

/// How to run LIGGGHTS.
#[derive(Debug, Clone)]
pub struct RunOptions {
    /// The LIGGGHTS executable; None: `$BILAYER_LIGGGHTS`, else `liggghts` on PATH.
    pub binary: Option<PathBuf>,
    /// Wall-clock limit after which LIGGGHTS (with everything it started) is killed
    /// (default: 1 hour; `--time-limit`, i.e. [`crate::codes::process::set_time_limit`],
    /// overrides it).
    pub time_limit: Duration,
    /// MPI processes; more than 1 runs through `mpirun -np N` (default: 1).
    pub np: usize,
    /// Run in this directory and keep everything (deck, log, dump). None: a temporary
    /// directory, removed after a successful run and kept (its path in the error) after a
    /// failed one.
    pub keep_dir: Option<PathBuf>,
}

impl Default for RunOptions {
    fn default() -> Self {
        RunOptions {
            binary: None,
            time_limit: Duration::from_secs(3600),
            np: 1,
            keep_dir: None,
        }
    }
}

/// A completed LIGGGHTS run.
#[derive(Debug, Clone)]
pub struct LiggghtsRun {
    /// Frames delivered to the sink.
    pub frames: u64,
    /// LIGGGHTS's own timing, one entry per `run` command.
    pub loop_times: Vec<LoopTime>,
    /// The screen log (stdout then stderr, each whole up to
    /// [`crate::codes::process::KEPT_LOG_BYTES`]), if the run directory was kept (`keep_dir`).
    pub log_path: Option<PathBuf>,
    /// Installed Debian package version, e.g. "3.8.0+repack1-9+b2".
    pub version: Option<String>,
}

impl LiggghtsRun {
    /// Total loop time of all runs (s).
    pub fn loop_seconds(&self) -> f64 {
        self.loop_times.iter().map(|t| t.seconds).sum()
    }
    /// Total time steps of all runs.
    pub fn steps(&self) -> u64 {
        self.loop_times.iter().map(|t| t.steps).sum()
    }
    /// LIGGGHTS wall time per step (s).
    pub fn seconds_per_step(&self) -> f64 {
        self.loop_seconds() / self.steps() as f64
    }
}

/// Runs `scene` from `placement` in LIGGGHTS and feeds the sample phase's frames, in time
/// order, to `sink` (z and vz converted back to the lab frame for a lab-frame scene). On an
/// error the sink may already have seen some frames: they are an incomplete run and must be
/// discarded.
pub fn run_scene(
    scene: &Scene,
    placement: &Placement,
    opts: &RunOptions,
    sink: &mut impl FrameSink,
) -> Result<LiggghtsRun, CodeError> {
    run_scene_with_progress(scene, placement, opts, sink, &mut |_| {})
}

/// [`run_scene`], telling `progress` the step the run has reached (counted from the start of
/// the settle phase) while LIGGGHTS runs, as its thermo lines and dump frames show it
/// ([`crate::codes::progress`]).
pub fn run_scene_with_progress(
    scene: &Scene,
    placement: &Placement,
    opts: &RunOptions,
    sink: &mut impl FrameSink,
    progress: &mut dyn FnMut(u64),
) -> Result<LiggghtsRun, CodeError> {
    super::emit::check_supported(scene)?;
    let binary = match &opts.binary {
        Some(path) => path.clone(),
        None => LIGGGHTS.locate()?,
    };
    let (dir, temp) = match &opts.keep_dir {
        Some(dir) => (dir.clone(), None),
        None => {
            let temp = crate::codes::shared::run_dir("bilayer-liggghts-")
                .map_err(|(tmp, e)| CodeError::io(&tmp, e))?;
            (temp.path().to_path_buf(), Some(temp))
        }
    };
    let removed_on_exit = temp
        .as_ref()
        .map(|t| crate::codes::process_group::remove_on_exit(t.path()));
    let result = run_in(scene, placement, opts, &binary, &dir, sink, progress);
    drop(removed_on_exit);
    match (result, temp) {
        (Ok(mut run), Some(_temp)) => {
            run.log_path = None;
            Ok(run)
        }
        (Ok(run), None) => Ok(run),
        // A run stopped by SIGINT or SIGTERM is no failure to look into: its temporary
        // directory goes with it.
        (Err(e), temp) => {
            if let Some(temp) = temp.filter(|_| !e.is_stopped()) {
                let _ = temp.keep();
            }
            Err(e)
        }
    }
}

fn run_in(
    scene: &Scene,
    placement: &Placement,
    opts: &RunOptions,
    binary: &Path,
    dir: &Path,
    sink: &mut impl FrameSink,
    progress: &mut dyn FnMut(u64),
) -> Result<LiggghtsRun, CodeError> {
    let deck = emit(scene, placement);
    write_deck(dir, &deck)?;
    // A dump left by an earlier run in a kept directory must never pass for this run's.
    let dump = dir.join(DUMP_FILE);
    if dump.exists() {
        std::fs::remove_file(&dump).map_err(|e| CodeError::io(&dump, e))?;
    }
    let mut watch = || {
        if let Some(step) = crate::codes::progress::liggghts_step(dir, SCREEN_LOG, DUMP_FILE) {
            progress(step);
        }
    };
    let bounds = OutputBounds::for_scene(scene);
    let output = launch(binary, dir, opts, bounds.max_run_bytes(), &mut watch)?;
    let deck_text = deck.file(DECK_INPUT).unwrap_or_default();
    check_output(&output, deck_text, dir)?;
    let log = output.log_path.display().to_string();
    let times = loop_times(output.stdout_lines());
    if times.is_empty() {
        return Err(CodeError::Incomplete {
            code: LIGGGHTS.name,
            status: output.status,
            detail: "its output has no \"Loop time\" line".into(),
            log,
        });
    }
    let frames = stream_frames(scene, &dump, &log, sink)?;
    Ok(LiggghtsRun {
        frames,
        loop_times: times,
        log_path: Some(output.log_path.clone()),
        version: debian_version(LIGGGHTS.debian_package),
    })
}

/// Runs `liggghts -in in.bilayer -echo screen` in `dir`, through `mpirun -np N` if N > 1,
/// stopped once it has written more than `max_bytes`. `watch` is called while it runs ([`crate::codes::process::ExternalCode::run_watched`]).
fn launch(
    binary: &Path,
    dir: &Path,
    opts: &RunOptions,
    max_bytes: u64,
    watch: &mut dyn FnMut(),
) -> Result<RunOutput, CodeError> {
    let liggghts_args = ["-in", DECK_INPUT, "-echo", "screen", "-log", "log.liggghts"];
    let limit = (opts.time_limit, max_bytes);
    if opts.np <= 1 {
        return Ok(LIGGGHTS.run_watched(binary, &liggghts_args, dir, limit, SCREEN_LOG, watch)?);
    }
    let mpirun = MPIRUN.locate()?;
    let np = opts.np.to_string();
    let binary = binary.display().to_string();
    // Open MPI refuses to run as root without this flag.
    let mut args = vec!["--allow-run-as-root", "-np", &np, &binary];
    args.extend(liggghts_args);
    Ok(LIGGGHTS.run_watched(&mpirun, &args, dir, limit, SCREEN_LOG, watch)?)
}

/// An `ERROR:` line (with the deck line it refers to, where it can be traced) or a failure
/// status is an error. The output is scanned streaming; what is quoted is made printable.
pub(super) fn check_output(
    output: &RunOutput,
    deck_text: &str,
    dir: &Path,
) -> Result<(), CodeError> {
    let log = output.log_path.display().to_string();
    if let Some(error) = deck_line_of_error(output.stdout_lines(), deck_text) {
        let at = match error.deck_line {
            Some((line_no, deck_line)) => format!(
                "\n  at {}:{line_no}: {}",
                dir.join(DECK_INPUT).display(),
                printable_line(&deck_line)
            ),
            None => " (not traced to a deck line)".to_string(),
        };
        return Err(CodeError::Rejected {
            code: LIGGGHTS.name,
            report: format!(
                "LIGGGHTS refused the deck: {}{at}",
                printable_line(&error.message)
            ),
            log,
        });
    }
    if output.status != Some(0) {
        let tail = output.last_lines(10);
        return Err(CodeError::Incomplete {
            code: LIGGGHTS.name,
            status: output.status,
            detail: format!("it printed no ERROR line; its last output was:\n{tail}\n"),
            log,
        });
    }
    Ok(())
}

/// Number of frames the sample phase writes: one at its start, then one every stride.
pub fn expected_frames(scene: &Scene) -> u64 {
    crate::codes::shared::expected_frames(scene)
}

fn stream_frames(
    scene: &Scene,
    dump: &Path,
    log: &str,
    sink: &mut impl FrameSink,
) -> Result<u64, CodeError> {
    let header = TrajectoryHeader::of(scene);
    let to_lab = scene.drive.frame == SceneFrame::Lab;
    let adjust = |frame: &mut Frame| {
        if to_lab {
            let (z_p, v_p) = plate_motion(scene, frame.time);
            frame.positions.iter_mut().for_each(|p| p[2] += z_p);
            frame.velocities.iter_mut().for_each(|v| v[2] += v_p);
        }
    };
    let bounds = OutputBounds::for_scene(scene);
    let got = if dump.exists() {
        read_dump(dump, &bounds, &header, scene.dt(), adjust, sink)?
    } else {
        0
    };
    let expected = bounds.frames;
    if got != expected {
        return Err(CodeError::WrongLength {
            path: dump.display().to_string(),
            unit: "frames",
            found: got,
            expected,
            detail: format!(" (log: {log})"),
        });
    }
    Ok(got)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A finished run that printed `stdout`, its output file in `dir`.
    fn output(dir: &tempfile::TempDir, stdout: &str, status: i32) -> RunOutput {
        let stdout_path = dir.path().join("screen.log.stdout");
        std::fs::write(&stdout_path, stdout).unwrap();
        RunOutput {
            status: Some(status),
            stdout_path,
            stderr_path: dir.path().join("screen.log.stderr"),
            wall_seconds: 0.1,
            log_path: PathBuf::from("/run/screen.log"),
        }
    }

    #[test]
    fn error_line_is_reported_with_the_deck_line() {
        let deck = "units si\nfix w all wall/gran zplanx 0\nrun 5\n";
        let dir = tempfile::tempdir().unwrap();
        let out = output(
            &dir,
            "units si\nfix w all wall/gran zplanx 0\nERROR: unknown primitive wall style (x.cpp:1)\n",
            1,
        );
        let err = check_output(&out, deck, Path::new("/run"))
            .unwrap_err()
            .to_string();
        assert!(err.contains("unknown primitive wall style"), "{err}");
        assert!(
            err.contains("/run/in.bilayer:2: fix w all wall/gran zplanx 0"),
            "{err}"
        );
        assert!(err.contains("/run/screen.log"), "{err}");
    }

    #[test]
    fn failure_status_without_error_line_is_an_error() {
        let dir = tempfile::tempdir().unwrap();
        let err = check_output(
            &output(&dir, "Segmentation fault\n", 139),
            "run 5\n",
            Path::new("/r"),
        )
        .unwrap_err();
        assert!(
            matches!(
                err,
                CodeError::Incomplete {
                    status: Some(139),
                    ..
                }
            ),
            "{err}"
        );
        assert!(err.to_string().contains("Segmentation fault"), "{err}");
        assert!(check_output(
            &output(&dir, "Loop time of 1 on 1 procs\n", 0),
            "",
            Path::new("/r")
        )
        .is_ok());
    }
}
