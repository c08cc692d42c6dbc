//! The observable trade: what a scheme and time step do to the statistics users measure.
//!
//! Each point is a job plan ([`crate::jobs`]) of one scene variant (scheme, t_c, n), run as
//! chunks so that long measurements resume; the reference is another plan of the same scene at
//! a converged dt (the caller says which, e.g. plain Verlet at n = 100). Per point and for the
//! full cell: lower-layer and tracer <v^2> and F of camera velocities, each with its quoted
//! error (the scatter of the plan's runs, [`crate::stats::plateau`]), the bias against the
//! reference with both errors in quadrature, and the cost as wall seconds per simulated second
//! (median over the plan's chunks, each chunk one timing; the load average is recorded where the
//! driver wrote it, and a point timed above one runnable process per core is marked loaded).
//!
//! Verdicts, per observable, with tolerance T (the paper-grade standard error: 0.03 for F, 1 %
//! for <v^2>) and the bias b +- s:
//! * **accurate**: |b| + 2 s < T / 2 (the whole 2-sigma band inside half the paper-grade error);
//! * **biased**: |b| > 2 s (the bias exceeds its own error band) and |b| >= T / 2;
//! * **unresolved** otherwise (the error band is too wide to tell).
//!
//! A point is accurate when all four observables are; a point whose bias exceeds its band by
//! more than the tolerance allows is never called accurate. The wall time to the paper-grade
//! error is the cost times the recorded simulated time the point needs for tracer F +- 0.03,
//! (err_F / 0.03)^2 times what it recorded (errors fall as 1/sqrt(time)), plus its settling.

use crate::codes::Code;
use crate::jobs::{self, JobError, Plan};
use crate::stats::{Cut, Species, VelocityKind};
use serde::Serialize;
use std::path::Path;

/// Paper-grade standard error of a flatness F (the paper quotes F to +-1 %, ~0.03).
pub const PAPER_F_ERROR: f64 = 0.03;
/// Paper-grade relative standard error of <v^2> (1 %).
pub const PAPER_V2_REL_ERROR: f64 = 0.01;

/// One observable of one point: value, error, bias against the reference and its verdict.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Observed {
    /// Value (m^2/s^2 for <v^2>, dimensionless for F).
    pub value: f64,
    /// Its standard error.
    pub err: f64,
    /// Bias against the reference: difference for F, relative difference for <v^2>.
    pub bias: f64,
    /// Its error, both errors in quadrature (propagated for the ratio).
    pub bias_err: f64,
}

/// What a bias says, given its tolerance (module documentation).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Verdict {
    /// The 2-sigma band lies inside half the tolerance.
    Accurate,
    /// The bias exceeds its 2-sigma band and half the tolerance.
    Biased,
    /// Too noisy to tell.
    Unresolved,
}

/// The verdict on bias `b` +- `s` with tolerance `t`.
pub fn verdict(b: f64, s: f64, t: f64) -> Verdict {
    if !(b.is_finite() && s.is_finite()) {
        Verdict::Unresolved
    } else if b.abs() + 2.0 * s < 0.5 * t {
        Verdict::Accurate
    } else if b.abs() > 2.0 * s && b.abs() >= 0.5 * t {
        Verdict::Biased
    } else {
        Verdict::Unresolved
    }
}

/// One row of the observable trade (CSV column names are the field names).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct ObservablePoint {
    /// Plan directory name.
    pub point: String,
    /// "velocity_verlet" or "onset_resolved" (native), or the code's name.
    pub scheme: String,
    /// Collision time t_c (s).
    pub collision_time: f64,
    /// n of dt = t_c / n.
    pub steps_per_collision: f64,
    /// Time step (s).
    pub dt: f64,
    /// Runs (chunks) merged.
    pub runs: usize,
    /// Recorded simulated time summed over runs (s).
    pub recorded_s: f64,
    /// Lower-layer <v^2> (m^2/s^2), error, relative bias and its error.
    pub lower_v2: f64,
    /// Its standard error (m^2/s^2).
    pub lower_v2_err: f64,
    /// Lower-layer <v^2> / reference - 1.
    pub lower_v2_bias: f64,
    /// Its error.
    pub lower_v2_bias_err: f64,
    /// Lower-layer flatness F.
    pub lower_f: f64,
    /// Its standard error.
    pub lower_f_err: f64,
    /// Lower-layer F minus the reference's.
    pub lower_f_bias: f64,
    /// Its error.
    pub lower_f_bias_err: f64,
    /// Tracer <v^2> (m^2/s^2).
    pub tracer_v2: f64,
    /// Its standard error (m^2/s^2).
    pub tracer_v2_err: f64,
    /// Tracer <v^2> / reference - 1.
    pub tracer_v2_bias: f64,
    /// Its error.
    pub tracer_v2_bias_err: f64,
    /// Tracer flatness F.
    pub tracer_f: f64,
    /// Its standard error.
    pub tracer_f_err: f64,
    /// Tracer F minus the reference's.
    pub tracer_f_bias: f64,
    /// Its error.
    pub tracer_f_bias_err: f64,
    /// Verdict over the four observables: accurate only if all are.
    pub verdict: Verdict,
    /// Cost: median over chunks of wall s per simulated s (settle + transient + sample).
    pub cost: f64,
    /// Smallest and largest chunk cost (wall s per simulated s).
    pub cost_min: f64,
    /// Largest chunk cost.
    pub cost_max: f64,
    /// One-minute load average while the plan ran, where the driver recorded it.
    pub load_average: Option<f64>,
    /// Timed with more runnable processes than cores: wall times inflated.
    pub loaded: bool,
    /// Wall seconds to reach tracer F +- 0.03 at this cost (module documentation).
    pub wall_to_paper_grade: f64,
    /// On the Pareto front of (worst |bias| / tolerance, wall_to_paper_grade).
    pub pareto: bool,
}

