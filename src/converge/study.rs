//! A study's verdicts: per observable the fit ([`super::fit`]), the bias at the scene's own
//! dt with its error, a [`Verdict`] against a [`Tolerance`], and the largest dt within it;
//! where no fit holds, the finest point instead of a limit. Written as a text table,
//! `converge.json`, `converge.csv` and `converge.svg`.

use super::fit::{self, PowerFit, Sample};
use super::{LadderPoint, Observable};
use serde::Serialize;
use std::path::Path;

/// The tolerance of the verdicts: relative for <v^2>, absolute for F.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Tolerance {
    /// This many standard errors of the scene-dt point (the default: 0.5).
    Sigmas(f64),
    /// This value (a fraction for <v^2>, an absolute F).
    Value(f64),
}

impl Default for Tolerance {
    fn default() -> Tolerance {
        Tolerance::Sigmas(0.5)
    }
}

impl std::str::FromStr for Tolerance {
    type Err = String;

    /// `0.5sigma` (standard errors of the scene-dt point) or a number (relative for <v^2>,
    /// absolute for F), finite and > 0.
    fn from_str(text: &str) -> Result<Tolerance, String> {
        let (number, sigmas) = match text.strip_suffix("sigma") {
            Some(n) => (n, true),
            None => (text, false),
        };
        let value: f64 = number
            .trim()
            .parse()
            .ok()
            .filter(|v: &f64| v.is_finite() && *v > 0.0)
            .ok_or_else(|| {
                format!("`{text}`: give a number > 0 (relative for <v^2>, absolute for F) or Ksigma, e.g. 0.5sigma")
            })?;
        Ok(match sigmas {
            true => Tolerance::Sigmas(value),
            false => Tolerance::Value(value),
        })
    }
}

impl Tolerance {
    /// In words, for the table's note.
    pub fn describe(self) -> String {
        match self {
            Tolerance::Sigmas(0.5) => {
                "half the standard error of the scene-dt point (the default)".to_string()
            }
            Tolerance::Sigmas(k) => format!("{k} standard errors of the scene-dt point"),
            Tolerance::Value(v) => format!("{v} (relative for <v^2>, absolute for F)"),
        }
    }
}

/// What the data say of one observable at the scene's dt.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Verdict {
    /// |bias| + 2 sigma <= tolerance.
    Converged,
    /// |bias| - 2 sigma > tolerance.
    NotConverged,
    /// Neither: the data cannot tell.
    Undecided,
    /// No fit (fewer than three points) or none that holds: no bias is quoted.
    NoFit,
}

impl Verdict {
    /// For the table.
    pub fn words(self) -> &'static str {
        match self {
            Verdict::Converged => "converged",
            Verdict::NotConverged => "not converged",
            Verdict::Undecided => "undecided",
            Verdict::NoFit => "no fit",
        }
    }
}

