//! Running the ladder through one code and measuring the errors against the closed forms.

use super::benchmarks::Benchmark;
use super::closed_form::rebound_angle_deg;
use crate::codes::error::impact_label;
use crate::codes::Code;
use crate::codes::{CodeError, ImpactError};
use crate::dem::SimError;
use crate::impact::setup::ImpactOutcome;
use std::fmt::Write as _;

/// Why a code's impacts could not be run.
#[derive(Debug, thiserror::Error)]
pub enum LadderError {
    /// The native engine failed.
    #[error("native impact {name}: {cause}")]
    Native {
        /// Benchmark name.
        name: String,
        /// What failed.
        cause: Box<SimError>,
    },
    /// An external code (LIGGGHTS, YADE) failed on one benchmark, or on all of them (None:
    /// they run in one process).
    #[error("{code} {}: {cause}", impact_label(.name.as_deref()))]
    External {
        /// The code's human name.
        code: &'static str,
        /// Benchmark name, None for all of them.
        name: Option<String>,
        /// What failed.
        cause: Box<CodeError>,
    },
}

/// The errors of one impact against its closed form.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Measured {
    /// What the code produced.
    pub outcome: ImpactOutcome,
    /// Restitution, measured / expected - 1.
    pub restitution_err: f64,
    /// Contact duration, measured / expected - 1.
    pub contact_time_err: f64,
    /// Peak overlap, measured / expected - 1.
    pub overlap_err: f64,
    /// Tangential ratio, measured - expected (absolute), where a closed form exists.
    pub tangential_err: Option<f64>,
    /// Spin, measured / expected - 1 (w R / u0 where none is expected: rotation off).
    pub spin_err: Option<f64>,
    /// Rebound angle from the normal, measured - expected (degrees).
    pub rebound_err_deg: Option<f64>,
    /// The measured rebound angle (degrees), from the measured restitution, ratio and spin.
    pub rebound_deg: Option<f64>,
}

/// One benchmark through one code.
#[derive(Debug, Clone)]
pub struct LadderRow {
    /// Which code.
    pub code: Code,
    /// The benchmark.
    pub benchmark: Benchmark,
    /// The errors, or why the code cannot express the benchmark.
    pub result: Result<Measured, &'static str>,
}

/// The ladder's default accuracy target: every check within 1 % (relative errors of
/// restitution, contact time, peak overlap and spin; absolute error of the tangential ratio).
///
/// The target does not depend on dt: the ladder answers "is this time step accurate enough
/// for the contact law?", so a coarse step fails it. Velocity Verlet errs by up to about
/// 2 dt / t_c on impacts (a contact starts and, clipped, ends between steps; the sweep over
/// onset phases in `tests/native_impacts.rs` checks it), so the presets' dt = t_c/25 misses
/// 1 % on restitution and contact time; about t_c/200 is needed. `bilayer validate --tolerance` changes the target.
pub const DEFAULT_TOLERANCE: f64 = 0.01;

/// Runs `benchmarks` through `code` (an external code with its own binary).
pub fn run_ladder(code: Code, benchmarks: &[Benchmark]) -> Result<Vec<LadderRow>, LadderError> {
    let cases: Vec<_> = benchmarks.iter().map(|b| (&b.scene, b.setup)).collect();
    let outcomes = code.sim().impacts(&cases).map_err(|e| match e {
        ImpactError::Native { index, cause } => LadderError::Native {
            cause: Box::new(cause),
            name: benchmarks[index].name.clone(),
        },
        ImpactError::External { code, index, cause } => LadderError::External {
            code,
            name: index.map(|i| benchmarks[i].name.clone()),
            cause: Box::new(cause),
        },
    })?;
    Ok(benchmarks
        .iter()
        .zip(outcomes)
        .map(|(b, o)| LadderRow {
            code,
            benchmark: b.clone(),
            result: o.map(|outcome| measure(b, outcome)),
        })
        .collect())
}