/// Camera statistics of one species in the full cell: (<v^2>, err, F, err).
fn full_cell(summary: &crate::stats::Summary, species: Species) -> Option<[f64; 4]> {
    let g = summary.group(VelocityKind::Camera, species, Cut::All)?;
    Some([
        g.mean_v2,
        g.quoted.mean_v2_err?,
        g.flatness,
        g.quoted.flatness_err?,
    ])
}

/// Statistics and chunk costs of one finished plan of native runs.
struct Measured {
    scene: crate::scene::Scene,
    runs: usize,
    recorded_s: f64,
    lower: [f64; 4],
    tracer: [f64; 4],
    costs: Vec<f64>,
    settle_s: f64,
}

fn measure(dir: &Path) -> Result<Measured, JobError> {
    let plan = Plan::open(dir)?;
    let ens = jobs::merge(&plan, Code::Native)?;
    let bad = |why: &str| JobError::BadPlan {
        path: dir.join("plan.json"),
        why: why.to_string(),
    };
    let lower = full_cell(&ens.summary, Species::Lower)
        .ok_or_else(|| bad("no lower-layer statistics with a quoted error"))?;
    let tracer = full_cell(&ens.summary, Species::Tracer)
        .ok_or_else(|| bad("no tracer statistics with a quoted error"))?;
    let t = &plan.scene().time;
    let simulated = t.settle + t.transient + t.sample;
    Ok(Measured {
        runs: ens.runs.len(),
        recorded_s: t.sample * ens.runs.len() as f64,
        costs: ens
            .runs
            .iter()
            .map(|r| r.wall_seconds / simulated)
            .collect(),
        settle_s: t.settle + t.transient,
        scene: plan.scene().scene().clone(),
        lower,
        tracer,
    })
}

/// Relative difference a / r - 1 and its error for a +- sa, r +- sr (independent).
fn ratio_bias(a: f64, sa: f64, r: f64, sr: f64) -> (f64, f64) {
    let q = a / r;
    (q - 1.0, q * ((sa / a).powi(2) + (sr / r).powi(2)).sqrt())
}

/// The observable trade of the plans in `points` against the plan `reference` (directories of
/// finished plans of native runs); `load_of` gives a plan's recorded load average, if any, and
/// `cores` the machine's core count.
pub fn observe(
    points: &[std::path::PathBuf],
    reference: &Path,
    load_of: &dyn Fn(&Path) -> Option<f64>,
    cores: usize,
) -> Result<Vec<ObservablePoint>, JobError> {
    let r = measure(reference)?;
    let mut rows = Vec::new();
    for dir in points {
        let m = measure(dir)?;
        let (lv, lve) = ratio_bias(m.lower[0], m.lower[1], r.lower[0], r.lower[1]);
        let (tv, tve) = ratio_bias(m.tracer[0], m.tracer[1], r.tracer[0], r.tracer[1]);
        let diff = |a: [f64; 4], b: [f64; 4]| (a[2] - b[2], a[3].hypot(b[3]));
        let (lf, lfe) = diff(m.lower, r.lower);
        let (tf, tfe) = diff(m.tracer, r.tracer);
        let verdicts = [
            verdict(lv, lve, PAPER_V2_REL_ERROR),
            verdict(lf, lfe, PAPER_F_ERROR),
            verdict(tv, tve, PAPER_V2_REL_ERROR),
            verdict(tf, tfe, PAPER_F_ERROR),
        ];
        let verdict = if verdicts.iter().all(|v| *v == Verdict::Accurate) {
            Verdict::Accurate
        } else if verdicts.contains(&Verdict::Biased) {
            Verdict::Biased
        } else {
            Verdict::Unresolved
        };
        let cost = crate::stats::median(&m.costs).unwrap_or(f64::NAN);
        let load_average = load_of(dir);
        let s = &m.scene;
        // Recorded time for tracer F +- 0.03, in runs of the plan's own length.
        let needed = m.recorded_s * (m.tracer[3] / PAPER_F_ERROR).powi(2);
        let per_run = s.time.sample;
        let runs_needed = (needed / per_run).ceil().max(1.0);
        rows.push(ObservablePoint {
            point: dir
                .file_name()
                .map_or_else(String::new, |n| n.to_string_lossy().into_owned()),
            scheme: s.time.integrator.name().to_string(),
            collision_time: s.contact.collision_time,
            steps_per_collision: s.contact.collision_time / s.dt(),
            dt: s.dt(),
            runs: m.runs,
            recorded_s: m.recorded_s,
            lower_v2: m.lower[0],
            lower_v2_err: m.lower[1],
            lower_v2_bias: lv,
            lower_v2_bias_err: lve,
            lower_f: m.lower[2],
            lower_f_err: m.lower[3],
            lower_f_bias: lf,
            lower_f_bias_err: lfe,
            tracer_v2: m.tracer[0],
            tracer_v2_err: m.tracer[1],
            tracer_v2_bias: tv,
            tracer_v2_bias_err: tve,
            tracer_f: m.tracer[2],
            tracer_f_err: m.tracer[3],
            tracer_f_bias: tf,
            tracer_f_bias_err: tfe,
            verdict,
            cost,
            cost_min: m.costs.iter().copied().fold(f64::INFINITY, f64::min),
            cost_max: m.costs.iter().copied().fold(f64::NEG_INFINITY, f64::max),
            load_average,
            loaded: load_average.is_none_or(|l| l > cores as f64),
            wall_to_paper_grade: cost * runs_needed * (per_run + m.settle_s),
            pareto: false,
        });
    }
    let front = super::mark_pareto_front(
        &rows
            .iter()
            .map(|p| (worst_bias(p), p.wall_to_paper_grade))
            .collect::<Vec<_>>(),
    );
    for (p, f) in rows.iter_mut().zip(front) {
        p.pareto = f;
    }
    Ok(rows)
}