/// One observable's result: a row of converge.csv and an entry of converge.json. Units:
/// <v^2> values in m^2/s^2 and its bias, tolerance and differences as fractions of the
/// value; F absolute; dt in s.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct ObservableResult {
    /// `lower_v2`, `lower_F`, `tracer_v2`, `tracer_F`.
    pub observable: &'static str,
    /// `relative` (<v^2>) or `absolute` (F): the units of bias, tolerance and differences.
    pub bias_units: &'static str,
    /// Points in the fit.
    pub points: usize,
    /// The limit L as dt -> 0 (only when a fit holds).
    pub limit: Option<f64>,
    /// Its standard error (from the fit's covariance).
    pub limit_err: Option<f64>,
    /// The order p (fitted, or 1 assumed with three points; only when a fit holds).
    pub order: Option<f64>,
    /// Its standard error (from the covariance; none when assumed).
    pub order_err: Option<f64>,
    /// Whether the order was assumed 1 (three points, or an order the data do not resolve).
    pub order_assumed: bool,
    /// The fit's chi^2 (whether or not it holds).
    pub chi2: Option<f64>,
    /// Its degrees of freedom.
    pub dof: Option<usize>,
    /// Its p-value.
    pub fit_p_value: Option<f64>,
    /// Whether the fit holds (p-value >= [`fit::FIT_HOLDS_P`]).
    pub fit_holds: bool,
    /// Why no limit is quoted (no error to weight by, too few points, a fit that does not
    /// hold); empty when one is.
    pub no_fit_reason: Option<String>,
    /// t_c / dt of the scene's own dt.
    pub scene_steps_per_collision: f64,
    /// The scene-dt point's value.
    pub scene_value: f64,
    /// Its standard error.
    pub scene_err: Option<f64>,
    /// The tolerance of the verdict.
    pub tolerance: Option<f64>,
    /// The fitted bias y(dt) - L at the scene's dt (only when a fit holds).
    pub bias: Option<f64>,
    /// Its standard error.
    pub bias_err: Option<f64>,
    /// `converged`, `not_converged`, `undecided` or `no_fit`.
    pub verdict: Verdict,
    /// The largest dt at which the fitted bias is within the tolerance (s).
    pub largest_dt_s: Option<f64>,
    /// The same as steps per collision, rounded up (extrapolated when below the coarsest
    /// point's).
    pub smallest_steps_per_collision: Option<f64>,
    /// t_c / dt of the finest point.
    pub finest_steps_per_collision: f64,
    /// The finest point's value.
    pub finest_value: f64,
    /// Its standard error.
    pub finest_err: Option<f64>,
    /// The finest point less the scene-dt point.
    pub finest_minus_scene: f64,
    /// Its standard error (both points' in quadrature).
    pub finest_minus_scene_err: Option<f64>,
}

/// A point of the study as converge.json lists it.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct PointRow {
    /// Where it came from.
    pub source: String,
    /// t_c / dt.
    pub steps_per_collision: f64,
    /// dt (s).
    pub dt_s: f64,
    /// Runs merged.
    pub runs: u64,
    /// Recorded time of each run (s).
    pub sample_s: f64,
    /// Lower <v^2> (m^2/s^2).
    pub lower_v2: f64,
    /// Its error.
    pub lower_v2_err: Option<f64>,
    /// Lower F.
    pub lower_f: f64,
    /// Its error.
    pub lower_f_err: Option<f64>,
    /// Tracer <v^2> (m^2/s^2).
    pub tracer_v2: f64,
    /// Its error.
    pub tracer_v2_err: Option<f64>,
    /// Tracer F.
    pub tracer_f: f64,
    /// Its error.
    pub tracer_f_err: Option<f64>,
}

/// A whole study.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Study {
    /// The scene's name.
    pub scene: String,
    /// Its collision time t_c (s).
    pub collision_time_s: f64,
    /// The tolerance rule, in words.
    pub tolerance_rule: String,
    /// The p-value at and above which a fit holds.
    pub fit_holds_p: f64,
    /// The points, finest dt last.
    pub points: Vec<PointRow>,
    /// One result per observable.
    pub observables: Vec<ObservableResult>,
    /// The fits that hold, for the figure (not serialised).
    #[serde(skip)]
    pub fits: Vec<Option<PowerFit>>,
}

