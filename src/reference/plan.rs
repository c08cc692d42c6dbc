//! How long, and over how many runs, each stored reference is simulated.
//!
//! Every reference is an ensemble of independent runs: its error bars are then the runs'
//! scatter with runs - 1 degrees of freedom (`crate::stats::plateau`), which holds whatever the
//! correlation times (s52's and ph's lower layers settle into run-dependent structures that a
//! blocking curve of one or two runs does not resolve). The plans are sized for the targets of
//! paper-grade references (the paper quotes F to +-1 %): standard error of the tracer's
//! full-cell F <= 0.03 and of the lower layer's <v^2> <= 1 % (s52: 3 %) for native and
//! LIGGGHTS, tracer F <= 0.06 for YADE. Measured at 8 x 12 s: s46 tracer F +- 0.037 (native),
//! +- 0.054 (LIGGGHTS); the error falls as 1/sqrt(total sampled time), so 16 x 24 s gives
//! ~0.019 and ~0.027. YADE s46 at 8 x 6 s gave +- 0.083, so 8 x 12 s gives ~0.059.
//!
//! Costs on the development machine, wall seconds per simulated second on one free core:
//! native ~0.75 (s46, ~1.8 for ph), LIGGGHTS ~4, YADE ~18 (s46) to ~100 (ph); each run adds
//! the scene's settle and transient time (3 s for s46/s52, 1.5 s for ph/fz). So, on 2 cores:
//! native 16 x 24 s ~2.5-6 min per scene, LIGGGHTS 16 x 24 s ~15 min, YADE 8 x 12 s ~20 min
//! (s46) to ~1.5 h (ph). `bilayer reference index` says which stored references meet their
//! targets.

use crate::codes::Code;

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

/// The plan for the reference of `scene` (a preset name) with `code`: sized from the errors
/// the stored references measured (the error of an ensemble falls as 1/sqrt(runs x sample_s)).
///
/// | scene | code | measured | plan |
/// |---|---|---|---|
/// | s46 | native | 16 x 24 s: tracer F +- 0.032 | 20 x 24 s (~0.029) |
/// | ph | native | 16 x 24 s: +- 0.052 | 48 x 24 s (~0.030) |
/// | fz | native | 8 x 12 s: +- 0.128 | 80 x 24 s (~0.029; ~2.5 s a run: the lower layer is frozen) |
/// | fz | LIGGGHTS | 16 x 24 s: +- 0.048 | 48 x 24 s (~0.028) |
/// | ph | LIGGGHTS | 16 x 24 s: +- 0.031 | 20 x 24 s (~0.028; 18 runs would give ~0.029, within the scatter of a 17-dof error of the target) |
/// | fz | YADE | 8 x 12 s: +- 0.077 | 16 x 12 s (~0.054) |
/// | ph | YADE | 8 x 12 s: +- 0.068 | 12 x 12 s (~0.056; ~1.4 h on 2 cores) |
/// | s52 | YADE | 8 x 12 s: +- 0.069 | 12 x 12 s (~0.056) |
///
/// Every other pair: 16 x 24 s (native, LIGGGHTS), 8 x 12 s (YADE). A plan that grows
/// reuses the stored runs with `reference regenerate --extend` ([`super::earlier_runs`]) when
/// the stored reference has its accumulators and run records (the YADE references do; the
/// LIGGGHTS and native ones, stored before run records were kept, do not) and, for native,
/// the same clean commit.
pub fn default_plan(scene: &str, code: Code) -> Plan {
    let (runs, sample_s) = match (code, scene) {
        (Code::Native, "s46") => (20, 24.0),
        (Code::Native, "ph") => (48, 24.0),
        (Code::Native, "fz") => (80, 24.0),
        (Code::Liggghts, "fz") => (48, 24.0),
        (Code::Liggghts, "ph") => (20, 24.0),
        (Code::Yade, "fz") => (16, 12.0),
        (Code::Yade, "ph" | "s52") => (12, 12.0),
        (Code::Native | Code::Liggghts, _) => (16, 24.0),
        (Code::Yade, _) => (8, 12.0),
    };
    Plan { sample_s, runs }
}