/// The largest |bias| + 2 sigma over the four observables, in units of each one's tolerance.
pub fn worst_bias(p: &ObservablePoint) -> f64 {
    [
        (p.lower_v2_bias, p.lower_v2_bias_err, PAPER_V2_REL_ERROR),
        (p.lower_f_bias, p.lower_f_bias_err, PAPER_F_ERROR),
        (p.tracer_v2_bias, p.tracer_v2_bias_err, PAPER_V2_REL_ERROR),
        (p.tracer_f_bias, p.tracer_f_bias_err, PAPER_F_ERROR),
    ]
    .iter()
    .map(|(b, s, t)| (b.abs() + 2.0 * s) / t)
    .fold(0.0, f64::max)
}

/// The table of the report: scheme, n, t_c, every bias +- error, cost, verdict.
pub fn table(rows: &[ObservablePoint]) -> String {
    let mut out = format!(
        "{:<16} {:>5} {:>7} {:>17} {:>15} {:>17} {:>15} {:>9} {:>6} {:>10} {:<10}\n",
        "scheme",
        "n",
        "t_c s",
        "lower <v2> bias",
        "lower F bias",
        "tracer <v2> bias",
        "tracer F bias",
        "wall/sim",
        "load",
        "to 0.03 s",
        "verdict"
    );
    for p in rows {
        let load = p
            .load_average
            .map_or("-".to_string(), |l| format!("{l:.1}"));
        out.push_str(&format!(
            "{:<16} {:>5} {:>7.0e} {:>+8.2}%+-{:<5.2}% {:>+7.3}+-{:<6.3} {:>+8.2}%+-{:<5.2}% \
             {:>+7.3}+-{:<6.3} {:>8.2}{} {:>6} {:>10.0} {:<10}{}\n",
            p.scheme,
            p.steps_per_collision,
            p.collision_time,
            100.0 * p.lower_v2_bias,
            100.0 * p.lower_v2_bias_err,
            p.lower_f_bias,
            p.lower_f_bias_err,
            100.0 * p.tracer_v2_bias,
            100.0 * p.tracer_v2_bias_err,
            p.tracer_f_bias,
            p.tracer_f_bias_err,
            p.cost,
            if p.loaded { "*" } else { " " },
            load,
            p.wall_to_paper_grade,
            format!("{:?}", p.verdict).to_lowercase(),
            if p.pareto { " pareto" } else { "" }
        ));
    }
    out.push_str("* timed under load (more runnable processes than cores): wall times inflated\n");
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn verdicts_never_call_a_bias_beyond_its_band_accurate() {
        assert_eq!(verdict(0.001, 0.002, 0.03), Verdict::Accurate);
        // 2 sigma band reaching past half the tolerance: not accurate, not resolved.
        assert_eq!(verdict(0.005, 0.006, 0.03), Verdict::Unresolved);
        // Significant and large.
        assert_eq!(verdict(0.05, 0.01, 0.03), Verdict::Biased);
        // Significant but tiny next to the tolerance: accurate only if the band fits.
        assert_eq!(verdict(0.01, 0.001, 0.03), Verdict::Accurate);
        assert_eq!(verdict(0.0149, 0.001, 0.03), Verdict::Unresolved);
        assert_eq!(verdict(f64::NAN, 0.001, 0.03), Verdict::Unresolved);
    }

    #[test]
    fn relative_bias_propagates_both_errors() {
        let (b, s) = ratio_bias(1.1, 0.011, 1.0, 0.01);
        assert!((b - 0.1).abs() < 1e-12);
        assert!((s - 1.1 * (2.0f64 * 1e-4).sqrt()).abs() < 1e-12);
    }
}
