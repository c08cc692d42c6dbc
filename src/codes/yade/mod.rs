//! YADE 2023.02a: script generation ([`emit`]), running the Debian binary headless ([`run`]),
//! reading its recorded frames ([`parse`]), and the binary-impact benchmark ([`impact`]).
//!
//! The per-pair contact constants YADE is handed are derived in [`pairs`] from the same
//! [`crate::contact::ContactTable`] every code uses, inverted through YADE's own formulas so the
//! stiffness and damping YADE computes equal ours.

pub mod emit;
pub mod impact;

pub mod pairs;
pub mod parse;
pub mod run;

/// YADE's errors are the external codes' one [`CodeError`](crate::codes::error::CodeError).
pub use crate::codes::error::CodeError as YadeError;
pub use emit::{emit, write_script, Script};
pub use impact::{run_impact, run_impacts, YadeImpact, YadePhys};

pub use parse::{parse_frames, ParseError};
pub use run::{run_scene, run_scene_with_progress, RunOptions, YadeRun};

use crate::codes::process::ExternalCode;

/// YADE as the Debian package `yade` installs it; `BILAYER_YADE` overrides the binary.
pub const YADE: ExternalCode = ExternalCode {
    name: "YADE",
    executable: "yade",
    override_var: "BILAYER_YADE",
    debian_package: "yade",
};
