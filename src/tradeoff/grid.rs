//! The trade-off's sweep over its grid: every (collision time, steps per collision, scheme)
//! point of the native engine, and the same dt sweep for LIGGGHTS and YADE at the scene's
//! collision time, each with its errors and its measured cost.

use super::pareto::mark_pareto_front;
use crate::codes::Code;
use crate::ensemble;
use crate::impact::restitution::{self, ImpactErrors};
use crate::impact::setup::ImpactSetup;
use crate::scene::{Integrator, Scene};
use crate::stats::{Cut, Species, VelocityKind};
use crate::timing;
use crate::valid::ValidScene;
use serde::Serialize;

/// What to sweep and for how long; durations in simulated seconds.
#[derive(Debug, Clone, PartialEq)]
pub struct GridConfig {
    /// n of dt = t_c / n.
    pub steps_per_collision: Vec<f64>,
    /// Collision times t_c (s); each gets its own k_n, gamma_n from the same restitutions.
    pub collision_times: Vec<f64>,
    /// Native schemes.
    pub integrators: Vec<Integrator>,
    /// Impacts per pair at different onset phases.
    pub phases: usize,
    /// Simulated seconds of each native cost measurement (one unrecorded run).
    pub cost_seconds: f64,
    /// Settling time before recording in each short ensemble (s); 0 with `ensemble_sample`
    /// 0 skips the ensembles.
    pub ensemble_settle: f64,
    /// Recorded time per run of each short ensemble (s); 0 skips the ensembles.
    pub ensemble_sample: f64,
    /// Runs per short ensemble.
    pub ensemble_runs: u64,
    /// External codes swept at the scene's collision time (LIGGGHTS, YADE).
    pub external: Vec<Code>,
    /// Simulated seconds of each external cost measurement.
    pub external_cost_seconds: f64,
}

impl Default for GridConfig {
    /// The default sweep (a few minutes on s46): n in 5, 10, 15, 25, 50, 100; t_c in 1e-4,
    /// 2e-5, 5e-6 s; every native scheme; 4 phases; 0.1 s cost runs; 2 ensembles of 0.2 + 0.5 s;
    /// LIGGGHTS and YADE with 0.05 s cost runs.
    fn default() -> Self {
        GridConfig {
            steps_per_collision: vec![5.0, 10.0, 15.0, 25.0, 50.0, 100.0],
            collision_times: vec![1e-4, 2e-5, 5e-6],
            integrators: Integrator::ALL.to_vec(),
            phases: 4,
            cost_seconds: 0.1,
            ensemble_settle: 0.2,
            ensemble_sample: 0.5,
            ensemble_runs: crate::stats::MIN_RUNS as u64,
            external: vec![Code::Liggghts, Code::Yade],
            external_cost_seconds: 0.05,
        }
    }
}

/// Camera-velocity statistics of one group of a short ensemble.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
struct GroupStat {
    f: Option<f64>,
    f_err: Option<f64>,
    v2: Option<f64>,
    v2_err: Option<f64>,
}

/// One point of the sweep: one code, scheme, t_c and dt, its errors and its cost.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct TradeoffPoint {
    /// "native", "liggghts" or "yade".
    pub code: &'static str,
    /// "velocity_verlet" or "onset_resolved".
    pub scheme: &'static str,
    /// Collision time t_c (s).
    pub collision_time: f64,
    /// n of dt = t_c / n.
    pub steps_per_collision: f64,
    /// Time step (s).
    pub dt: f64,
    /// Largest relative restitution error over pairs and phases.
    pub restitution_worst: Option<f64>,
    /// Root mean square relative restitution error over pairs and phases.
    pub restitution_rms: Option<f64>,
    /// Pair with the largest restitution error.
    pub worst_pair: Option<&'static str>,
    /// Worst |1 - E_after/E_before| of frictionless elastic impacts (native only).
    pub energy_error: Option<f64>,
    /// Measured cost: wall seconds per simulated second of the scene.
    pub cost: Option<f64>,
    /// Tracer flatness F = <v^4>/<v^2>^2 of camera velocities in the short ensemble.
    pub tracer_f: Option<f64>,
    /// Its standard error, the ensemble's quoted error (`crate::stats::plateau`: the scatter
    /// of its K >= 4 runs, else a blocking plateau, else none); all `_err` columns alike.
    pub tracer_f_err: Option<f64>,
    /// Tracer <v^2> of camera velocities (m^2/s^2).
    pub tracer_v2: Option<f64>,
    /// Its standard error (m^2/s^2).
    pub tracer_v2_err: Option<f64>,
    /// Lower-layer flatness F.
    pub lower_f: Option<f64>,
    /// Its standard error.
    pub lower_f_err: Option<f64>,
    /// Lower-layer <v^2> (m^2/s^2).
    pub lower_v2: Option<f64>,
    /// Its standard error (m^2/s^2).
    pub lower_v2_err: Option<f64>,
    /// Tracer F minus the reference point's.
    pub tracer_f_dev: Option<f64>,
    /// Its error, both error bars in quadrature.
    pub tracer_f_dev_err: Option<f64>,
    /// Lower-layer F minus the reference point's.
    pub lower_f_dev: Option<f64>,
    /// Its error.
    pub lower_f_dev_err: Option<f64>,
    /// Tracer <v^2> / reference - 1.
    pub tracer_v2_rel_dev: Option<f64>,
    /// Its error.
    pub tracer_v2_rel_dev_err: Option<f64>,
    /// Lower-layer <v^2> / reference - 1.
    pub lower_v2_rel_dev: Option<f64>,
    /// Its error.
    pub lower_v2_rel_dev_err: Option<f64>,
    /// One-minute load average of the machine when the cost was measured (from
    /// /proc/loadavg; None elsewhere): above the core count, wall times are inflated.
    pub load_average: Option<f64>,
    /// On the Pareto front of (restitution_worst, cost) over all points.
    pub pareto: bool,
    /// Why a measurement is missing (refused scene, blow-up, code error), empty otherwise.
    pub note: String,
}

