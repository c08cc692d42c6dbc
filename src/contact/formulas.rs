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
//! * **Clipped** at zero (Schwager & Poeschel 2007, Granular Matter 9:465; every damping
//!   regime in Schwager & Poeschel 2008, Phys. Rev. E 78:051304): the contact ends when
//!   k_n delta + gamma_n delta' = 0, the inflection delta'' = 0 with delta > 0, where
//!   delta' = -v0 exp(-beta t_c) in every regime. With w0^2 = k_n / m, zeta = beta / w0 and
//!   s = 1/zeta^2 - 1 = (w0^2 - beta^2) / beta^2 in (-1, infinity), one formula covers the
//!   underdamped (s > 0), critical (s = 0) and overdamped (s < 0) pairs:
//!
//!   ```text
//!   beta t_c = 2 f(s),   e = exp(-2 f(s)),   f(s) = atan(sqrt s) / sqrt s     (s > 0)
//!                                                  = 1                       (s = 0)
//!                                                  = atanh(sqrt -s) / sqrt -s (s < 0)
//!   ```
//!
//!   (f is analytic at 0: 1 - s/3 + s^2/5 - ...). Underdamped this is Schwager & Poeschel
//!   2007's e = exp(-x (pi - 2 atan x)), x = beta / w; critically damped e = exp(-2) ~ 0.135;
//!   overdamped e falls on from exp(-2) to 0 as zeta -> infinity. So a clipped linear dashpot
//!   reaches every e in (0, 1]: exp(-2) is the critical value, not a bound. Given e the
//!   equation is solved for zeta by bisection (e falls monotonically with zeta), then
//!   beta = -ln(e) / t_c, k_n = m (beta / zeta)^2, gamma_n = 2 m beta. The overlap peaks at
//!   t_c / 2 (delta' = 0 at beta t* = f(s)) with delta_max = (v0 / w0) exp(-f(s)).
//!
//! In both settings t_c is the actual duration of the collision and e the actual restitution,
//! so the three codes, given the same (k_n, gamma_n), see the same collision.

use crate::scene::NormalForceSetting;
use std::f64::consts::PI;

/// Restitution of a critically damped clipped linear spring-dashpot, exp(-2): above it the
/// pair is underdamped, below it overdamped.
pub const CLIPPED_CRITICAL_RESTITUTION: f64 = 0.135_335_283_236_612_7;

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
    #[error("collision time {0} s must be positive and finite")]
    /// t_c is not positive and finite.
    BadCollisionTime(f64),
    #[error("effective mass {0} kg must be positive and finite")]
    /// m_eff is not positive and finite.
    BadMass(f64),
}

/// f(s) of the module documentation: atan(sqrt s)/sqrt s for s > 0, atanh(sqrt -s)/sqrt -s
/// for -1 < s < 0, by its series near 0 where the quotients lose digits.
fn arc_over_root(s: f64) -> f64 {
    if s.abs() < 1e-4 {
        1.0 - s / 3.0 + s * s / 5.0
    } else if s > 0.0 {
        s.sqrt().atan() / s.sqrt()
    } else {
        (-s).sqrt().atanh() / (-s).sqrt()
    }
}

/// Restitution of the clipped model at damping ratio zeta = beta / w0 > 0.
fn clipped_restitution(zeta: f64) -> f64 {
    (-2.0 * arc_over_root(1.0 / (zeta * zeta) - 1.0)).exp()
}

