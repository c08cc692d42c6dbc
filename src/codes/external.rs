//! LIGGGHTS and YADE behind the [`SimCode`] interface: each adapter runs its code's emit, run
//! and parse steps (in `liggghts/` and `yade/`) and locates its own binary, for runs and
//! impacts alike ([`liggghts::LIGGGHTS`], [`yade::YADE`]). What the two share is in
//! [`super::shared`].

use super::code::{Capabilities, Code, NotExpressible, RunRecord, SimCode};
use super::error::{CodeError, EnsembleError, ImpactError};
use super::process::ExternalError;
use super::shared::{time_limit, SinkRef};
use super::{liggghts, yade};
use crate::impact::setup::{ImpactOutcome, ImpactSetup};
use crate::scene::{placement, NormalForceSetting};
use crate::trajectory::FrameSink;
use crate::valid::ValidScene;
use std::path::PathBuf;

/// LIGGGHTS's capabilities: its harness always starts an impact's contact mid-step.
const LIGGGHTS_CAN: Capabilities = Capabilities {
    in_process: false,
    results_follow_the_commit: false,
    records_the_scheme: false,
    impacts_depend_on_phase: false,
};

/// YADE's capabilities.
const YADE_CAN: Capabilities = Capabilities {
    impacts_depend_on_phase: true,
    ..LIGGGHTS_CAN
};

/// An error of `code`'s impacts (`index`: the impact, None for all of them).
fn impact_error(code: &'static str, index: Option<usize>, cause: CodeError) -> ImpactError {
    ImpactError::External { code, index, cause }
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

    fn capabilities(&self) -> Capabilities {
        LIGGGHTS_CAN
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

    /// The deck of run `k`; a scene LIGGGHTS cannot express is refused
    /// ([`liggghts::check_supported`]).
    fn inputs(
        &self,
        scene: &ValidScene,
        k: u64,
    ) -> Result<Option<Vec<(String, String)>>, CodeError> {
        liggghts::check_supported(scene)?;
        Ok(Some(
            liggghts::emit(scene, &placement::place(scene, k)).files,
        ))
    }

    fn run_command(&self, entry_point: &str) -> Option<String> {
        Some(format!(
            "{} -in {entry_point}",
            liggghts::LIGGGHTS.executable
        ))
    }

    fn version(&self) -> Option<String> {
        super::process::debian_version(liggghts::LIGGGHTS.debian_package)
    }

    fn impacts(
        &self,
        cases: &[(&ValidScene, ImpactSetup)],
    ) -> Result<Vec<Result<ImpactOutcome, NotExpressible>>, ImpactError> {
        let name = liggghts::LIGGGHTS.name;
        let binary = liggghts::LIGGGHTS
            .locate()
            .map_err(|e| impact_error(name, None, e.into()))?;
        cases
            .iter()
            .enumerate()
            .map(|(index, (_, setup))| {
                liggghts::run_impact(&binary, setup)
                    .map(Ok)
                    .map_err(|source| impact_error(name, Some(index), source))
            })
            .collect()
    }

    /// LIGGGHTS's `tangential history` model caps the elastic part only.
    fn coulomb_on_elastic_part(&self, _: &ValidScene) -> bool {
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

    fn capabilities(&self) -> Capabilities {
        YADE_CAN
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
        scene: &ValidScene,
        k: u64,
    ) -> Result<Option<Vec<(String, String)>>, CodeError> {
        yade::emit(scene, &placement::place(scene, k)).map(|script| Some(script.files))
    }

    fn run_command(&self, entry_point: &str) -> Option<String> {
        Some(format!("{} -n -j1 -x {entry_point}", yade::YADE.executable))
    }

    fn version(&self) -> Option<String> {
        super::process::debian_version(yade::YADE.debian_package)
    }

    /// YADE's law always clips the normal force: attractive-setting impacts are not run. The
    /// others run in one YADE process.
    fn impacts(
        &self,
        cases: &[(&ValidScene, ImpactSetup)],
    ) -> Result<Vec<Result<ImpactOutcome, NotExpressible>>, ImpactError> {
        let all_failed = |cause| impact_error(yade::YADE.name, None, cause);
        let binary = yade::YADE.locate().map_err(|e| all_failed(e.into()))?;
        let runnable: Vec<ImpactSetup> = cases
            .iter()
            .map(|(_, setup)| *setup)
            .filter(|setup| setup.setting == NormalForceSetting::Clipped)
            .collect();
        let mut done = yade::run_impacts(&binary, &runnable)
            .map_err(all_failed)?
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
    fn coulomb_on_elastic_part(&self, _: &ValidScene) -> bool {
        true
    }

    fn locate(&self) -> Result<Option<PathBuf>, ExternalError> {
        yade::YADE.locate().map(Some)
    }
}
