//! The weighted fit of an observable against the time step: y(h) = L + c (h / h_s)^p, each
//! point weighted by its standard error (1 / sigma^2), h_s the largest h of the points (so
//! c is the departure from the limit there).
//!
//! With [`MIN_POINTS_FOR_ORDER`] points or more the order p is fitted: a profile over p (a
//! grid, then a golden-section refinement), with L and c from linear least squares at each p.
//! The errors of L and p (and of anything derived, [`PowerFit::bias`]) come from the
//! covariance of (L, c, p): the inverse of the weighted Gauss-Newton matrix at the minimum,
//! not scaled by chi^2 / dof. With three points, or when the fitted order is not resolved
//! (its error as large as itself: an observable that does not move), the order is assumed 1
//! and only L and c are fitted (their linear covariance); with fewer there is no fit.

use nalgebra::{Matrix3, Vector3};
use statrs::distribution::{ChiSquared, ContinuousCDF};

/// The fewest points whose fit also fits the order p (three fix p = 1, one dof left).
pub const MIN_POINTS_FOR_ORDER: usize = 4;

/// The fewest points of any fit (p = 1 assumed): two unknowns, one dof.
pub const MIN_POINTS_FOR_FIT: usize = 3;

/// A fit "holds" when its chi^2 p-value is at least this: a fit that the 5 % test rejects
/// does not describe the points within their errors, so its limit is not quoted.
pub const FIT_HOLDS_P: f64 = 0.05;

/// The orders the profile searches (a convergence order outside them is not resolved by a
/// dt ladder anyway).
const ORDER_RANGE: (f64, f64) = (0.05, 6.0);

/// The grid step of the profile over p before refinement.
const ORDER_GRID_STEP: f64 = 0.01;

/// One point of the fit.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Sample {
    /// Time step h (s).
    pub h: f64,
    /// The observable.
    pub y: f64,
    /// Its standard error (> 0).
    pub err: f64,
}

/// A fit of y(h) = L + c (h / h_s)^p.
#[derive(Debug, Clone, PartialEq)]
pub struct PowerFit {
    /// The limit L as h -> 0.
    pub limit: f64,
    /// c: y(h_s) - L.
    pub coefficient: f64,
    /// The order p.
    pub order: f64,
    /// Whether p was fitted (false: assumed 1).
    pub order_fitted: bool,
    /// h_s (s): the largest h of the points.
    pub h_scale: f64,
    /// Weighted sum of squared residuals.
    pub chi2: f64,
    /// Degrees of freedom: points less fitted parameters.
    pub dof: usize,
    /// Covariance of (L, c, p); the p row and column are 0 when p is assumed. None when the
    /// Gauss-Newton matrix is singular (then no error is given).
    covariance: Option<Matrix3<f64>>,
}

impl PowerFit {
    /// The fitted y at `h`.
    pub fn at(&self, h: f64) -> f64 {
        self.limit + self.coefficient * (h / self.h_scale).powf(self.order)
    }

    /// The probability of a chi^2 at least this large if the model is right.
    pub fn p_value(&self) -> f64 {
        chi2_p_value(self.chi2, self.dof)
    }

    /// Whether the fit describes the points ([`FIT_HOLDS_P`]).
    pub fn holds(&self) -> bool {
        self.p_value() >= FIT_HOLDS_P
    }

    /// The standard error of L.
    pub fn limit_err(&self) -> Option<f64> {
        self.error_of(Vector3::new(1.0, 0.0, 0.0))
    }

    /// The standard error of p (None when p is assumed).
    pub fn order_err(&self) -> Option<f64> {
        self.order_fitted
            .then(|| self.error_of(Vector3::new(0.0, 0.0, 1.0)))
            .flatten()
    }

    /// The bias y(h) - L at `h` with its error, relative to L when `relative`.
    pub fn bias(&self, h: f64, relative: bool) -> (f64, Option<f64>) {
        let x = h / self.h_scale;
        let power = x.powf(self.order);
        let bias = self.coefficient * power;
        let gradient = Vector3::new(0.0, power, bias * x.ln());
        if relative {
            let relative_bias = bias / self.limit;
            let gradient =
                Vector3::new(-relative_bias / self.limit, 0.0, 0.0) + gradient / self.limit;
            (relative_bias, self.error_of(gradient))
        } else {
            (bias, self.error_of(gradient))
        }
    }

    /// The largest h at which the fitted |bias| (relative to L when `relative`) is at most
    /// `tolerance`; None when the fit has no departure (c = 0) or a non-positive tolerance.
    pub fn largest_h_within(&self, tolerance: f64, relative: bool) -> Option<f64> {
        let scale = if relative { self.limit.abs() } else { 1.0 };
        let departure = self.coefficient.abs();
        if departure == 0.0 || tolerance <= 0.0 || scale == 0.0 {
            return None;
        }
        let x = (tolerance * scale / departure).powf(1.0 / self.order);
        Some(x * self.h_scale).filter(|h| h.is_finite())
    }

    /// sqrt(g' C g) for the gradient `g` of a quantity with respect to (L, c, p).
    fn error_of(&self, gradient: Vector3<f64>) -> Option<f64> {
        let variance = (gradient.transpose() * self.covariance? * gradient)[(0, 0)];
        (variance.is_finite() && variance >= 0.0).then(|| variance.sqrt())
    }
}

/// P(chi^2_dof >= chi2); 1 for no dof.
pub fn chi2_p_value(chi2: f64, dof: usize) -> f64 {
    match ChiSquared::new(dof as f64) {
        Ok(d) if dof > 0 => (1.0 - d.cdf(chi2)).clamp(0.0, 1.0),
        _ => 1.0,
    }
}

