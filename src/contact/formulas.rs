//! Restitution and collision time -> linear spring-dashpot coefficients, written once.
//!
//! A binary collision of effective mass m (m = m1 m2 / (m1 + m2); m of the sphere for a wall,
//! which is immovable) with F_n = k_n delta + gamma_n d(delta)/dt obeys
//! m delta'' + gamma_n delta' + k_n delta = 0, a damped oscillator with
//! beta = gamma_n / (2 m) and damped frequency w = sqrt(k_n / m - beta^2). Write x = beta / w.
//!
//! * **Attractive** (the textbook model; e.g. Schaefer, Dippel & Wolf 1996, J. Phys. I 6:5):
//!   the contact lasts t_c = pi / w and e = exp(-pi x), so
//!   x = -ln(e) / pi, w = pi / t_c, k_n = m (w^2 + beta^2) = m (pi^2 + ln^2 e) / t_c^2,
//!   gamma_n = 2 m beta = -2 m ln(e) / t_c.
//! * **Clipped** at zero (Schwager & Poeschel 2007, Granular Matter 9:465): the contact ends
//!   when k_n delta + gamma_n delta' = 0, at phase w t = pi - 2 atan(x), where delta' = -v0 e
//!   exactly with e = exp(-x (pi - 2 atan x)). This e falls monotonically from 1 (x = 0) towards
//!   exp(-2) ~ 0.135 (x -> infinity): a clipped linear dashpot cannot dissipate more. Given e the
//!   equation is solved for x by bisection, then w = (pi - 2 atan x) / t_c and k_n, gamma_n as
//!   above.
//!
//! In both settings t_c is the actual duration of the collision and e the actual restitution,
//! so the three codes, given the same (k_n, gamma_n), see the same collision.

use crate::scene::NormalForceSetting;
use std::f64::consts::PI;

/// Lowest restitution a clipped linear spring-dashpot can produce, exp(-2).
pub const CLIPPED_MIN_RESTITUTION: f64 = 0.135_335_283_236_612_7;

/// Normal spring and dashpot of one pair.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct NormalCoefficients {
    /// Normal stiffness k_n (N/m).
    pub kn: f64,
    /// Normal damping coefficient gamma_n (N s/m).
    pub gamma_n: f64,
}

/// Why a (restitution, collision time) pair has no spring-dashpot.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum FormulaError {
    #[error("restitution {0} is outside (0, 1]")]
    /// e is not in (0, 1].
    RestitutionOutOfRange(f64),
    #[error(
        "restitution {0} is below {CLIPPED_MIN_RESTITUTION:.4} = exp(-2), the least a linear \
         spring-dashpot clipped at zero force can give (Schwager & Poeschel 2007); use \
         normal_force = \"attractive\" or a larger restitution"
    )]
    /// A clipped spring-dashpot cannot dissipate that much.
    BelowClippedMinimum(f64),
    #[error("collision time {0} s must be positive and finite")]
    /// t_c is not positive and finite.
    BadCollisionTime(f64),
    #[error("effective mass {0} kg must be positive and finite")]
    /// m_eff is not positive and finite.
    BadMass(f64),
}

/// Restitution of the clipped model at damping ratio x = beta / w.
fn clipped_restitution(x: f64) -> f64 {
    (-x * (PI - 2.0 * x.atan())).exp()
}

