//! How long, and over how many runs, each stored reference is simulated.
//!
//! Every reference is an ensemble of [`REFERENCE_RUNS`] = 8 independent runs: its error bars are
//! then the runs' scatter with 7 degrees of freedom (`crate::stats::plateau`), which holds
//! whatever the correlation times (s52's and ph's lower layers settle into run-dependent
//! structures that a blocking curve of one or two runs does not resolve). Measured costs on the
//! development machine, wall seconds per simulated second on one free core: native ~0.75 (s46,
//! ~1.8 for ph), LIGGGHTS ~4, YADE ~18 (s46) to ~100 (ph); each run adds the scene's settle and
//! transient time (3 s for s46/s52, 1.5 s for ph/fz). So native 8 x 12 s costs ~2-5 min per
//! scene, LIGGGHTS 8 x 12 s ~8 min, YADE 8 x 6 s ~22 min (s46) to ~100 min (ph).
//!
//! The committed LIGGGHTS and YADE references were made before this plan (2 x 12 s, 1 x 24 s,
//! 1 x 1-2 s): `cargo test` re-quotes them by today's rules and reports which of their groups
//! it cannot judge; `bilayer reference regenerate --code liggghts` / `--code yade` with these
//! plans replaces them.

use crate::ensemble::Code;

/// The presets that have stored references.
pub const PRESETS: [&str; 4] = ["s46", "s52", "ph", "fz"];

/// Recorded duration and number of runs of one reference.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Plan {
    /// Recorded (sample) time per run (s, simulated); settle and transient are the scene's.
    pub sample_s: f64,
    /// Independent runs (seed streams 0..runs).
    pub runs: u64,
}

/// Independent runs of every reference.
pub const REFERENCE_RUNS: u64 = 8;

/// The plan for the reference of `scene` (a preset name) with `code`.
pub fn default_plan(_scene: &str, code: Code) -> Plan {
    Plan {
        sample_s: match code {
            Code::Native | Code::Liggghts => 12.0,
            Code::Yade => 6.0,
        },
        runs: REFERENCE_RUNS,
    }
}
