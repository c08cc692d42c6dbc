//! The one interface every code (the native engine, LIGGGHTS, YADE) offers the rest of
//! bilayer: run a validated scene into a frame sink for a seed stream, list the input files it
//! generates, say its version, what it can do and how many frames a run delivers, run impacts,
//! and find its binary.
//!
//! [`Code`] (the command-line selector) yields the implementation once, at the top of a job
//! ([`Code::sim`], in `select.rs`); the hot loop stays generic inside each
//! implementation (the native engine picks its monomorphised specialisation in
//! [`crate::dem::dispatch`]). Nothing outside `codes/` decides anything by matching on the
//! code: it asks the implementation.

use super::bounds::OutputBounds;
use super::error::{CodeError, EnsembleError, ImpactError};
use super::process::ExternalError;
use crate::impact::setup::{ImpactOutcome, ImpactSetup};
use crate::trajectory::FrameSink;
use crate::valid::ValidScene;
use serde::{Deserialize, Serialize};
use std::path::PathBuf;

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

/// One impact a code cannot express, and why (e.g. an attractive normal force in YADE).
pub type NotExpressible = &'static str;

/// What a code is and can do, for the callers that treat codes differently.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Capabilities {
    /// Runs inside bilayer's own process (the native engine): on a stop signal its runs in
    /// progress finish; an external code's processes are ended instead
    /// ([`super::process_group::keep_finished_runs`]).
    pub in_process: bool,
    /// Its results are those of one git commit of bilayer (the native engine): runs added to a
    /// stored reference must come from the same clean commit.
    pub results_follow_the_commit: bool,
    /// Its run records name the native scheme (`crate::dem::scheme_name`) as the second
    /// `/`-field of their detail: a stored run of another scheme does not describe the scene,
    /// even where the scene's text is unchanged (the free-flight default changed on
    /// 2026-12-22, `crate::scene::FreeFlight`).
    pub records_the_scheme: bool,
    /// Its impacts depend on where in a step the contact starts, so a sweep runs them at
    /// several contact phases (LIGGGHTS's harness always starts the contact mid-step: one
    /// phase suffices).
    pub impacts_depend_on_phase: bool,
}

/// What a code does with a scene.
pub trait SimCode: Sync {
    /// Which code this is.
    fn code(&self) -> Code;

    /// What the code is and can do.
    fn capabilities(&self) -> Capabilities;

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

    /// The input files (name, text) the code is given for run `k` of `scene`, in emit order
    /// (the entry point first); None when the code generates none (the native engine). A
    /// scene the code cannot express is an error saying what to change.
    fn inputs(
        &self,
        scene: &ValidScene,
        k: u64,
    ) -> Result<Option<Vec<(String, String)>>, CodeError>;

    /// The command that runs the inputs by hand, in the directory they were written to, given
    /// the entry point (the first of [`SimCode::inputs`]); None for the native engine.
    fn run_command(&self, entry_point: &str) -> Option<String>;

    /// The version of the code: the Debian package of an external code, bilayer's own version
    /// for the native engine.
    fn version(&self) -> Option<String>;

    /// The frames one run of `scene` delivers: one at the start of the sample phase, then one
    /// per frame stride.
    fn expected_frames(&self, scene: &ValidScene) -> u64 {
        OutputBounds::for_scene(scene).frames
    }

    /// Runs each impact of `cases` (the validated scene it belongs to and its setup), with the
    /// code's own binary ([`SimCode::locate`]). One outcome per case, in order, or why the
    /// code cannot express that case.
    fn impacts(
        &self,
        cases: &[(&ValidScene, ImpactSetup)],
    ) -> Result<Vec<Result<ImpactOutcome, NotExpressible>>, ImpactError>;

    /// Whether the code tests Coulomb's limit on the elastic shear force only (the dashpot is
    /// uncapped while sticking) rather than on the total tangential force, for `scene`.
    fn coulomb_on_elastic_part(&self, scene: &ValidScene) -> bool;

    /// The binary that would run, None for the native engine (it runs in process); an error
    /// says how to install or point to it. Each implementation owns where its binary comes
    /// from.
    fn locate(&self) -> Result<Option<PathBuf>, ExternalError>;
}