/// What went wrong in a sweep that cannot continue.
#[derive(Debug, thiserror::Error)]
pub enum TradeoffError {
    /// The base scene does not validate.
    #[error("scene: {0}")]
    Scene(crate::scene::SceneError),
}

/// The cause is shown in the message, not chained as a source (which would print it twice).
impl From<crate::scene::SceneError> for TradeoffError {
    fn from(e: crate::scene::SceneError) -> Self {
        TradeoffError::Scene(e)
    }
}

/// The scene at one sweep point: collision time `tc` (s), dt = tc / `n`, scheme `integrator`.
pub fn point_scene(
    scene: &Scene,
    tc: f64,
    n: f64,
    integrator: Integrator,
) -> Result<ValidScene, crate::scene::SceneError> {
    let mut s = scene.clone();
    s.contact.collision_time = tc;
    s.time.dt = None;
    s.time.steps_per_collision = Some(n);
    s.time.integrator = integrator;
    s.validated()
}

pub(crate) fn scheme_name(integrator: Integrator) -> &'static str {
    integrator.name()
}

fn empty_point(code: &'static str, scheme: &'static str, tc: f64, n: f64) -> TradeoffPoint {
    TradeoffPoint {
        code,
        scheme,
        collision_time: tc,
        steps_per_collision: n,
        dt: tc / n,
        restitution_worst: None,
        restitution_rms: None,
        worst_pair: None,
        energy_error: None,
        cost: None,
        tracer_f: None,
        tracer_f_err: None,
        tracer_v2: None,
        tracer_v2_err: None,
        lower_f: None,
        lower_f_err: None,
        lower_v2: None,
        lower_v2_err: None,
        tracer_f_dev: None,
        tracer_f_dev_err: None,
        lower_f_dev: None,
        lower_f_dev_err: None,
        tracer_v2_rel_dev: None,
        tracer_v2_rel_dev_err: None,
        lower_v2_rel_dev: None,
        lower_v2_rel_dev_err: None,
        load_average: None,
        pareto: false,
        note: String::new(),
    }
}

/// The one-minute load average, where /proc/loadavg exists.
pub fn load_average() -> Option<f64> {
    let text = std::fs::read_to_string("/proc/loadavg").ok()?;
    text.split_whitespace().next()?.parse().ok()
}

fn note(point: &mut TradeoffPoint, what: &str, err: impl std::fmt::Display) {
    if !point.note.is_empty() {
        point.note.push_str("; ");
    }
    point.note.push_str(&format!("{what}: {err}"));
}

fn set_impact_errors(point: &mut TradeoffPoint, errors: &ImpactErrors) {
    point.restitution_worst = Some(errors.worst);
    point.restitution_rms = Some(errors.rms);
    point.worst_pair = Some(errors.worst_pair);
}

/// Runs the sweep on `scene`, telling `log` what it does; a point that fails keeps the reason
/// in its `note` and the sweep goes on.
pub fn run(
    scene: &Scene,
    config: &GridConfig,
    log: &mut dyn FnMut(&str),
) -> Result<Vec<TradeoffPoint>, TradeoffError> {
    scene.validate()?;
    let mut points = Vec::new();
    for &tc in &config.collision_times {
        for &integrator in &config.integrators {
            for &n in &config.steps_per_collision {
                log(&format!(
                    "native {} t_c = {tc:.1e} s, n = {n}",
                    scheme_name(integrator)
                ));
                points.push(native_point(scene, config, tc, n, integrator));
            }
        }
    }
    compare_with_reference(&mut points);
    for &code in &config.external {
        for &n in &config.steps_per_collision {
            log(&format!(
                "{} t_c = {:.1e} s, n = {n}",
                code.name(),
                scene.contact.collision_time
            ));
            points.push(external_point(scene, config, code, n));
        }
    }
    let front = mark_pareto_front(
        &points
            .iter()
            .map(|p| {
                (
                    p.restitution_worst.unwrap_or(f64::NAN),
                    p.cost.unwrap_or(f64::NAN),
                )
            })
            .collect::<Vec<_>>(),
    );
    for (p, on) in points.iter_mut().zip(front) {
        p.pareto = on;
    }
    Ok(points)
}