impl Study {
    /// The study of `points` (at least two, distinct dt), judged at `scene_n` steps per
    /// collision (one of the points) with `tolerance`.
    pub fn of(
        mut points: Vec<LadderPoint>,
        scene_n: f64,
        tolerance: Tolerance,
    ) -> anyhow::Result<Study> {
        anyhow::ensure!(
            points.len() >= 2,
            "a dt study needs at least two points, got {}",
            points.len()
        );
        points.sort_by(|a, b| b.dt().total_cmp(&a.dt()));
        let scene_index = points
            .iter()
            .position(|p| (p.steps_per_collision() - scene_n).abs() <= 1e-9 * scene_n)
            .ok_or_else(|| {
                anyhow::anyhow!(
                    "no point is at the scene's own {} = {scene_n}",
                    super::LADDER_PATH
                )
            })?;
        let mut observables = Vec::new();
        let mut fits = Vec::new();
        for observable in Observable::ALL {
            let (result, fit) = judge(&points, scene_index, observable, tolerance);
            observables.push(result);
            fits.push(fit);
        }
        let first = &points[0];
        Ok(Study {
            scene: first.scene.name.clone(),
            collision_time_s: first.scene.contact.collision_time,
            tolerance_rule: tolerance.describe(),
            fit_holds_p: fit::FIT_HOLDS_P,
            points: points.iter().map(point_row).collect(),
            observables,
            fits,
        })
    }
}

fn point_row(p: &LadderPoint) -> PointRow {
    let m = |o| p.get(o);
    PointRow {
        source: p.source.clone(),
        steps_per_collision: p.steps_per_collision(),
        dt_s: p.dt(),
        runs: p.runs,
        sample_s: p.scene.time.sample,
        lower_v2: m(Observable::LowerV2).value,
        lower_v2_err: m(Observable::LowerV2).err,
        lower_f: m(Observable::LowerF).value,
        lower_f_err: m(Observable::LowerF).err,
        tracer_v2: m(Observable::TracerV2).value,
        tracer_v2_err: m(Observable::TracerV2).err,
        tracer_f: m(Observable::TracerF).value,
        tracer_f_err: m(Observable::TracerF).err,
    }
}

/// The fit samples of one observable, or the first point without a standard error (it
/// cannot be weighted).
fn samples(points: &[LadderPoint], observable: Observable) -> Result<Vec<Sample>, String> {
    points
        .iter()
        .map(|p| {
            let m = p.get(observable);
            match m.err.filter(|e| *e > 0.0 && e.is_finite()) {
                Some(err) => Ok(Sample {
                    h: p.dt(),
                    y: m.value,
                    err,
                }),
                None => Err(format!(
                    "no standard error at n = {} (too few runs or too short: add runs with \
                     --extend)",
                    p.steps_per_collision()
                )),
            }
        })
        .collect()
}

/// `value` in the observable's bias units against `reference` (relative: a fraction of it).
fn in_bias_units(observable: Observable, value: f64, reference: f64) -> f64 {
    match observable.relative() {
        true => value / reference,
        false => value,
    }
}

/// Why no limit is quoted, if none is: no error to weight by, too few points, or a fit
/// that does not hold.
fn no_fit_reason(
    samples: &Result<Vec<Sample>, String>,
    fitted: Option<&PowerFit>,
) -> Option<String> {
    match (samples, fitted) {
        (Err(why), _) => Some(why.clone()),
        (Ok(_), None) => Some(format!(
            "no fit (fewer than {} points)",
            fit::MIN_POINTS_FOR_FIT
        )),
        (Ok(_), Some(f)) if !f.holds() => Some(format!(
            "no fit holds (chi^2 = {:.2}, {} dof, p = {:.2e} < {})",
            f.chi2,
            f.dof,
            f.p_value(),
            fit::FIT_HOLDS_P
        )),
        _ => None,
    }
}