fn measure(b: &Benchmark, o: ImpactOutcome) -> Measured {
    let ex = &b.expected;
    let ob = ex.oblique;
    let (u0, radius) = (b.setup.tangential_speed, b.setup.radius1);
    let rebound_deg = b.incidence_deg.map(|_| {
        rebound_angle_deg(
            o.tangential_ratio,
            o.spin,
            u0,
            o.restitution * b.setup.normal_speed,
            radius,
        )
    });
    Measured {
        outcome: o,
        restitution_err: o.restitution / ex.restitution - 1.0,
        contact_time_err: o.contact_time / ex.contact_time - 1.0,
        overlap_err: o.max_overlap / ex.max_overlap - 1.0,
        tangential_err: ob
            .and_then(|x| x.tangential_ratio)
            .map(|r| o.tangential_ratio - r),
        spin_err: ob
            .and_then(|x| x.spin)
            .map(|w| spin_error(o.spin, w, u0, radius)),
        rebound_err_deg: ob
            .and_then(|x| x.rebound_angle_deg)
            .zip(rebound_deg)
            .map(|(e, m)| m - e),
        rebound_deg,
    }
}

/// The spin check: measured / expected - 1, or, where the closed form says no spin at all
/// (rotation off), the measured spin's contact-point speed as a fraction of the tangential
/// speed, w R / u0 (both dimensionless).
fn spin_error(measured: f64, expected: f64, u0: f64, radius: f64) -> f64 {
    if expected == 0.0 {
        measured * radius / u0
    } else {
        measured / expected - 1.0
    }
}

/// What a row of the ladder concludes at a tolerance.
fn row_verdict(row: &LadderRow, tolerance: f64) -> &'static str {
    if row.result.is_err() {
        return "not run";
    }
    let misses = outside_tolerance(row, tolerance);
    if misses.is_empty() {
        "pass"
    } else if misses.iter().all(|m| m.known.is_some()) {
        "KNOWN"
    } else {
        "FAIL"
    }
}

/// The ladder as a table: code, benchmark, measured values and errors (percent, or absolute
/// for the tangential ratio and degrees for the rebound angle), the verdict at `tolerance`,
/// then the target and a legend of the columns.
pub fn ladder_table(rows: &[LadderRow], tolerance: f64) -> String {
    let head = format!(
        "contact ladder: every check within {:.2} % of the closed form (restitution, contact time, \
         overlap, spin relative; tangential ratio absolute {:.4})\n",
        100.0 * tolerance,
        tolerance
    );
    table(rows, head, |row| row_verdict(row, tolerance), LEGEND)
}

/// The ladder's errors as information (the discretisation of a coarse dt, never a verdict):
/// the columns of [`ladder_table`], the last one "within" or "beyond" `tolerance`.
pub fn errors_table(rows: &[LadderRow], tolerance: f64) -> String {
    let head = format!(
        "contact ladder errors against the closed forms (information: \"beyond\" marks a check \
         beyond {:.2} %)\n",
        100.0 * tolerance
    );
    let beyond = |row: &LadderRow| match row.result {
        Err(_) => "not run",
        Ok(_) if outside_tolerance(row, tolerance).is_empty() => "within",
        Ok(_) => "beyond",
    };
    table(rows, head, beyond, INFO_LEGEND)
}

/// The rows under `head`, the last column from `verdict`, then `legend`.
fn table(
    rows: &[LadderRow],
    head: String,
    verdict: impl Fn(&LadderRow) -> &'static str,
    legend: &str,
) -> String {
    let mut out = head;
    out += &format!(
        "{:<9} {:<24} {:>7} {:>7} {:>7} {:>7} | {:>7} {:>7} {:>8} {:>6} {:>7} {:>7}  {}\n",
        "code",
        "benchmark",
        "e",
        "de %",
        "dtc %",
        "dov %",
        "u'/u0",
        "du'",
        "spin",
        "dw %",
        "angle",
        "dang",
        "verdict"
    );
    for row in rows {
        match &row.result {
            Err(reason) => {
                writeln!(
                    out,
                    "{:<9} {:<24} not run: {reason}",
                    row.code.name(),
                    row.benchmark.name
                )
                .expect("String write");
            }
            Ok(m) => {
                let opt = |x: Option<f64>, scale: f64, prec: usize| {
                    x.map_or("-".to_string(), |v| format!("{:+.*}", prec, v * scale))
                };
                let oblique = row.benchmark.incidence_deg.is_some();
                writeln!(
                    out,
                    "{:<9} {:<24} {:>7.4} {:>+7.2} {:>+7.2} {:>+7.2} | {:>7} {:>7} {:>8} {:>6} {:>7} {:>7}  {}",
                    row.code.name(),
                    row.benchmark.name,
                    m.outcome.restitution,
                    100.0 * m.restitution_err,
                    100.0 * m.contact_time_err,
                    100.0 * m.overlap_err,
                    if oblique { format!("{:+.3}", m.outcome.tangential_ratio) } else { "-".into() },
                    opt(m.tangential_err, 1.0, 3),
                    if oblique { format!("{:.1}", m.outcome.spin) } else { "-".into() },
                    opt(m.spin_err, 100.0, 1),
                    m.rebound_deg.map_or("-".into(), |a| format!("{a:.1}")),
                    opt(m.rebound_err_deg, 1.0, 1),
                    verdict(row),
                )
                .expect("String write");
            }
        }
    }
    out.push_str(legend);
    out
}

