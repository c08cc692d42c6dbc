//! What a comparison could have found: from a primary row's combined error and critical value,
//! the difference below which it always agrees, the difference found with 80 % power, and the
//! runs x duration a target difference needs.
//!
//! The errors of independent runs shrink as 1 / sqrt(runs x duration) (each run longer than
//! the correlation time), so a combined error sigma measured with K runs of T s becomes
//! sigma sqrt(K T / E) at an exposure of E run-seconds. A difference d is found with power
//! 1 - beta when d > (c + z_beta) sigma, c the critical |z| (the usual normal approximation of
//! the noncentral t).

use super::{Comparison, Family, Quantity, Row};
use crate::stats::Species;
use statrs::distribution::{ContinuousCDF, Normal};

/// The power the statements are made at.
pub const POWER: f64 = 0.8;

/// What one primary row could detect.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Detection {
    /// The row's critical |z|.
    pub critical: f64,
    /// Differences below this always agree (critical x combined error), in the quantity's unit.
    pub always_passes: f64,
    /// The difference found with [`POWER`], in the quantity's unit.
    pub found_with_power: f64,
    /// Run-seconds (runs x duration per code) that find `target` with [`POWER`] at the
    /// family's critical |z| for exact errors (more runs make the errors' dof large).
    pub exposure_needed: f64,
}

/// z_beta of [`POWER`]: 0.84.
pub fn power_quantile() -> f64 {
    Normal::standard().inverse_cdf(POWER)
}

/// What `row` (judged, of `c`) detects, made with `exposure` run-seconds per code, for a
/// target difference `target` (quantity's unit).
pub fn detection(c: &Comparison, row: &Row, exposure: f64, target: f64) -> Option<Detection> {
    let (sigma, critical) = (row.combined_err?, row.critical?);
    let exact = c.family(row.family).z_threshold;
    let needed = exposure * ((exact + power_quantile()) * sigma / target).powi(2);
    Some(Detection {
        critical,
        always_passes: critical * sigma,
        found_with_power: (critical + power_quantile()) * sigma,
        exposure_needed: needed,
    })
}

/// The two targets of `bilayer validate`: a 1 % difference in the lower layer's <v^2> and
/// 0.05 in the tracer's F, each as (row, absolute target, label).
pub fn targets(c: &Comparison) -> Vec<(&Row, f64, &'static str)> {
    let mut out = Vec::new();
    if let Some(r) = c.row(Species::Lower, None, Quantity::MeanV2) {
        out.push((r, 0.01 * r.b.abs(), "1 % in the lower layer's <v^2>"));
    }
    if let Some(r) = c.row(Species::Tracer, None, Quantity::Flatness) {
        out.push((r, 0.05, "0.05 in the tracer's F"));
    }
    out.retain(|(r, t, _)| r.family == Family::Primary && *t > 0.0);
    out
}

/// The power statement of `c` for runs of `runs` x `duration` s per code: per target what
/// passes, what is found with 80 % power and the exposure that finds the target.
pub fn power_statement(c: &Comparison, runs: u64, duration: f64) -> String {
    let exposure = runs as f64 * duration;
    let mut out = format!(
        "power of {} vs {} (primary family, {:.0} % power):\n",
        c.a,
        c.b,
        100.0 * POWER
    );
    for (row, target, label) in targets(c) {
        let relative = |x: f64| format!("{:.2} %", 100.0 * x / row.b.abs());
        let line = match detection(c, row, exposure, target) {
            None => format!("  {label}: not judged, no power statement"),
            Some(d) => {
                let (passes, found) = match row.quantity {
                    Quantity::MeanV2 => (relative(d.always_passes), relative(d.found_with_power)),
                    Quantity::Flatness => (
                        format!("{:.3}", d.always_passes),
                        format!("{:.3}", d.found_with_power),
                    ),
                };
                let verdict = if d.found_with_power <= target {
                    "these runs detect it"
                } else {
                    "these runs cannot detect it"
                };
                format!(
                    "  {label}: with {runs} runs x {duration} s the critical |z| is {:.2}; a \
                     difference below {passes} would pass, {found} is found with {:.0} % power: \
                     {verdict}; it needs about {:.0} run-seconds per code (e.g. {runs} runs x \
                     {:.0} s)",
                    d.critical,
                    100.0 * POWER,
                    d.exposure_needed,
                    (d.exposure_needed / runs as f64).ceil()
                )
            }
        };
        out.push_str(&line);
        out.push('\n');
    }
    out
}
