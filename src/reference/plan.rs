//! How long, and over how many runs, each stored reference is simulated.
//!
//! The budget is about 45 minutes of wall time on one core for all twelve references, at the
//! measured costs on the development machine: native ~0.75 wall-s per simulated second (s46,
//! ~1.8 for ph), LIGGGHTS ~4, YADE ~40 (s46) to ~100 (ph). The blocking error needs 16 blocks
//! of 10 tau_int, and tau_int is about 40 camera frames (0.04 s) for the tracer on s46, so a
//! reliable error bar needs some 9 s of recorded time in total. Native and LIGGGHTS get 24 s.
//! YADE gets a few seconds (the machine was shared by four developers while the references
//! were made, a quarter of a core each): its groups report "no error bar", which every
//! comparison with them then says, until someone regenerates them longer
//! (`bilayer reference regenerate --code yade --duration 10`, about 8 minutes per scene on
//! a free core).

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

/// The plan used for the committed reference of `scene` (a preset name) with `code`.
pub fn default_plan(scene: &str, code: Code) -> Plan {
    match (code, scene) {
        // One run, twice as long: when these were stored, runs of a hexagonal preset started
        // identically (fixed since: runs >= 1 start the tracer at a random point), so a second
        // run would have duplicated the first. The next regeneration may use 2 x 12 s.
        (Code::Native | Code::Liggghts, "ph" | "fz") => Plan {
            sample_s: 24.0,
            runs: 1,
        },
        (Code::Native | Code::Liggghts, _) => Plan {
            sample_s: 12.0,
            runs: 2,
        },
        // YADE costs ~18 wall s per simulated s on s46 (one free core): 2 x 12 s take ~9 min.
        (Code::Yade, "s46" | "s52") => Plan {
            sample_s: 12.0,
            runs: 2,
        },
        (Code::Yade, "ph") => Plan {
            sample_s: 1.0,
            runs: 1,
        },
        (Code::Yade, _) => Plan {
            sample_s: 2.0,
            runs: 1,
        },
    }
}