fn native_point(
    scene: &Scene,
    config: &GridConfig,
    tc: f64,
    n: f64,
    integrator: Integrator,
) -> TradeoffPoint {
    let mut point = empty_point("native", scheme_name(integrator), tc, n);
    let s = match point_scene(scene, tc, n, integrator) {
        Ok(s) => s,
        Err(e) => {
            note(&mut point, "refused", e);
            return point;
        }
    };
    point.dt = s.dt();
    let setups = restitution::setups(&s, config.phases);
    match restitution::native_restitutions(&s, &setups) {
        Ok(e) => set_impact_errors(&mut point, &restitution::restitution_errors(&setups, &e)),
        Err(e) => note(&mut point, "impact", e),
    }
    let elastic = restitution::elastic_frictionless(&s)
        .map_err(|e| e.to_string())
        .and_then(|elastic| {
            let setups = restitution::setups(&elastic, config.phases);
            restitution::native_restitutions(&elastic, &setups).map_err(|e| e.to_string())
        });
    match elastic {
        Ok(e) => point.energy_error = Some(restitution::energy_error(&e)),
        Err(e) => note(&mut point, "elastic impact", e),
    }
    point.load_average = load_average();
    match timing::native(&s, &s.name, config.cost_seconds, 1) {
        Ok(row) => point.cost = Some(row.wall_per_simulated_second),
        Err(e) => note(&mut point, "cost run", e),
    }
    if config.ensemble_sample > 0.0 && config.ensemble_runs > 0 {
        short_ensemble(&mut point, &s, config);
    }
    point
}

fn short_ensemble(point: &mut TradeoffPoint, scene: &Scene, config: &GridConfig) {
    let mut s = scene.clone();
    s.time.settle = config.ensemble_settle;
    s.time.transient = 0.0;
    s.time.sample = config.ensemble_sample;
    let s = match s.validated() {
        Ok(s) => s,
        Err(e) => return note(point, "ensemble", e),
    };
    match ensemble::run(&s, Code::Native, config.ensemble_runs, &|_| {}, None) {
        Ok(ens) => {
            let stat = |species| {
                ens.summary
                    .group(VelocityKind::Camera, species, Cut::All)
                    .map(|g| GroupStat {
                        f: Some(g.flatness).filter(|f| f.is_finite()),
                        f_err: g.quoted.flatness_err,
                        v2: Some(g.mean_v2).filter(|v| v.is_finite()),
                        v2_err: g.quoted.mean_v2_err,
                    })
                    .unwrap_or_default()
            };
            let (t, l) = (stat(Species::Tracer), stat(Species::Lower));
            (point.tracer_f, point.tracer_f_err) = (t.f, t.f_err);
            (point.tracer_v2, point.tracer_v2_err) = (t.v2, t.v2_err);
            (point.lower_f, point.lower_f_err) = (l.f, l.f_err);
            (point.lower_v2, point.lower_v2_err) = (l.v2, l.v2_err);
        }
        Err(e) => note(point, "ensemble", e),
    }
}

/// Fills the deviation columns against the reference: the native point with the smallest dt
/// that has statistics (onset_resolved first on a tie).
fn compare_with_reference(points: &mut [TradeoffPoint]) {
    let reference = points
        .iter()
        .filter(|p| p.tracer_f.is_some() && p.lower_f.is_some())
        .min_by(|a, b| {
            a.dt.total_cmp(&b.dt)
                .then_with(|| (b.scheme == "onset_resolved").cmp(&(a.scheme == "onset_resolved")))
        })
        .cloned();
    let Some(r) = reference else { return };
    for p in points.iter_mut() {
        let (df, dfe) = difference(p.tracer_f, p.tracer_f_err, r.tracer_f, r.tracer_f_err);
        (p.tracer_f_dev, p.tracer_f_dev_err) = (df, dfe);
        let (df, dfe) = difference(p.lower_f, p.lower_f_err, r.lower_f, r.lower_f_err);
        (p.lower_f_dev, p.lower_f_dev_err) = (df, dfe);
        let (dv, dve) = ratio_minus_one(p.tracer_v2, p.tracer_v2_err, r.tracer_v2, r.tracer_v2_err);
        (p.tracer_v2_rel_dev, p.tracer_v2_rel_dev_err) = (dv, dve);
        let (dv, dve) = ratio_minus_one(p.lower_v2, p.lower_v2_err, r.lower_v2, r.lower_v2_err);
        (p.lower_v2_rel_dev, p.lower_v2_rel_dev_err) = (dv, dve);
    }
}

