//! LIGGGHTS 3.8.0: deck generation, running the Debian binary, dump parsing.
//!
//! The pipeline is `emit` (Scene + Placement -> [`Deck`], pure text) -> `run` (the binary in a
//! directory, time-limited, log kept) -> `parse` (`dump custom` text -> trajectory frames).
//! `impact` runs the single-contact benchmark of [`crate::impact::setup`] in LIGGGHTS;
//! `materials` maps the scene's contact table onto LIGGGHTS atom types and documents exactly
//! which force law LIGGGHTS applies.

mod emit;
mod impact;
mod log;
pub mod materials;
mod parse;
mod run;

/// LIGGGHTS's errors are the external codes' one [`CodeError`](crate::codes::error::CodeError).
pub use crate::codes::error::CodeError as LiggghtsError;
pub use emit::{
    check_supported, emit, plate_motion, write_deck, Deck, DATA_FILE, DECK_INPUT, DUMP_FILE,
    MAX_RUN_STEPS,
};
pub use impact::run_impact;
pub use log::{deck_line_of_error, loop_times, DeckError, LoopTime};
pub use parse::{read_dump, DumpError, DumpErrorKind, DumpFrame, DumpReader};
pub use run::{
    expected_frames, run_scene, run_scene_with_progress, LiggghtsRun, RunOptions, SCREEN_LOG,
};

use super::process::ExternalCode;

/// The LIGGGHTS binary: `liggghts` on PATH, or `$BILAYER_LIGGGHTS`.
pub const LIGGGHTS: ExternalCode = ExternalCode {
    name: "LIGGGHTS",
    executable: "liggghts",
    override_var: "BILAYER_LIGGGHTS",
    debian_package: "liggghts",
};

/// The MPI launcher used when a run asks for more than one process (Open MPI's `mpirun`).
pub const MPIRUN: ExternalCode = ExternalCode {
    name: "mpirun",
    executable: "mpirun",
    override_var: "BILAYER_MPIRUN",
    debian_package: "openmpi-bin",
};
