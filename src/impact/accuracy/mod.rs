//! Impact accuracy beyond binary: how the error of each native scheme falls with the number
//! n of steps per collision (dt = t_c / n), case by case, with the measured order of accuracy.
//!
//! * **Head-on**, every pair the scene uses at [`PHASES`] onset phases
//!   ([`crate::impact::restitution`]): the worst relative restitution error against the set
//!   restitution, and the worst energy error |1 - e^2| of the same impact made elastic and
//!   frictionless (exactly 0 in the continuous law).
//! * **Oblique** on the plate ([`crate::impact::benchmarks::oblique_benchmarks`], mu = 0.3,
//!   Coulomb tested on the total force so that the closed forms of
//!   [`crate::impact::closed_form`] hold): the worst absolute error of the contact
//!   point's tangential restitution and the worst relative error of the spin, over the
//!   incidences of the sticking and of the sliding regime.
//! * **Multi-contact** ([`multi`]): a resting stack hit from above, a three-sphere chain and a
//!   sphere on the plate hit while touching a neighbour. No closed form: the reference is the
//!   same scheme at n = [`REFERENCE_N`], and the error is the largest velocity change of a
//!   body (spin times radius included) over the impact speed, worst over the onset phases;
//!   the energy error of the elastic, frictionless case is against exact conservation.
//!
//! Every error is measured after separation, once the last contact's force is zero at a step
//! (the last half kick applied). The order is the least-squares slope of ln(error) against
//! ln(dt) over the n whose error is above [`ORDER_FLOOR`] (at least three of them).

pub mod binary;
pub mod multi;
pub mod plot;

use crate::scene::{Integrator, Scene, SceneError};
use crate::valid::ValidScene;
use serde::Serialize;

/// Onset phases (approach speeds) per case.
pub const PHASES: usize = 4;

/// Steps per collision of the multi-contact reference runs.
pub const REFERENCE_N: f64 = 2000.0;

/// Errors at or below this (relative) are round-off: they take no part in the order fit.
pub const ORDER_FLOOR: f64 = 1e-9;

/// The default n of the table.
pub const DEFAULT_STEPS: [f64; 5] = [10.0, 25.0, 50.0, 100.0, 200.0];

/// One row of `impacts.csv`: one error of one case, scheme and n.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct AccuracyRow {
    /// The case, e.g. "head-on lower_plate", "oblique sliding", "stack hit from above".
    pub case: String,
    /// The scheme ([`crate::scene::Integrator::name`]).
    pub scheme: &'static str,
    /// Steps per collision, dt = t_c / n.
    pub n: f64,
    /// The time step (s).
    pub dt: f64,
    /// What is measured, e.g. "restitution", "energy (elastic)", "velocities", "spin".
    pub observable: &'static str,
    /// The error (dimensionless; relative, or absolute for the tangential ratio); empty when
    /// the point could not be run (see `note`).
    pub error: Option<f64>,
    /// Order of accuracy: slope of ln(error) against ln(dt) over the n of this case, scheme
    /// and observable; empty when fewer than three errors lie above [`ORDER_FLOOR`].
    pub order: Option<f64>,
    /// What the error is measured against: "closed form", "conservation" or "n = 2000".
    pub reference: &'static str,
    /// Why a point has no error (a refused scene, a failed run), else empty.
    pub note: String,
}

impl From<SceneError> for AccuracyError {
    fn from(e: SceneError) -> Self {
        AccuracyError::Scene(e)
    }
}

/// Why the table could not be made.
#[derive(Debug, thiserror::Error)]
pub enum AccuracyError {
    /// A reference scene (the multi-contact reference, the elastic variant) was refused.
    #[error("impact accuracy: {0}")]
    Scene(SceneError),
    /// A reference run failed.
    #[error("impact accuracy, reference run of {case}: {message}")]
    Reference {
        /// Which case.
        case: String,
        /// What failed.
        message: String,
    },
}

/// One error of one case before the order is fitted.
#[derive(Debug, Clone)]
pub struct Measurement {
    /// Case name.
    pub case: String,
    /// Observable name.
    pub observable: &'static str,
    /// The error, or why there is none.
    pub error: Result<f64, String>,
    /// What the error is measured against.
    pub reference: &'static str,
}

/// `scene` with `integrator` at dt = t_c / `n`, validated.
pub fn scheme_scene(
    scene: &Scene,
    integrator: Integrator,
    n: f64,
) -> Result<ValidScene, SceneError> {
    let mut s = scene.clone();
    s.time.dt = None;
    s.time.steps_per_collision = Some(n);
    s.time.integrator = integrator;
    s.validated()
}

/// The table of `scene` for every scheme in `schemes` and n in `steps`; `progress` hears what
/// is being measured.
pub fn measure(
    scene: &Scene,
    schemes: &[Integrator],
    steps: &[f64],
    progress: &mut dyn FnMut(&str),
) -> Result<Vec<AccuracyRow>, AccuracyError> {
    let mut rows = Vec::new();
    for &integrator in schemes {
        let scheme = crate::tradeoff::grid::scheme_name(integrator);
        let references = multi::references(scene, integrator)?;
        for &n in steps {
            progress(&format!("{scheme} n = {n}"));
            let point = match scheme_scene(scene, integrator, n) {
                Ok(s) => measure_point(&s, &references),
                Err(e) => refused(scene, e),
            };
            let dt = scene.contact.collision_time / n;
            rows.extend(point.into_iter().map(|m| AccuracyRow {
                case: m.case,
                scheme,
                n,
                dt,
                observable: m.observable,
                error: m.error.as_ref().ok().copied(),
                order: None,
                reference: m.reference,
                note: m.error.err().unwrap_or_default(),
            }));
        }
    }
    fit_orders(&mut rows);
    Ok(rows)
}