/// One observable's result and the fit that holds, if any.
fn judge(
    points: &[LadderPoint],
    scene_index: usize,
    observable: Observable,
    tolerance: Tolerance,
) -> (ObservableResult, Option<PowerFit>) {
    let collision_time = points[0].scene.contact.collision_time;
    let samples = samples(points, observable);
    let scene_point = &points[scene_index];
    let finest_point = points.last().expect("two points or more");
    let (scene, finest) = (scene_point.get(observable), finest_point.get(observable));
    let scene_h = scene_point.dt();
    let tolerance_value = match tolerance {
        Tolerance::Sigmas(k) => scene
            .err
            .map(|e| in_bias_units(observable, k * e, scene.value)),
        Tolerance::Value(v) => Some(v),
    };
    let difference_err = scene.err.zip(finest.err).map(|(a, b)| a.hypot(b));
    let fitted = samples.as_ref().ok().and_then(|s| fit::fit(s));
    let holding = fitted.clone().filter(PowerFit::holds);
    let bias = holding
        .as_ref()
        .map(|f| f.bias(scene_h, observable.relative()));
    let verdict = match (bias, tolerance_value) {
        (Some((b, Some(e))), Some(tol)) if b.abs() + 2.0 * e <= tol => Verdict::Converged,
        (Some((b, Some(e))), Some(tol)) if b.abs() - 2.0 * e > tol => Verdict::NotConverged,
        (Some(_), _) => Verdict::Undecided,
        (None, _) => Verdict::NoFit,
    };
    let largest_dt = holding
        .as_ref()
        .zip(tolerance_value)
        .and_then(|(f, tol)| f.largest_h_within(tol, observable.relative()));
    let result = ObservableResult {
        observable: observable.name(),
        bias_units: if observable.relative() {
            "relative"
        } else {
            "absolute"
        },
        points: points.len(),
        limit: holding.as_ref().map(|f| f.limit),
        limit_err: holding.as_ref().and_then(PowerFit::limit_err),
        order: holding.as_ref().map(|f| f.order),
        order_err: holding.as_ref().and_then(PowerFit::order_err),
        order_assumed: fitted.as_ref().is_some_and(|f| !f.order_fitted),
        chi2: fitted.as_ref().map(|f| f.chi2),
        dof: fitted.as_ref().map(|f| f.dof),
        fit_p_value: fitted.as_ref().map(PowerFit::p_value),
        fit_holds: holding.is_some(),
        no_fit_reason: no_fit_reason(&samples, fitted.as_ref()),
        scene_steps_per_collision: collision_time / scene_h,
        scene_value: scene.value,
        scene_err: scene.err,
        tolerance: tolerance_value,
        bias: bias.map(|b| b.0),
        bias_err: bias.and_then(|b| b.1),
        verdict,
        largest_dt_s: largest_dt,
        smallest_steps_per_collision: largest_dt.map(|h| (collision_time / h).ceil()),
        finest_steps_per_collision: finest_point.steps_per_collision(),
        finest_value: finest.value,
        finest_err: finest.err,
        finest_minus_scene: in_bias_units(observable, finest.value - scene.value, scene.value),
        finest_minus_scene_err: difference_err
            .map(|e| in_bias_units(observable, e, scene.value.abs())),
    };
    (result, holding)
}

/// `x +- e` in the observable's units: a percentage for relative ones.
fn plus_minus(relative: bool, x: Option<f64>, e: Option<f64>) -> String {
    match (x, relative) {
        (None, _) => "-".to_string(),
        (Some(x), true) => match e {
            Some(e) => format!("{:+.2} +- {:.2} %", 100.0 * x, 100.0 * e),
            None => format!("{:+.2} %", 100.0 * x),
        },
        (Some(x), false) => match e {
            Some(e) => format!("{x:+.4} +- {e:.4}"),
            None => format!("{x:+.4}"),
        },
    }
}

/// A value with its error, in 4 significant digits.
fn value_err(x: Option<f64>, e: Option<f64>) -> String {
    match (x, e) {
        (Some(x), Some(e)) => format!("{x:.4e} +- {e:.1e}"),
        (Some(x), None) => format!("{x:.4e}"),
        _ => "-".to_string(),
    }
}

/// The smallest n within the tolerance; "<= n" when it lies below the coarsest point, and
/// marked `*` beyond the finest (both the fit extrapolated).
fn needed(o: &ObservableResult, coarsest: f64) -> String {
    match o.smallest_steps_per_collision {
        None => "-".to_string(),
        Some(n) if n < coarsest => format!("<= {coarsest}"),
        Some(n) if n > o.finest_steps_per_collision => format!("{n}*"),
        Some(n) => format!("{n}"),
    }
}

