//! The native engine behind the [`SimCode`] interface.
//!
//! The engine itself stays in [`crate::dem`]: it is bilayer's own DEM (state, neighbours,
//! forces, integrator, step loop; the single-impact harness the contact tests use is
//! [`crate::impact::native`]), a subsystem of its own rather than a wrapper around a binary, and its modules are imported
//! directly by tests and benches. This adapter is all the code interface needs of it: run a
//! validated scene into a frame sink and refuse a run that overlapped beyond the scene's limit.

use super::code::{Capabilities, Code, NotExpressible, RunRecord, SimCode};
use super::error::{CodeError, EnsembleError, ImpactError};
use super::process::ExternalError;
use crate::dem::{self, NativeRun};
use crate::impact::setup::{ImpactOutcome, ImpactSetup};
use crate::scene::CoulombTest;
use crate::trajectory::{Frame, FrameError, FrameSink, TrajectoryHeader};
use crate::valid::ValidScene;

/// bilayer's own engine, run in process.
#[derive(Debug, Clone, Copy, Default)]
pub struct Native;

impl SimCode for Native {
    fn code(&self) -> Code {
        Code::Native
    }

    fn capabilities(&self) -> Capabilities {
        Capabilities {
            in_process: true,
            results_follow_the_commit: true,
            records_the_scheme: true,
            impacts_depend_on_phase: true,
        }
    }

    fn run(
        &self,
        scene: &ValidScene,
        k: u64,
        sink: &mut dyn FrameSink,
        progress: &mut dyn FnMut(u64),
    ) -> Result<RunRecord, EnsembleError> {
        let mut counted = Counted { sink, frames: 0 };
        let r: NativeRun =
            dem::run(scene, k, &mut counted, progress).map_err(|source| EnsembleError::Native {
                run: k,
                cause: source,
            })?;
        let limit = scene.contact.overlap_limit();
        if r.max_overlap_ratio.is_nan() || r.max_overlap_ratio > limit {
            return Err(EnsembleError::Overlap {
                run: k,
                ratio: r.max_overlap_ratio,
                limit,
                opted_in: scene.contact.max_overlap_ratio.is_some(),
            });
        }
        Ok(RunRecord {
            run: k,
            detail: r.specialisation,
            steps: r.steps,
            frames: counted.frames,
            wall_seconds: r.wall_seconds,
            max_overlap_ratio: Some(r.max_overlap_ratio),
        })
    }

    fn inputs(&self, _: &ValidScene, _: u64) -> Result<Option<Vec<(String, String)>>, CodeError> {
        Ok(None)
    }

    fn run_command(&self, _: &str) -> Option<String> {
        None
    }

    fn version(&self) -> Option<String> {
        Some(env!("CARGO_PKG_VERSION").to_string())
    }

    fn impacts(
        &self,
        cases: &[(&ValidScene, ImpactSetup)],
    ) -> Result<Vec<Result<ImpactOutcome, NotExpressible>>, ImpactError> {
        cases
            .iter()
            .enumerate()
            .map(|(index, (scene, setup))| {
                crate::impact::native::run_impact(scene, setup)
                    .map(Ok)
                    .map_err(|source| ImpactError::Native {
                        index,
                        cause: source,
                    })
            })
            .collect()
    }

    fn coulomb_on_elastic_part(&self, scene: &ValidScene) -> bool {
        scene.contact.coulomb_test == CoulombTest::ElasticPart
    }

    fn locate(&self) -> Result<Option<std::path::PathBuf>, ExternalError> {
        Ok(None)
    }
}

/// Counts the frames a sink took.
struct Counted<'a> {
    sink: &'a mut dyn FrameSink,
    frames: u64,
}

impl FrameSink for Counted<'_> {
    fn frame(&mut self, header: &TrajectoryHeader, frame: &Frame) -> Result<(), FrameError> {
        self.sink.frame(header, frame)?;
        self.frames += 1;
        Ok(())
    }
}