/// Solves clipped_restitution(x) = e for x >= 0 by bisection (monotone decreasing in x).
fn clipped_damping_ratio(e: f64) -> f64 {
    let (mut lo, mut hi) = (0.0_f64, 1.0_f64);
    while clipped_restitution(hi) > e {
        hi *= 2.0;
    }
    for _ in 0..200 {
        let mid = 0.5 * (lo + hi);
        if clipped_restitution(mid) > e {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    0.5 * (lo + hi)
}

/// k_n and gamma_n for restitution `e`, collision duration `t_c` (s) and effective mass
/// `m_eff` (kg) under `setting` (formulas in the module documentation).
pub fn normal_coefficients(
    e: f64,
    t_c: f64,
    m_eff: f64,
    setting: NormalForceSetting,
) -> Result<NormalCoefficients, FormulaError> {
    if !(e > 0.0 && e <= 1.0) {
        return Err(FormulaError::RestitutionOutOfRange(e));
    }
    if !(t_c > 0.0 && t_c.is_finite()) {
        return Err(FormulaError::BadCollisionTime(t_c));
    }
    if !(m_eff > 0.0 && m_eff.is_finite()) {
        return Err(FormulaError::BadMass(m_eff));
    }
    let (x, phase) = match setting {
        NormalForceSetting::Attractive => (-e.ln() / PI, PI),
        NormalForceSetting::Clipped => {
            if e <= CLIPPED_MIN_RESTITUTION {
                return Err(FormulaError::BelowClippedMinimum(e));
            }
            let x = clipped_damping_ratio(e);
            (x, PI - 2.0 * x.atan())
        }
    };
    let w = phase / t_c;
    let beta = x * w;
    Ok(NormalCoefficients {
        kn: m_eff * (w * w + beta * beta),
        gamma_n: 2.0 * m_eff * beta,
    })
}

/// The collision a spring-dashpot actually produces: (restitution, duration t_c in s), in
/// closed form. Inverse of [`normal_coefficients`]. Underdamped pairs only (k_n > m beta^2).
pub fn collision_of(
    coeff: NormalCoefficients,
    m_eff: f64,
    setting: NormalForceSetting,
) -> Option<(f64, f64)> {
    let beta = coeff.gamma_n / (2.0 * m_eff);
    let w2 = coeff.kn / m_eff - beta * beta;
    if w2 <= 0.0 {
        return None;
    }
    let w = w2.sqrt();
    let x = beta / w;
    Some(match setting {
        NormalForceSetting::Attractive => ((-PI * x).exp(), PI / w),
        NormalForceSetting::Clipped => (clipped_restitution(x), (PI - 2.0 * x.atan()) / w),
    })
}

/// The textbook (attractive-model) parameters (t_c in s, e) that YADE's
/// `Ip2_ViscElMat_ViscElMat_ViscElPhys` turns into k_n = m (pi^2 + ln^2 e) / t_c^2 and
/// gamma_n = -2 m ln(e) / t_c. Handing YADE these reproduces `coeff` exactly, whichever
/// setting `coeff` was derived for.
pub fn textbook_parameters(coeff: NormalCoefficients, m_eff: f64) -> Option<(f64, f64)> {
    collision_of(coeff, m_eff, NormalForceSetting::Attractive).map(|(e, t)| (t, e))
}

/// Largest stable time step (s) of velocity Verlet for a damped oscillator of angular
/// frequency w0 = sqrt(k / m) (rad/s) and damping ratio zeta: dt < 2 (sqrt(1 + zeta^2) - zeta) / w0.
pub fn verlet_stability_limit(k: f64, gamma: f64, m: f64) -> f64 {
    let w0 = (k / m).sqrt();
    let zeta = gamma / (2.0 * (k * m).sqrt());
    2.0 * ((1.0 + zeta * zeta).sqrt() - zeta) / w0
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn round_trip_both_settings() {
        for setting in [NormalForceSetting::Attractive, NormalForceSetting::Clipped] {
            for e in [0.2, 0.3, 0.5, 0.7, 0.9, 1.0] {
                let c = normal_coefficients(e, 2e-5, 1e-4, setting).unwrap();
                let (e2, t2) = collision_of(c, 1e-4, setting).unwrap();
                assert!((e2 - e).abs() < 1e-12, "{setting:?} e {e} -> {e2}");
                assert!((t2 - 2e-5).abs() < 1e-17, "{setting:?} t_c -> {t2}");
            }
        }
    }

    #[test]
    fn attractive_matches_textbook_closed_form() {
        let (e, tc, m) = (0.3_f64, 2e-5, 2e-4);
        let c = normal_coefficients(e, tc, m, NormalForceSetting::Attractive).unwrap();
        let kn = m * (PI * PI + e.ln().powi(2)) / (tc * tc);
        let gn = -2.0 * m * e.ln() / tc;
        assert!((c.kn / kn - 1.0).abs() < 1e-12 && (c.gamma_n / gn - 1.0).abs() < 1e-12);
    }

    #[test]
    fn clipped_below_minimum_is_refused() {
        let err = normal_coefficients(0.1, 2e-5, 1e-4, NormalForceSetting::Clipped).unwrap_err();
        assert!(err.to_string().contains("exp(-2)"), "{err}");
        assert!(normal_coefficients(1e-6, 2e-5, 1e-4, NormalForceSetting::Attractive).is_ok());
    }

    #[test]
    fn textbook_inversion_reproduces_coefficients() {
        let m = 3e-4;
        let c = normal_coefficients(0.5, 2e-5, m, NormalForceSetting::Clipped).unwrap();
        let (tc, en) = textbook_parameters(c, m).unwrap();
        let again = normal_coefficients(en, tc, m, NormalForceSetting::Attractive).unwrap();
        assert!((again.kn / c.kn - 1.0).abs() < 1e-12);
        assert!((again.gamma_n / c.gamma_n - 1.0).abs() < 1e-12);
    }
}