/// Fits `samples` (distinct h, errors > 0): p fitted with four or more, unless the fit
/// leaves it unresolved ([`resolved`]: a flat observable has no order), and then, as with
/// three, p = 1 assumed; None with fewer than three.
pub fn fit(samples: &[Sample]) -> Option<PowerFit> {
    if samples.len() < MIN_POINTS_FOR_FIT {
        return None;
    }
    if samples.len() >= MIN_POINTS_FOR_ORDER {
        let h_scale = largest_h(samples);
        if let Some(f) = fit_at(samples, best_order(samples, h_scale), true) {
            if resolved(&f) {
                return Some(f);
            }
        }
    }
    fit_at(samples, 1.0, false)
}

/// Whether a fitted order is resolved: its error known and smaller than itself.
fn resolved(fit: &PowerFit) -> bool {
    fit.order_err().is_some_and(|e| e < fit.order)
}

/// The largest h of the points.
fn largest_h(samples: &[Sample]) -> f64 {
    samples.iter().map(|s| s.h).fold(f64::MIN, f64::max)
}

/// The fit at `order`, counted as fitted (one dof less) or assumed.
fn fit_at(samples: &[Sample], order: f64, order_fitted: bool) -> Option<PowerFit> {
    let h_scale = largest_h(samples);
    let linear = linear_fit(samples, h_scale, order)?;
    let parameters = 2 + usize::from(order_fitted);
    let mut fit = PowerFit {
        limit: linear.limit,
        coefficient: linear.coefficient,
        order,
        order_fitted,
        h_scale,
        chi2: linear.chi2,
        dof: samples.len().checked_sub(parameters)?,
        covariance: None,
    };
    fit.covariance = covariance(samples, &fit);
    Some(fit)
}

/// L, c and chi^2 of the linear fit at a fixed order.
struct Linear {
    limit: f64,
    coefficient: f64,
    chi2: f64,
}

/// Weighted least squares of y = L + c u, u = (h / h_s)^order; None if singular.
fn linear_fit(samples: &[Sample], h_scale: f64, order: f64) -> Option<Linear> {
    let (mut s, mut su, mut suu, mut sy, mut suy) = (0.0, 0.0, 0.0, 0.0, 0.0);
    for p in samples {
        let w = p.err.powi(-2);
        let u = (p.h / h_scale).powf(order);
        s += w;
        su += w * u;
        suu += w * u * u;
        sy += w * p.y;
        suy += w * u * p.y;
    }
    let det = s * suu - su * su;
    // A NaN determinant is singular too.
    if det.is_nan() || det.abs() <= f64::EPSILON * s * suu {
        return None;
    }
    let limit = (suu * sy - su * suy) / det;
    let coefficient = (s * suy - su * sy) / det;
    let chi2 = samples
        .iter()
        .map(|p| ((p.y - limit - coefficient * (p.h / h_scale).powf(order)) / p.err).powi(2))
        .sum();
    Some(Linear {
        limit,
        coefficient,
        chi2,
    })
}

/// chi^2 of the best (L, c) at `order` (infinite when singular).
fn profile(samples: &[Sample], h_scale: f64, order: f64) -> f64 {
    linear_fit(samples, h_scale, order).map_or(f64::INFINITY, |l| l.chi2)
}

/// The order that minimises the profile: the best of a grid over [`ORDER_RANGE`], refined by
/// golden section within one grid step of it.
fn best_order(samples: &[Sample], h_scale: f64) -> f64 {
    let (lo, hi) = ORDER_RANGE;
    let steps = ((hi - lo) / ORDER_GRID_STEP).round() as usize;
    let grid_best = (0..=steps)
        .map(|k| lo + k as f64 * ORDER_GRID_STEP)
        .min_by(|a, b| profile(samples, h_scale, *a).total_cmp(&profile(samples, h_scale, *b)))
        .unwrap_or(1.0);
    let (mut a, mut b) = (
        (grid_best - ORDER_GRID_STEP).max(lo),
        (grid_best + ORDER_GRID_STEP).min(hi),
    );
    let ratio = (5f64.sqrt() - 1.0) / 2.0;
    for _ in 0..60 {
        let c = b - ratio * (b - a);
        let d = a + ratio * (b - a);
        if profile(samples, h_scale, c) < profile(samples, h_scale, d) {
            b = d;
        } else {
            a = c;
        }
    }
    (a + b) / 2.0
}

/// The covariance of (L, c, p) at the fit: (J' W J)^-1 with J's rows (1, u, c u ln x); only
/// (L, c) when p is assumed.
fn covariance(samples: &[Sample], fit: &PowerFit) -> Option<Matrix3<f64>> {
    let mut normal = Matrix3::zeros();
    for s in samples {
        let x = s.h / fit.h_scale;
        let u = x.powf(fit.order);
        let row = Vector3::new(1.0, u, fit.coefficient * u * x.ln());
        normal += row * row.transpose() / (s.err * s.err);
    }
    if fit.order_fitted {
        return normal
            .try_inverse()
            .filter(|c| c.iter().all(|v| v.is_finite()));
    }
    let pair = normal.fixed_view::<2, 2>(0, 0).into_owned().try_inverse()?;
    let mut full = Matrix3::zeros();
    full.fixed_view_mut::<2, 2>(0, 0).copy_from(&pair);
    full.iter().all(|v| v.is_finite()).then_some(full)
}