/// a - b and its error sqrt(ea^2 + eb^2).
fn difference(
    a: Option<f64>,
    ea: Option<f64>,
    b: Option<f64>,
    eb: Option<f64>,
) -> (Option<f64>, Option<f64>) {
    let d = a.zip(b).map(|(a, b)| a - b);
    let e = ea.zip(eb).map(|(x, y)| x.hypot(y));
    (d, e.filter(|_| d.is_some()))
}

/// a / b - 1 and its first-order error (a/b) sqrt((ea/a)^2 + (eb/b)^2).
fn ratio_minus_one(
    a: Option<f64>,
    ea: Option<f64>,
    b: Option<f64>,
    eb: Option<f64>,
) -> (Option<f64>, Option<f64>) {
    let Some((a, b)) = a.zip(b).filter(|(_, b)| *b > 0.0) else {
        return (None, None);
    };
    let e = ea.zip(eb).map(|(ea, eb)| a / b * (ea / a).hypot(eb / b));
    (Some(a / b - 1.0), e)
}

fn external_point(scene: &Scene, config: &GridConfig, code: Code, n: f64) -> TradeoffPoint {
    let tc = scene.contact.collision_time;
    let mut point = empty_point(code.name(), "velocity_verlet", tc, n);
    let s = match point_scene(scene, tc, n, Integrator::VelocityVerlet) {
        Ok(s) => s,
        Err(e) => {
            note(&mut point, "refused", e);
            return point;
        }
    };
    point.dt = s.dt();
    point.load_average = load_average();
    let setups = restitution::setups(&s, impact_phases(code, config));
    match external_restitutions(code, &s, &setups) {
        Ok(e) => set_impact_errors(&mut point, &restitution::restitution_errors(&setups, &e)),
        Err(e) => note(&mut point, "impact", e),
    }
    match external_cost(code, &s, config.external_cost_seconds) {
        Ok(cost) => point.cost = Some(cost),
        Err(e) => note(&mut point, "cost run", e),
    }
    point
}

/// Contact phases of a code's impacts: the sweep's, or one where the code's harness always
/// starts the contact at the same point of a step ([`crate::codes::Capabilities`]).
fn impact_phases(code: Code, config: &GridConfig) -> usize {
    if code.capabilities().impacts_depend_on_phase {
        config.phases
    } else {
        1
    }
}

/// The restitution `code` measures for each impact of `setups`, in order; an impact the code
/// cannot express is an error naming its pair.
fn external_restitutions(
    code: Code,
    scene: &ValidScene,
    setups: &[ImpactSetup],
) -> Result<Vec<f64>, String> {
    let cases: Vec<(&ValidScene, ImpactSetup)> = setups.iter().map(|&u| (scene, u)).collect();
    let outcomes = code.sim().impacts(&cases).map_err(|e| e.to_string())?;
    outcomes
        .into_iter()
        .zip(setups)
        .map(|(outcome, setup)| {
            outcome
                .map(|o| o.restitution)
                .map_err(|why| format!("{}: {why}", setup.kind.field()))
        })
        .collect()
}

/// Wall seconds per simulated second of one run of `scene` by `code`, `seconds` simulated
/// seconds long (the code's own timing of its step loop, [`bench::timing_scene`]).
fn external_cost(code: Code, scene: &ValidScene, seconds: f64) -> Result<f64, String> {
    let timed = timing::timing_scene(scene, seconds);
    let mut sink = |_: &crate::trajectory::TrajectoryHeader, _: &crate::trajectory::Frame| {};
    let record = code
        .sim()
        .run(&timed, 0, &mut sink, &mut |_| {})
        .map_err(|e| e.to_string())?;
    Ok(record.wall_seconds / (record.steps as f64 * timed.dt()))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn deviations_combine_error_bars_in_quadrature() {
        let (d, e) = difference(Some(3.0), Some(0.3), Some(2.0), Some(0.4));
        assert_eq!(d, Some(1.0));
        assert!((e.unwrap() - 0.5).abs() < 1e-12);
        let (r, re) = ratio_minus_one(Some(2.0), Some(0.2), Some(1.0), Some(0.1));
        assert_eq!(r, Some(1.0));
        assert!((re.unwrap() - 2.0 * 0.02f64.sqrt()).abs() < 1e-12);
        assert_eq!(
            difference(None, Some(1.0), Some(1.0), Some(1.0)),
            (None, None)
        );
    }
}