/// Solves exp(-x (pi - 2 atan x)) = e (underdamped, e > exp(-2)) for x = beta / w >= 0 by
/// bisection.
fn clipped_underdamped_ratio(e: f64) -> f64 {
    let r = |x: f64| (-x * (PI - 2.0 * x.atan())).exp();
    let (mut lo, mut hi) = (0.0_f64, 1.0_f64);
    while r(hi) > e {
        hi *= 2.0;
    }
    for _ in 0..200 {
        let mid = 0.5 * (lo + hi);
        if r(mid) > e {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    0.5 * (lo + hi)
}

/// Solves clipped_restitution(zeta) = e for zeta > 0 by bisection (decreasing in zeta).
fn clipped_damping_ratio(e: f64) -> f64 {
    let mut hi = 1.0_f64;
    while clipped_restitution(hi) > e {
        hi *= 2.0;
    }
    let (mut lo, mut hi) = (0.0, hi);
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
    let (beta, w0_2) = match setting {
        NormalForceSetting::Attractive => {
            let w = PI / t_c;
            let beta = (-e.ln() / PI) * w;
            (beta, w * w + beta * beta)
        }
        // Underdamped, written as before the overdamped branch existed so that the presets'
        // coefficients stay bit for bit: x = beta / w, w t_c = pi - 2 atan x.
        NormalForceSetting::Clipped if e > CLIPPED_CRITICAL_RESTITUTION => {
            let x = clipped_underdamped_ratio(e);
            let w = (PI - 2.0 * x.atan()) / t_c;
            let beta = x * w;
            (beta, w * w + beta * beta)
        }
        // e = exp(-beta t_c) in every regime (module documentation).
        NormalForceSetting::Clipped => {
            let beta = -e.ln() / t_c;
            (beta, (beta / clipped_damping_ratio(e)).powi(2))
        }
    };
    Ok(NormalCoefficients {
        kn: m_eff * w0_2,
        gamma_n: 2.0 * m_eff * beta,
    })
}

/// The collision a spring-dashpot actually produces: (restitution, duration t_c in s), in
/// closed form. Inverse of [`normal_coefficients`]. None where the bodies never separate: an
/// attractive pair at or beyond critical damping.
pub fn collision_of(
    coeff: NormalCoefficients,
    m_eff: f64,
    setting: NormalForceSetting,
) -> Option<(f64, f64)> {
    if !(coeff.kn > 0.0 && coeff.gamma_n >= 0.0) {
        return None;
    }
    let beta = coeff.gamma_n / (2.0 * m_eff);
    let w2 = coeff.kn / m_eff - beta * beta;
    match setting {
        NormalForceSetting::Attractive if w2 > 0.0 => {
            let w = w2.sqrt();
            let x = beta / w;
            Some(((-PI * x).exp(), PI / w))
        }
        NormalForceSetting::Attractive => None,
        NormalForceSetting::Clipped if beta == 0.0 => Some((1.0, PI / w2.sqrt())),
        // Clearly underdamped as before the overdamped branch existed (same bits); near
        // critical damping x = beta / w is ill-conditioned and the series of f(s) takes over.
        NormalForceSetting::Clipped if w2 > 1e-4 * beta * beta => {
            let w = w2.sqrt();
            let x = beta / w;
            Some((
                (-x * (PI - 2.0 * x.atan())).exp(),
                (PI - 2.0 * x.atan()) / w,
            ))
        }
        NormalForceSetting::Clipped => {
            let t_c = 2.0 * arc_over_root(w2 / (beta * beta)) / beta;
            Some(((-beta * t_c).exp(), t_c))
        }
    }
}

/// Peak overlap (m) of a head-on impact at normal speed `v0` (m/s), in every damping regime:
/// delta_max = (v0 / w0) exp(-f(s)) (module documentation), the same in both settings
/// (clipping acts only at the end). None without a positive stiffness.
pub fn peak_overlap(coeff: NormalCoefficients, m_eff: f64, v0: f64) -> Option<f64> {
    if !(coeff.kn > 0.0 && coeff.gamma_n >= 0.0) {
        return None;
    }
    let beta = coeff.gamma_n / (2.0 * m_eff);
    let w0_2 = coeff.kn / m_eff;
    // beta = 0: s = infinity, f = 0 (undamped: delta_max = v0 / w0).
    let f = if beta == 0.0 {
        0.0
    } else {
        arc_over_root(w0_2 / (beta * beta) - 1.0)
    };
    Some(v0 / w0_2.sqrt() * (-f).exp())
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
            for e in [0.01, 0.1, 0.2, 0.3, 0.5, 0.7, 0.9, 1.0] {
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

    /// Integrates m delta'' = -(k_n delta + gamma_n delta') from delta = 0, delta' = v0 by RK4
    /// with `steps` steps per unit t_guess until the contact ends (attractive: delta = 0;
    /// clipped: the force reaches zero with delta > 0), the end found by linear interpolation.
    /// Returns (restitution, duration).
    fn integrate_contact(
        c: NormalCoefficients,
        m: f64,
        setting: NormalForceSetting,
        t_guess: f64,
    ) -> (f64, f64) {
        let h = t_guess / 2e5;
        let accel = |d: f64, v: f64| -(c.kn * d + c.gamma_n * v) / m;
        let (mut d, mut v, mut t) = (0.0f64, 1.0f64, 0.0f64);
        let ends = |d: f64, v: f64| match setting {
            NormalForceSetting::Attractive => d,
            NormalForceSetting::Clipped => c.kn * d + c.gamma_n * v,
        };
        let mut g_prev = ends(d, v).max(f64::MIN_POSITIVE);
        let mut v_prev = v;
        for _ in 0..(50.0 * 2e5) as usize {
            let (k1d, k1v) = (v, accel(d, v));
            let (k2d, k2v) = (
                v + 0.5 * h * k1v,
                accel(d + 0.5 * h * k1d, v + 0.5 * h * k1v),
            );
            let (k3d, k3v) = (
                v + 0.5 * h * k2v,
                accel(d + 0.5 * h * k2d, v + 0.5 * h * k2v),
            );
            let (k4d, k4v) = (v + h * k3v, accel(d + h * k3d, v + h * k3v));
            d += h / 6.0 * (k1d + 2.0 * k2d + 2.0 * k3d + k4d);
            v += h / 6.0 * (k1v + 2.0 * k2v + 2.0 * k3v + k4v);
            t += h;
            let g = ends(d, v);
            if g <= 0.0 {
                let f = g_prev / (g_prev - g);
                return (-(v_prev + f * (v - v_prev)), t - h + f * h);
            }
            g_prev = g;
            v_prev = v;
        }
        panic!("contact did not end");
    }

    #[test]
    fn clipped_reaches_every_restitution_against_the_contact_ode() {
        let (tc, m) = (2e-5, 1e-4);
        for e in [
            0.01,
            0.05,
            0.1,
            0.135,
            CLIPPED_CRITICAL_RESTITUTION,
            0.2,
            0.5,
            0.9,
        ] {
            let c = normal_coefficients(e, tc, m, NormalForceSetting::Clipped).unwrap();
            let (e_ode, t_ode) = integrate_contact(c, m, NormalForceSetting::Clipped, tc);
            assert!((e_ode / e - 1.0).abs() < 1e-6, "e {e}: ODE gives {e_ode}");
            assert!((t_ode / tc - 1.0).abs() < 1e-4, "e {e}: ODE t_c {t_ode}");
            let (e2, t2) = collision_of(c, m, NormalForceSetting::Clipped).unwrap();
            assert!(
                (e2 / e - 1.0).abs() < 1e-12 && (t2 / tc - 1.0).abs() < 1e-12,
                "e {e}: closed form {e2}, t_c {t2}"
            );
            // Below exp(-2) the pair is overdamped: k_n < m beta^2.
            let beta = c.gamma_n / (2.0 * m);
            if e != CLIPPED_CRITICAL_RESTITUTION {
                assert_eq!(
                    c.kn < m * beta * beta,
                    e < CLIPPED_CRITICAL_RESTITUTION,
                    "e {e}"
                );
            }
        }
        // An attractive pair at any restitution stays underdamped and is matched too.
        for e in [0.01, 0.1, 0.5] {
            let c = normal_coefficients(e, tc, m, NormalForceSetting::Attractive).unwrap();
            let (e_ode, t_ode) = integrate_contact(c, m, NormalForceSetting::Attractive, tc);
            assert!((e_ode / e - 1.0).abs() < 1e-6 && (t_ode / tc - 1.0).abs() < 1e-4);
        }
    }

    #[test]
    fn peak_overlap_matches_the_contact_ode_in_every_regime() {
        let (tc, m, v0) = (2e-5, 1e-4, 0.3);
        for e in [0.01, 0.1, CLIPPED_CRITICAL_RESTITUTION, 0.3, 0.9] {
            let c = normal_coefficients(e, tc, m, NormalForceSetting::Clipped).unwrap();
            let peak = peak_overlap(c, m, v0).unwrap();
            // The overlap on a fine grid (semi-analytic: Euler-free, by the RK4 of the test).
            let h = tc / 1e5;
            let (mut d, mut v, mut best) = (0.0f64, v0, 0.0f64);
            while v > 0.0 {
                let a = |d: f64, v: f64| -(c.kn * d + c.gamma_n * v) / m;
                let (k1d, k1v) = (v, a(d, v));
                let (k2d, k2v) = (v + 0.5 * h * k1v, a(d + 0.5 * h * k1d, v + 0.5 * h * k1v));
                let (k3d, k3v) = (v + 0.5 * h * k2v, a(d + 0.5 * h * k2d, v + 0.5 * h * k2v));
                let (k4d, k4v) = (v + h * k3v, a(d + h * k3d, v + h * k3v));
                d += h / 6.0 * (k1d + 2.0 * k2d + 2.0 * k3d + k4d);
                v += h / 6.0 * (k1v + 2.0 * k2v + 2.0 * k3v + k4v);
                best = best.max(d);
            }
            assert!((best / peak - 1.0).abs() < 1e-6, "e {e}: {best} vs {peak}");
        }
    }

    proptest::proptest! {
        #![proptest_config(proptest::prelude::ProptestConfig::with_cases(24))]
        /// Every clipped restitution in (0, 1) round-trips through the coefficients and the
        /// ODE, across the critical value.
        #[test]
        fn clipped_any_restitution_matches_the_ode(e in 0.003f64..0.999, tc in 1e-7f64..1e-3) {
            let m = 2e-4;
            let c = normal_coefficients(e, tc, m, NormalForceSetting::Clipped).unwrap();
            proptest::prop_assert!(c.kn > 0.0 && c.gamma_n > 0.0);
            let (e2, t2) = collision_of(c, m, NormalForceSetting::Clipped).unwrap();
            proptest::prop_assert!((e2 / e - 1.0).abs() < 1e-10, "e {} -> {}", e, e2);
            proptest::prop_assert!((t2 / tc - 1.0).abs() < 1e-10);
            let (e_ode, _) = integrate_contact(c, m, NormalForceSetting::Clipped, tc);
            proptest::prop_assert!((e_ode / e - 1.0).abs() < 1e-5, "e {} ODE {}", e, e_ode);
        }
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
