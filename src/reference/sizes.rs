//! How long, and over how many runs, each stored reference is simulated: its size, as the
//! plans of `reference/plans.toml` give it (the job plan that runs it is `job_plan.rs`).
//!
//! Every reference is an ensemble of independent runs: its error bars are then the runs'
//! scatter with runs - 1 degrees of freedom (`crate::stats::plateau`), which holds whatever the
//! correlation times. The error of an ensemble falls as 1/sqrt(runs x sample_s), so a plan is
//! sized from the error a stored reference quoted to meet the targets of the same file
//! (`bilayer reference index` says which stored references meet them). The errors measured
//! and the costs that sized the plans are in `docs/reference-plans.md`.

use super::plans_file::plans;
use crate::codes::Code;

/// The presets that have stored references.
pub const PRESETS: [&str; 4] = ["s46", "s52", "ph", "fz"];

/// Recorded duration and number of runs of one reference.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ReferenceSize {
    /// Recorded (sample) time per run (s, simulated); settle and transient are the scene's.
    pub sample_s: f64,
    /// Independent runs (seed streams 0..runs).
    pub runs: u64,
}

/// The size of the reference of `scene` (a preset name; any other scene gets the `[default]`
/// table's) with `code`, from its plan in `reference/plans.toml` ([`super::plans`]). A plan that grows
/// reuses the stored runs with `reference regenerate --extend` ([`super::earlier_runs`]) when
/// the stored reference has its accumulators and run records and, for native, the same clean
/// commit.
pub fn default_size(scene: &str, code: Code) -> ReferenceSize {
    let entry = plans().entry(scene, code);
    ReferenceSize {
        sample_s: entry.sample_s,
        runs: entry.runs,
    }
}
