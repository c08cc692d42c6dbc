//! What the external codes (LIGGGHTS, YADE) share, written once: the run directory, the
//! wall-clock limit of a run, the frame count a run must deliver, the one error type of their
//! emit, run and parse steps ([`CodeError`]), and their adapters to the [`SimCode`] interface
//! (emit, run, parse live in `liggghts/` and `yade/`).

use super::bounds::OutputBounds;
use super::code::{Code, EnsembleError, RunRecord};
use super::code::{ImpactError, NotExpressible, SimCode};
use super::process::ExternalError;
use super::{liggghts, yade};
use crate::contact::impact::{ImpactOutcome, ImpactSetup};
use crate::scene::{placement, NormalForceSetting, Scene};
use crate::trajectory::{Frame, FrameError, FrameSink, TrajectoryHeader};
use crate::valid::ValidScene;
use std::path::{Path, PathBuf};
use std::time::Duration;

/// Why an external code (LIGGGHTS or YADE) gave no usable result. Partial output is never
/// returned as a result. `code` is the code's human name (`LIGGGHTS`, `YADE`).
#[derive(Debug, thiserror::Error)]
pub enum CodeError {
    /// The binary is missing, could not start, or hit the time limit.
    #[error(transparent)]
    External(#[from] ExternalError),
    /// The scene asks for physics the code cannot express.
    #[error("{code} cannot run this scene: {message}")]
    Unsupported {
        /// The code.
        code: &'static str,
        /// What the code cannot do, and what to change.
        message: String,
    },
    /// A pair's contact constants cannot be expressed by the code's contact law.
    #[error("{code} cannot express contact.{pair}: {message}")]
    Pair {
        /// The code.
        code: &'static str,
        /// The scene field of the pair (e.g. "lower_plate").
        pair: &'static str,
        /// What does not fit.
        message: String,
    },
    /// A file of the run directory could not be written or read.
    #[error("{path}: {message}")]
    Io {
        /// The file or directory.
        path: String,
        /// The operating system's message.
        message: String,
    },
    /// The code refused its input: an `ERROR:` line of LIGGGHTS with the deck line it was
    /// executing, a Python exception of the YADE script with its traceback.
    #[error("{report}\n  full log: {log}")]
    Rejected {
        /// The code.
        code: &'static str,
        /// The code's own report, with the input line where known.
        report: String,
        /// The kept log.
        log: String,
    },
    /// The code ended without the sign of a completed run (a failure status without an error
    /// line, no "Loop time" line, no completion marker).
    #[error(
        "{code} did not complete the run ({}): {detail}; no statistics are taken from an \
         incomplete run; its log is {log}",
        exit_status(*.status)
    )]
    Incomplete {
        /// The code.
        code: &'static str,
        /// Exit status (None: killed by a signal).
        status: Option<i32>,
        /// What is missing, with the code's last output where it helps.
        detail: String,
        /// The kept log.
        log: String,
    },
    /// The output holds fewer (or more) records than the scene implies.
    #[error(
        "{path} holds {found} {unit}, the run should have written {expected}{detail}; the \
         output is short or corrupt and its statistics would be partial"
    )]
    WrongLength {
        /// The output file.
        path: String,
        /// What is counted ("frames", "data rows").
        unit: &'static str,
        /// Records found.
        found: u64,
        /// Records the scene implies.
        expected: u64,
        /// More context (how the count follows from the scene, the log).
        detail: String,
    },
    /// A LIGGGHTS dump is malformed (file:line and what is wrong).
    #[error(transparent)]
    Dump(#[from] super::liggghts::DumpError),
    /// A YADE frame file is malformed (file:line and what is wrong).
    #[error(transparent)]
    Frames(#[from] super::yade::ParseError),
    /// An impact run did not produce a complete collision.
    #[error("{code} impact of {pair}: {detail} (log: {log})")]
    Impact {
        /// The code.
        code: &'static str,
        /// The scene field of the pair (`lower_plate`, ...).
        pair: &'static str,
        /// What was wrong.
        detail: String,
        /// The kept log, if the run got that far.
        log: String,
    },
}

impl CodeError {
    /// Whether the run was ended because bilayer is stopping (SIGINT or SIGTERM under
    /// [`super::process_group::keep_finished_runs`]): no result and no failure.
    pub fn is_stopped(&self) -> bool {
        matches!(self, CodeError::External(ExternalError::Stopped { .. }))
    }

    /// An I/O error on `path`.
    pub(crate) fn io(path: &Path, e: std::io::Error) -> CodeError {
        CodeError::Io {
            path: path.display().to_string(),
            message: e.to_string(),
        }
    }
}

impl super::process::ExternalCode {
    /// The error of a scene this code cannot run: `message` says what, and what to change.
    pub fn unsupported(&self, message: impl Into<String>) -> CodeError {
        CodeError::Unsupported {
            code: self.name,
            message: message.into(),
        }
    }

    /// Refuses a native-only scheme: LIGGGHTS and YADE integrate plain velocity Verlet with
    /// the physical coefficients whatever `time.integrator` says, so a scene asking for another
    /// scheme would run something else than it states.
    pub fn check_integrator(&self, scene: &Scene) -> Result<(), CodeError> {
        match scene.time.integrator {
            crate::scene::Integrator::VelocityVerlet => Ok(()),
            other => Err(self.unsupported(format!(
                "time.integrator = \"{}\": {} integrates plain velocity Verlet with the physical \
                 coefficients; the other schemes are the native engine's alone; use \
                 \"velocity_verlet\"",
                other.name(),
                self.name
            ))),
        }
    }
}

/// "exit status N", or "killed by a signal" for None.
fn exit_status(status: Option<i32>) -> String {
    status.map_or_else(
        || "killed by a signal".to_string(),
        |s| format!("exit status {s}"),
    )
}

/// Number of frames the sample phase writes: one at its start, then one every frame stride.
pub fn expected_frames(scene: &Scene) -> u64 {
    OutputBounds::for_scene(scene).frames
}

/// A fresh temporary run directory `<tmp>/<prefix>XXXX`; an error names the temp directory.
pub fn run_dir(prefix: &str) -> Result<tempfile::TempDir, (PathBuf, std::io::Error)> {
    tempfile::Builder::new()
        .prefix(prefix)
        .tempdir()
        .map_err(|e| (std::env::temp_dir(), e))
}

/// A wall-clock limit for an external run: an hour, or `seconds_per_step` (s, some 30 times
/// the code's measured cost here) times the run's steps if that is longer.
pub fn time_limit(scene: &Scene, seconds_per_step: f64) -> Duration {
    Duration::from_secs_f64((crate::dem::total_steps(scene) as f64 * seconds_per_step).max(3600.0))
}

/// LIGGGHTS 3.8 (Debian package `liggghts`).
#[derive(Debug, Clone, Copy, Default)]
pub struct Liggghts;

/// YADE 2023 (Debian package `yade`).
#[derive(Debug, Clone, Copy, Default)]
pub struct Yade;

impl SimCode for Liggghts {
    fn code(&self) -> Code {
        Code::Liggghts
    }

    fn run(
        &self,
        scene: &ValidScene,
        k: u64,
        sink: &mut dyn FrameSink,
        progress: &mut dyn FnMut(u64),
    ) -> Result<RunRecord, EnsembleError> {
        let placement = placement::place(scene, k);
        let opts = liggghts::RunOptions {
            time_limit: time_limit(scene, 1e-4),
            ..liggghts::RunOptions::default()
        };
        let r = liggghts::run_scene_with_progress(
            scene,
            &placement,
            &opts,
            &mut SinkRef(sink),
            progress,
        )
        .map_err(|source| EnsembleError::External {
            code: liggghts::LIGGGHTS.name,
            run: k,
            cause: source,
        })?;
        progress(r.steps());
        Ok(RunRecord {
            run: k,
            detail: format!("LIGGGHTS {}", r.version.clone().unwrap_or_default()),
            steps: r.steps(),
            frames: r.frames,
            wall_seconds: r.loop_seconds(),
            max_overlap_ratio: None,
        })
    }

    fn inputs(
        &self,
        scene: &Scene,
        k: u64,
    ) -> Result<Option<Vec<(String, String)>>, EnsembleError> {
        Ok(Some(
            liggghts::emit(scene, &placement::place(scene, k)).files,
        ))
    }

    fn version(&self) -> Option<String> {
        super::process::debian_version(liggghts::LIGGGHTS.debian_package)
    }

    fn impacts(
        &self,
        binary: Option<&Path>,
        cases: &[(&ValidScene, ImpactSetup)],
    ) -> Result<Vec<Result<ImpactOutcome, NotExpressible>>, ImpactError> {
        let binary = binary.ok_or(ImpactError::NoBinary("LIGGGHTS"))?;
        cases
            .iter()
            .enumerate()
            .map(|(index, (_, setup))| {
                liggghts::run_impact(binary, setup)
                    .map(Ok)
                    .map_err(|source| ImpactError::Liggghts {
                        index,
                        cause: source,
                    })
            })
            .collect()
    }

    /// LIGGGHTS's `tangential history` model caps the elastic part only.
    fn coulomb_on_elastic_part(&self, _: &Scene) -> bool {
        true
    }

    fn locate(&self) -> Result<Option<PathBuf>, ExternalError> {
        liggghts::LIGGGHTS.locate().map(Some)
    }
}

impl SimCode for Yade {
    fn code(&self) -> Code {
        Code::Yade
    }

    fn run(
        &self,
        scene: &ValidScene,
        k: u64,
        sink: &mut dyn FrameSink,
        progress: &mut dyn FnMut(u64),
    ) -> Result<RunRecord, EnsembleError> {
        let placement = placement::place(scene, k);
        let opts = yade::RunOptions {
            binary: None,
            time_limit: time_limit(scene, 1e-3),
            keep_dir: false,
        };
        let r =
            yade::run_scene_with_progress(scene, &placement, &opts, &mut SinkRef(sink), progress)
                .map_err(|source| EnsembleError::External {
                code: yade::YADE.name,
                run: k,
                cause: source,
            })?;
        progress(r.total_steps);
        Ok(RunRecord {
            run: k,
            detail: format!("YADE {}", r.version.clone().unwrap_or_default()),
            steps: r.total_steps,
            frames: r.frames,
            wall_seconds: r.total_wall_seconds,
            max_overlap_ratio: None,
        })
    }

    fn inputs(
        &self,
        scene: &Scene,
        k: u64,
    ) -> Result<Option<Vec<(String, String)>>, EnsembleError> {
        yade::emit(scene, &placement::place(scene, k))
            .map(|script| Some(script.files))
            .map_err(|source| EnsembleError::External {
                code: yade::YADE.name,
                run: k,
                cause: source,
            })
    }

    fn version(&self) -> Option<String> {
        super::process::debian_version(yade::YADE.debian_package)
    }

    /// YADE's law always clips the normal force: attractive-setting impacts are not run. The
    /// others run in one YADE process.
    fn impacts(
        &self,
        binary: Option<&Path>,
        cases: &[(&ValidScene, ImpactSetup)],
    ) -> Result<Vec<Result<ImpactOutcome, NotExpressible>>, ImpactError> {
        let binary = binary.ok_or(ImpactError::NoBinary("YADE"))?;
        let runnable: Vec<ImpactSetup> = cases
            .iter()
            .map(|(_, setup)| *setup)
            .filter(|setup| setup.setting == NormalForceSetting::Clipped)
            .collect();
        let mut done = yade::run_impacts(binary, &runnable)
            .map_err(ImpactError::Yade)?
            .into_iter();
        Ok(cases
            .iter()
            .map(|(_, setup)| match setup.setting {
                NormalForceSetting::Clipped => {
                    Ok(done.next().expect("one result per setup").outcome)
                }
                NormalForceSetting::Attractive => {
                    Err("YADE's ViscElPhys law always clips the normal force")
                }
            })
            .collect())
    }

    /// `Law2_ScGeom_ViscElPhys_Basic` caps the elastic part only.
    fn coulomb_on_elastic_part(&self, _: &Scene) -> bool {
        true
    }

    fn locate(&self) -> Result<Option<PathBuf>, ExternalError> {
        yade::YADE.locate().map(Some)
    }
}

/// A sized wrapper for a `dyn FrameSink`, for APIs generic over the sink.
pub struct SinkRef<'a>(pub &'a mut dyn FrameSink);

impl FrameSink for SinkRef<'_> {
    fn frame(&mut self, header: &TrajectoryHeader, frame: &Frame) -> Result<(), FrameError> {
        self.0.frame(header, frame)
    }
}
