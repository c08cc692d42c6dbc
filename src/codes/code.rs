//! The one interface every code (the native engine, LIGGGHTS, YADE) offers the rest of
//! bilayer: run a validated scene into a frame sink for a seed stream, list the input files it
//! generates, say its version and how many frames a run delivers, and find its binary.
//!
//! [`Code`] (the command-line selector) yields the implementation once, at the top of a job
//! ([`Code::sim`]); the hot loop stays generic inside each implementation (the native engine
//! picks its monomorphised specialisation in [`crate::dem::dispatch`]).

use super::external::CodeError;
use crate::contact::impact::{ImpactOutcome, ImpactSetup};
use crate::dem::SimError;
use crate::scene::Scene;
use crate::trajectory::FrameSink;
use crate::valid::ValidScene;
use serde::{Deserialize, Serialize};
use std::path::{Path, PathBuf};

/// The codes a scene can be run with.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, clap::ValueEnum)]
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
    /// Every code, in command-line order.
    pub const ALL: [Code; 3] = [Code::Native, Code::Liggghts, Code::Yade];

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
    #[error("native run {run}: {cause}")]
    /// The native engine stopped.
    Native {
        /// Seed stream of the run.
        run: u64,
        /// Why.
        cause: SimError,
    },
    #[error("{code} run {run}: {cause}")]
    /// An external code (LIGGGHTS, YADE) gave no usable output.
    External {
        /// The code's human name.
        code: &'static str,
        /// Seed stream of the run.
        run: u64,
        /// Why.
        cause: CodeError,
    },
    #[error(
        "native run {run}: the largest overlap, {:.1} % of the smaller radius, exceeds the \
         limit of {:.1} % (contact.max_overlap_ratio{}): the springs are too soft for the hard \
         spheres the scene describes. Lower contact.collision_time (the overlap falls in \
         proportion), or accept the overlap by setting contact.max_overlap_ratio (overlap / \
         smaller radius, below 0.5) above {:.3}",
        100.0 * ratio, 100.0 * limit, if *opted_in { "" } else { ", default" }, ratio
    )]
    /// A native run overlapped beyond the scene's limit ([`crate::scene::ContactSpec::overlap_limit`]).
    Overlap {
        /// Seed stream of the run.
        run: u64,
        /// The largest overlap / smaller radius measured.
        ratio: f64,
        /// The limit.
        limit: f64,
        /// Whether the scene set the limit itself.
        opted_in: bool,
    },
    #[error("stopped (SIGINT or SIGTERM) before any of the {runs} runs finished: no results")]
    /// Stopped before the first run finished ([`crate::ensemble::run_until`]).
    Stopped {
        /// Runs asked for.
        runs: u64,
    },
    #[error("an ensemble of {runs} runs was asked for (--runs); it needs 1 to {MAX_RUNS}")]
    /// Zero runs, or more than [`MAX_RUNS`].
    Runs {
        /// The number asked for.
        runs: u64,
    },
}

impl EnsembleError {
    /// Whether the run was ended because bilayer is stopping (an external code under
    /// [`crate::codes::process_group::keep_finished_runs`]): an unfinished run, not a failure.
    pub fn is_stopped(&self) -> bool {
        matches!(self, EnsembleError::External { cause: source, .. } if source.is_stopped())
    }
}

/// What one run of the ensemble reports about itself.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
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

/// Most runs of one ensemble: 10000. Runs are merged as they finish, so memory no longer
/// grows by a recorder (~3 MB) per run; what does grow is the per-run record and the moments
/// each run keeps for the seed scatter (~2 kB per run, 20 MB at the bound). Beyond it an
/// ensemble is a mistake rather than a measurement: 10000 runs of s46 are a week of one core.
pub const MAX_RUNS: u64 = 10_000;

/// One impact a code cannot express, and why (e.g. an attractive normal force in YADE).
pub type NotExpressible = &'static str;

/// Why a code's impacts gave no outcomes.
#[derive(Debug, thiserror::Error)]
pub enum ImpactError {
    /// The native engine stopped on impact `index`.
    #[error("native impact {index}: {cause}")]
    Native {
        /// Which impact (of the slice given).
        index: usize,
        /// Why.
        cause: crate::dem::SimError,
    },
    /// LIGGGHTS failed on impact `index`.
    #[error("LIGGGHTS impact {index}: {cause}")]
    Liggghts {
        /// Which impact (of the slice given).
        index: usize,
        /// Why.
        cause: super::liggghts::LiggghtsError,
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
