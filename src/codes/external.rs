//! What the external codes (LIGGGHTS, YADE) share, written once: the run directory, the
//! wall-clock limit of a run, the frame count a run must deliver, and their adapters to the
//! [`SimCode`] interface (emit, run, parse live in `liggghts/` and `yade/`).

use super::bounds::OutputBounds;
use super::code::{ImpactError, NotExpressible, SimCode};
use super::{liggghts, yade};
use crate::contact::impact::{ImpactOutcome, ImpactSetup};
use crate::ensemble::{Code, EnsembleError, RunRecord};
use crate::scene::{placement, NormalForceSetting, Scene, ValidScene};
use crate::trajectory::{Frame, FrameError, FrameSink, TrajectoryHeader};
use std::path::{Path, PathBuf};
use std::time::Duration;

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
        let r = liggghts::run_scene(scene, &placement, &opts, &mut SinkRef(sink))
            .map_err(|source| EnsembleError::Liggghts { run: k, source })?;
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
                    .map_err(|source| ImpactError::Liggghts { index, source })
            })
            .collect()
    }

    /// LIGGGHTS's `tangential history` model caps the elastic part only.
    fn coulomb_on_elastic_part(&self, _: &Scene) -> bool {
        true
    }

    fn locate(&self) -> Result<Option<PathBuf>, super::process::ExternalError> {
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
        let r = yade::run_scene(scene, &placement, &opts, &mut SinkRef(sink))
            .map_err(|source| EnsembleError::Yade { run: k, source })?;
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
            .map_err(|source| EnsembleError::Yade { run: k, source })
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

    fn locate(&self) -> Result<Option<PathBuf>, super::process::ExternalError> {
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