/// The text table of `study` (what `bilayer converge` prints).
pub fn text_table(study: &Study) -> String {
    let mut out = format!(
        "dt study of {} (t_c = {} s): {} point(s), {} = {}\n",
        study.scene,
        study.collision_time_s,
        study.points.len(),
        super::LADDER_PATH,
        study
            .points
            .iter()
            .map(|p| format!("{}", p.steps_per_collision))
            .collect::<Vec<_>>()
            .join(", ")
    );
    out.push_str(&format!(
        "{:13} {:>22} {:>15} {:>17} {:>20} {:>13} {:14} {:>7}\n",
        "observable",
        "limit L",
        "order p",
        "chi2/dof (p)",
        "bias at scene dt",
        "tolerance",
        "verdict",
        "n needed"
    ));
    let coarsest = study.points.first().map_or(0.0, |p| p.steps_per_collision);
    for (o, kind) in study.observables.iter().zip(Observable::ALL) {
        let relative = kind.relative();
        let order = match (o.order, o.order_assumed) {
            (Some(_), true) => "1 (assumed)".to_string(),
            (Some(p), false) => match o.order_err {
                Some(e) => format!("{p:.2} +- {e:.2}"),
                None => format!("{p:.2}"),
            },
            (None, _) => "-".to_string(),
        };
        let chi2 = match (o.chi2, o.dof, o.fit_p_value) {
            (Some(c), Some(d), Some(p)) => format!("{c:.2}/{d} ({p:.3})"),
            _ => "-".to_string(),
        };
        out.push_str(&format!(
            "{:13} {:>22} {:>15} {:>17} {:>20} {:>13} {:14} {:>7}\n",
            kind.label(),
            value_err(o.limit, o.limit_err),
            order,
            chi2,
            plus_minus(relative, o.bias, o.bias_err),
            plus_minus(relative, o.tolerance, None).trim_start_matches('+'),
            o.verdict.words(),
            needed(o, coarsest),
        ));
    }
    for (o, kind) in study.observables.iter().zip(Observable::ALL) {
        let Some(why) = &o.no_fit_reason else {
            continue;
        };
        out.push_str(&format!(
            "{}: {why}: no limit is quoted; the finest point (n = {}) reads {}, {} against the \
             scene's dt (n = {})\n",
            kind.label(),
            o.finest_steps_per_collision,
            value_err(Some(o.finest_value), o.finest_err),
            plus_minus(
                kind.relative(),
                Some(o.finest_minus_scene),
                o.finest_minus_scene_err
            ),
            o.scene_steps_per_collision
        ));
    }
    out.push_str(&format!(
        "tolerance: {}; <v^2> biases relative, F absolute; a fit holds at chi^2 p-value >= {}; \
         errors of L and p from the fit's covariance; n needed: the smallest \
         time.steps_per_collision whose fitted bias is within the tolerance (* beyond the \
         finest point: extrapolated)\n",
        study.tolerance_rule, study.fit_holds_p
    ));
    out
}

/// converge.csv: one row per observable.
pub fn csv_text(study: &Study) -> anyhow::Result<String> {
    let mut w = csv::Writer::from_writer(Vec::new());
    for o in &study.observables {
        w.serialize(o)?;
    }
    let bytes = w.into_inner().map_err(|e| e.into_error())?;
    Ok(String::from_utf8(bytes)?)
}

/// Writes converge.json, converge.csv and converge.svg into `dir` (each atomically).
pub fn write(dir: &Path, study: &Study) -> anyhow::Result<()> {
    crate::files::ensure_dir(dir).map_err(|e| anyhow::anyhow!("{}: {e}", dir.display()))?;
    crate::output::write_json(&dir.join("converge.json"), study)?;
    crate::output::write_text(&dir.join("converge.csv"), &csv_text(study)?)?;
    crate::output::write_text(&dir.join("converge.svg"), &super::figure::svg(study))?;
    Ok(())
}
