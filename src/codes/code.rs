//! The one interface every code (the native engine, LIGGGHTS, YADE) offers the rest of
//! bilayer: run a validated scene into a frame sink for a seed stream, list the input files it
//! generates, say its version and how many frames a run delivers, and find its binary.
//!
//! [`Code`] (the command-line selector) yields the implementation once, at the top of a job
//! ([`Code::sim`]); the hot loop stays generic inside each implementation (the native engine
//! picks its monomorphised specialisation in [`crate::dem::dispatch`]).

use crate::contact::impact::{ImpactOutcome, ImpactSetup};
use crate::ensemble::{Code, EnsembleError, RunRecord};
use crate::scene::Scene;
use crate::trajectory::FrameSink;
use crate::valid::ValidScene;
use std::path::{Path, PathBuf};

/// One impact a code cannot express, and why (e.g. an attractive normal force in YADE).
pub type NotExpressible = &'static str;

/// Why a code's impacts gave no outcomes.
#[derive(Debug, thiserror::Error)]
pub enum ImpactError {
    /// The native engine stopped on impact `index`.
    #[error("native impact {index}: {source}")]
    Native {
        /// Which impact (of the slice given).
        index: usize,
        /// Why.
        source: crate::dem::SimError,
    },
    /// LIGGGHTS failed on impact `index`.
    #[error("LIGGGHTS impact {index}: {source}")]
    Liggghts {
        /// Which impact (of the slice given).
        index: usize,
        /// Why.
        source: super::liggghts::LiggghtsError,
    },
    /// YADE failed (its impacts run in one process).
    #[error("YADE impacts: {0}")]
    Yade(super::yade::YadeError),
    /// An external code was asked for impacts without its binary.
    #[error("no {0} binary given")]
    NoBinary(&'static str),
}

/// What a code does with a scene.
pub trait SimCode: Sync {
    /// Which code this is.
    fn code(&self) -> Code;

    /// Runs member `k` (seed stream `k`) of `scene`'s ensemble into `sink`; `progress` is told
    /// the steps done so far. Everything the result depends on is the scene, the code (and
    /// its version) and `k`. On an error the sink may have seen some frames: they are an
    /// incomplete run and must be discarded.
    fn run(
        &self,
        scene: &ValidScene,
        k: u64,
        sink: &mut dyn FrameSink,
        progress: &mut dyn FnMut(u64),
    ) -> Result<RunRecord, EnsembleError>;

    /// The input files (name, text) the code is given for run `k` of `scene`, in emit order;
    /// None when the code generates none (the native engine).
    fn inputs(&self, scene: &Scene, k: u64)
        -> Result<Option<Vec<(String, String)>>, EnsembleError>;

    /// The version of the code: the Debian package of an external code, bilayer's own version
    /// for the native engine.
    fn version(&self) -> Option<String>;

    /// The frames one run of `scene` delivers: one at the start of the sample phase, then one
    /// per frame stride.
    fn expected_frames(&self, scene: &Scene) -> u64 {
        super::external::expected_frames(scene)
    }

    /// Runs each impact of `cases` (the validated scene it belongs to and its setup);
    /// `binary` is the external code's executable (unused by the native engine). One outcome
    /// per case, in order, or why the code cannot express that case.
    fn impacts(
        &self,
        binary: Option<&Path>,
        cases: &[(&ValidScene, ImpactSetup)],
    ) -> Result<Vec<Result<ImpactOutcome, NotExpressible>>, ImpactError>;

    /// Whether the code tests Coulomb's limit on the elastic shear force only (the dashpot is
    /// uncapped while sticking) rather than on the total tangential force, for `scene`.
    fn coulomb_on_elastic_part(&self, scene: &Scene) -> bool;

    /// The binary that would run, None for the native engine (it runs in process); an error
    /// says how to install or point to it.
    fn locate(&self) -> Result<Option<PathBuf>, super::process::ExternalError>;
}

impl Code {
    /// The implementation of this code.
    pub fn sim(self) -> &'static dyn SimCode {
        match self {
            Code::Native => &super::native::Native,
            Code::Liggghts => &super::external::Liggghts,
            Code::Yade => &super::external::Yade,
        }
    }
}
