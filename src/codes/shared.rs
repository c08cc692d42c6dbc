//! What the external codes (LIGGGHTS, YADE) share, written once: the run directory, the
//! wall-clock limit of a run, the frame count a run must deliver, writing their input files,
//! the text that is safe in their comments, and the checks of what they cannot express. Their
//! emit, run and parse steps live in `liggghts/` and `yade/`, their errors in
//! [`super::error`], their adapters to [`super::SimCode`] in [`super::external`].

use super::bounds::OutputBounds;
use super::error::CodeError;
use super::process::ExternalCode;
use crate::scene::{LowerBody, Scene};
use crate::trajectory::{Frame, FrameError, FrameSink, TrajectoryHeader};
use std::path::{Path, PathBuf};
use std::time::Duration;

impl ExternalCode {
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

    /// The lower layer's bodies (`lower_layer.body`) this code's input carries: every kind
    /// there is so far. Rigid dimers are LIGGGHTS `fix rigid` bodies and YADE clumps
    /// (`docs/dimers.md`, section 1). A kind added to [`LowerBody`] must be decided here, for
    /// both codes, before it compiles: emitted as spheres it would run another model than the
    /// scene states.
    /// Loose dimers are refused by both: LIGGGHTS has no one-sided bond and its `addforce`
    /// tether costs some 0.5 ms a step per dimer, and YADE's `PyRunner` tether (10-13 times
    /// slower than the spheres) is not written (docs/dimers.md 1.1-1.2).
    pub fn check_bodies(&self, scene: &Scene) -> Result<(), CodeError> {
        match scene.lower_layer.body {
            None | Some(LowerBody::RigidDimer { .. }) => Ok(()),
            Some(LowerBody::LooseDimer { .. }) => Err(self.unsupported(format!(
                "lower_layer.body = \"loose_dimer\": bilayer does not write {}'s tether \
                 (docs/dimers.md, section 1, says what it would cost); run the scene with the \
                 native code",
                self.name
            ))),
        }
    }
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

/// A sized wrapper for a `dyn FrameSink`, for APIs generic over the sink.
pub struct SinkRef<'a>(pub &'a mut dyn FrameSink);

impl FrameSink for SinkRef<'_> {
    fn frame(&mut self, header: &TrajectoryHeader, frame: &Frame) -> Result<(), FrameError> {
        self.0.frame(header, frame)
    }
}

/// Writes every input file (name, text) into `dir` (created if missing; not a link), each
/// atomically (temporary file, then rename), refusing a symbolic link at any of them.
pub fn write_inputs(dir: &Path, files: &[(String, String)]) -> Result<(), CodeError> {
    crate::files::ensure_dir(dir).map_err(|e| CodeError::io(dir, e))?;
    for (name, text) in files {
        let path = dir.join(name);
        crate::output::write_atomic(&path, text.as_bytes()).map_err(|e| CodeError::io(&path, e))?;
    }
    Ok(())
}

/// Scene text (a name or a description) made safe to write into a one-line comment of a
/// LIGGGHTS deck or a YADE script, whatever the scene holds (validation is not relied on).
///
/// Every character other than an ASCII letter, digit, space or one of `-_.,()/+` becomes `?`.
/// So no line break of any kind (`\n`, `\r`, form feed, U+2028, ...) can end the comment and
/// start a command (`shell ...` in LIGGGHTS, Python in YADE), no `&` can make LIGGGHTS join
/// the next line to the comment, no `coding:` or `coding=` can set a Python source encoding
/// on the script's first lines, and no quote, `$` or `#` reaches the text. Identity on every
/// valid scene name.
pub fn comment_safe(text: &str) -> String {
    text.chars()
        .map(|c| {
            if c.is_ascii_alphanumeric() || " -_.,()/+".contains(c) {
                c
            } else {
                '?'
            }
        })
        .collect()
}