/// The columns of [`ladder_table`].
const LEGEND: &str =
    "legend: e measured restitution; de, dtc, dov: relative error of restitution, \
contact time, peak overlap (%); u'/u0 measured tangential ratio, du' its absolute error; spin \
measured (rad/s), dw its relative error (%); angle measured rebound angle from the normal (deg), \
dang its error (deg); verdict: pass (every check within the target), FAIL (a check beyond it), \
KNOWN (beyond it only where a documented model difference explains it), not run (the code \
cannot express the impact)\n";

/// The columns of [`errors_table`].
const INFO_LEGEND: &str =
    "legend: e measured restitution; de, dtc, dov: relative error of restitution, \
contact time, peak overlap (%); u'/u0 measured tangential ratio, du' its absolute error; spin \
measured (rad/s), dw its relative error (%); angle measured rebound angle from the normal (deg), \
dang its error (deg); last column: within or beyond the target, information only\n";

/// One check of a ladder row beyond the accuracy target.
#[derive(Debug, Clone, PartialEq)]
pub struct Miss {
    /// Which quantity: "restitution", "contact time", "peak overlap", "tangential ratio", "spin".
    pub check: &'static str,
    /// The error (relative, absolute for the tangential ratio).
    pub error: f64,
    /// The bound it exceeds.
    pub tolerance: f64,
    /// The code's documented model difference that explains it, if any.
    pub known: Option<&'static str>,
}

/// The checks of `row` beyond `tolerance` (e.g. [`DEFAULT_TOLERANCE`]): relative errors of
/// restitution, contact time, peak overlap and spin, and the absolute error of the tangential
/// ratio.
pub fn outside_tolerance(row: &LadderRow, tolerance: f64) -> Vec<Miss> {
    let Ok(m) = &row.result else {
        return Vec::new();
    };
    let tol = tolerance;
    let checks = [
        ("restitution", Some(m.restitution_err)),
        ("contact time", Some(m.contact_time_err)),
        ("peak overlap", Some(m.overlap_err)),
        ("tangential ratio", m.tangential_err),
        ("spin", m.spin_err),
    ];
    checks
        .into_iter()
        .filter_map(|(check, err)| {
            err.filter(|e| e.is_nan() || e.abs() > tol)
                .map(|error| Miss {
                    check,
                    error,
                    tolerance: tol,
                    known: known_model_difference(row, check),
                })
        })
        .collect()
}

/// Why a check of `row` is expected to miss the closed form, where the code's model differs
/// on purpose: LIGGGHTS (`tangential history`), YADE (`Law2_ScGeom_ViscElPhys_Basic`) and the
/// native engine with `coulomb_test = "elastic_part"` (the default) test Coulomb's limit on
/// the elastic shear force only, so the tangential dashpot is uncapped while the spring is
/// below the limit. At the onset of an oblique impact the dashpot force (2/7) gamma_n u0 then
/// exceeds mu F_n = mu gamma_n v0 whenever u0 / v0 > 7/2 mu, and the extra tangential impulse
/// shows as more spin and a lower tangential ratio than the Coulomb impulse model
/// (`docs/results.md`, "The elastic-part Coulomb test"). The closed form caps the total force, |F_t| <= mu |F_n|, which
/// only the native engine's `coulomb_test = "total_force"` does.
pub fn known_model_difference(row: &LadderRow, check: &str) -> Option<&'static str> {
    let tangential = matches!(check, "tangential ratio" | "spin");
    let elastic_only = row.benchmark.scene.contact.tangential_law.is_default()
        && row.code.sim().coulomb_on_elastic_part(&row.benchmark.scene);
    (tangential && elastic_only && row.benchmark.incidence_deg.is_some()).then_some(
        "Coulomb tested on the elastic shear force only (uncapped dashpot while sticking)",
    )
}