/// Every case at one scheme and n.
fn measure_point(scene: &ValidScene, references: &[multi::Reference]) -> Vec<Measurement> {
    let mut out = binary::head_on(scene);
    out.extend(binary::oblique(scene));
    out.extend(multi::measure(scene, references));
    out
}

/// The rows of a point whose scene was refused: one per observable, each naming the reason.
fn refused(scene: &Scene, error: SceneError) -> Vec<Measurement> {
    let message = format!("refused: {error}");
    let mut names = binary::case_names(scene);
    names.extend(multi::case_names());
    names
        .into_iter()
        .map(|(case, observable, reference)| Measurement {
            case,
            observable,
            error: Err(message.clone()),
            reference,
        })
        .collect()
}

/// Fills `order` in every row from the rows of the same case, scheme and observable.
pub fn fit_orders(rows: &mut [AccuracyRow]) {
    let key = |r: &AccuracyRow| (r.case.clone(), r.scheme, r.observable);
    let keys: Vec<_> = rows.iter().map(key).collect();
    for k in &keys {
        let points: Vec<(f64, f64)> = rows
            .iter()
            .filter(|r| &key(r) == k)
            .filter_map(|r| r.error.filter(|e| *e > ORDER_FLOOR).map(|e| (r.dt, e)))
            .collect();
        let order = order_of(&points);
        for r in rows.iter_mut().filter(|r| &key(r) == k) {
            r.order = order;
        }
    }
}

/// Least-squares slope of ln(error) against ln(dt) over `(dt, error)` points with positive,
/// finite values; None for fewer than three such points.
pub fn order_of(points: &[(f64, f64)]) -> Option<f64> {
    let logs: Vec<(f64, f64)> = points
        .iter()
        .filter(|(dt, e)| *dt > 0.0 && *e > 0.0 && e.is_finite())
        .map(|(dt, e)| (dt.ln(), e.ln()))
        .collect();
    if logs.len() < 3 {
        return None;
    }
    let k = logs.len() as f64;
    let (mx, my) = (
        logs.iter().map(|p| p.0).sum::<f64>() / k,
        logs.iter().map(|p| p.1).sum::<f64>() / k,
    );
    let sxx: f64 = logs.iter().map(|p| (p.0 - mx).powi(2)).sum();
    let sxy: f64 = logs.iter().map(|p| (p.0 - mx) * (p.1 - my)).sum();
    (sxx > 0.0).then(|| sxy / sxx)
}

/// The table for the terminal: case, observable, and per scheme the errors at each n and
/// the order.
pub fn table(rows: &[AccuracyRow]) -> String {
    let mut steps: Vec<f64> = Vec::new();
    for r in rows {
        if !steps.contains(&r.n) {
            steps.push(r.n);
        }
    }
    let mut out = format!("{:<28} {:<17} {:<16}", "case", "observable", "scheme");
    for n in &steps {
        out += &format!(" {:>9}", format!("n={n}"));
    }
    out += "   order\n";
    let mut seen: Vec<(String, &str, &str)> = Vec::new();
    for r in rows {
        let key = (r.case.clone(), r.observable, r.scheme);
        if seen.contains(&key) {
            continue;
        }
        out += &format!("{:<28} {:<17} {:<16}", r.case, r.observable, r.scheme);
        for n in &steps {
            let cell = rows
                .iter()
                .find(|x| (x.case.clone(), x.observable, x.scheme) == key && x.n == *n)
                .and_then(|x| x.error)
                .map_or("-".to_string(), |e| format!("{e:.2e}"));
            out += &format!(" {cell:>9}");
        }
        out += &format!(
            "   {}\n",
            r.order.map_or("-".to_string(), |o| format!("{o:.2}"))
        );
        seen.push(key);
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_order_of_errors_proportional_to_dt_squared_is_two() {
        let points: Vec<(f64, f64)> = [1e-6, 4e-7, 2e-7, 1e-7]
            .iter()
            .map(|&dt| (dt, 3.0 * dt * dt))
            .collect();
        let order = order_of(&points).unwrap();
        assert!((order - 2.0).abs() < 1e-12, "{order}");
    }

    #[test]
    fn round_off_errors_and_too_few_points_give_no_order() {
        assert_eq!(order_of(&[(1e-6, 1e-3), (1e-7, 1e-4)]), None);
        let mut rows: Vec<AccuracyRow> = [1e-6, 5e-7, 2e-7]
            .iter()
            .map(|&dt| AccuracyRow {
                case: "c".into(),
                scheme: "velocity_verlet",
                n: 2e-5 / dt,
                dt,
                observable: "restitution",
                error: Some(1e-13),
                order: Some(9.0),
                reference: "closed form",
                note: String::new(),
            })
            .collect();
        fit_orders(&mut rows);
        assert!(rows.iter().all(|r| r.order.is_none()));
    }
}
