//! What an impact should give, in closed form.
//!
//! **Normal.** The overlap obeys m delta'' + gamma_n delta' + k_n delta = 0 from delta = 0,
//! delta' = v0; with beta = gamma_n / (2 m), w = sqrt(k_n/m - beta^2), x = beta / w:
//! delta(t) = (v0 / w) exp(-beta t) sin(w t). Restitution and duration are those of
//! [`collision_of`] for the setting; the overlap peaks where delta' = 0, at w t* = atan(1/x),
//! delta_max = (v0 / w) exp(-x atan(1/x)) / sqrt(1 + x^2), the same in both settings (clipping
//! acts only at the end); [`peak_overlap`] also covers the overdamped clipped pairs.
//!
//! **Oblique on the plate** (sphere of mass m, radius R, moment of inertia I = 2/5 m R^2;
//! normal speed v0, tangential speed u0 of the contact point, no initial spin). A tangential
//! impulse P changes the contact point's tangential velocity by -P / m_t, with
//! 1/m_t = 1/m + R^2/I: the tangential effective mass is m_t = m I / (I + m R^2) = 2/7 m for a
//! rotating solid sphere, and m_t = m when rotation is off (`contact.rotation = false`: the
//! spin stays zero, the contact point moves with the centre; R^2/I = 0). Write
//! c = m / m_t ([`slip_mass_ratio`]: 7/2 rotating, 1 not). When the tangential spring and
//! dashpot are the normal ones times 1/c (k_t/k_n = gamma_t/gamma_n = 2/7 rotating, the
//! presets; = 1 without rotation), the sticking tangential oscillator is the normal one
//! scaled, xi(t) = (u0/v0) delta(t), so F_t / F_n = u0 / (c v0) at every instant:
//! * u0/v0 <= c mu: the contact sticks throughout (Coulomb tested on the total force, as the
//!   native engine does) and the contact point leaves with u' / u0 = -e, the normal
//!   restitution ("sticking" regime, Maw, Barnes & Fawcett 1976's reversal).
//! * u0/v0 >= c mu (1 + e): it slides throughout, F_t = mu F_n, the tangential impulse is
//!   mu m (1 + e) v0 and u' / u0 = 1 - c mu (1 + e) v0 / u0 (the simple Coulomb impulse
//!   model, exact here; c = 7/2 is the rotating sphere's 1 from translation plus 5/2 from the
//!   spin the impulse gives).
//! * in between it slides and then sticks; this simple theory gives no closed form and the
//!   ladder reports measured values only.
//!
//! In both closed regimes the spin after is w' = P R / I = (m_t / m) (m R^2 / I) u0 (1 - r) / R,
//! i.e. 5/7 u0 (1 - r) / R rotating and 0 without rotation (in every regime, closed or not),
//! and the sphere's tangential
//! velocity v_t' = r u0 + w' R, the rebound angle atan(v_t' / (e v0)) from the normal.
//!
//! That is the spring with history. The laws without a spring
//! ([`crate::contact::tangential`]):
//! * `sliding` (Coulomb, regularised by the step; dt -> 0 is the ideal law): the contact point
//!   slides with F_t = mu F_n until it stops and then stays stopped (no spring to reverse it):
//!   u' / u0 = max(0, 1 - c mu (1 + e) v0 / u0) at every incidence; "stopped" when it is 0.
//! * `viscous_coulomb`, F_t = min(gamma_t |u|, mu F_n): where the cap holds throughout the
//!   contact, it is the Coulomb impulse above, u'/u0 = 1 - c mu (1 + e) v0 / u0. The test
//!   is made on the closed-form trajectory: with J(t) = m (v0 - delta'(t)) the normal impulse
//!   so far, sliding gives u(t) = u0 - c mu J(t) / m, and the cap holds while
//!   gamma_t u(t) >= mu F_n(t), checked at [`VISCOUS_CHECK_POINTS`] instants of the contact.
//!   Otherwise the force switches between its viscous and capped forms during the contact
//!   (the viscous part alone would give u' = u0 exp(-gamma_t t_c / m_t), but the cap always
//!   acts near the end, where F_n -> 0): no closed form here, measured values only.

use crate::contact::formulas::{collision_of, peak_overlap, NormalCoefficients};
use crate::impact::setup::ImpactSetup;

/// Closed-form outcome of one impact.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Expected {
    /// Normal restitution.
    pub restitution: f64,
    /// Contact duration (s).
    pub contact_time: f64,
    /// Peak overlap (m).
    pub max_overlap: f64,
    /// Oblique-impact expectations (None for a head-on impact).
    pub oblique: Option<Oblique>,
}

/// Which part of the oblique-impact theory applies.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Regime {
    /// Sticks throughout: u'/u0 = -e.
    Sticking,
    /// Slides, then sticks: no closed form here.
    Transitional,
    /// Slides throughout: Coulomb impulse.
    Sliding,
    /// Tangential ratios other than 2/7: no closed form here.
    Unmatched,
    /// Slides to rest and stays there (laws without a spring): u' = 0.
    Stopped,
}

/// Instants of the contact at which the viscous law's cap is checked (module documentation).
pub const VISCOUS_CHECK_POINTS: usize = 2000;

/// m / m_t, the contact point's tangential slip per unit tangential impulse relative to the
/// centre's (module documentation): 1 + m R^2 / I = 7/2 for a rotating solid sphere, 1 when
/// rotation is off (I infinite). Dimensionless.
pub fn slip_mass_ratio(rotation: bool) -> f64 {
    if rotation {
        3.5
    } else {
        1.0
    }
}

/// Spin (rad/s) of a rotating sphere of radius `radius` (m) after the tangential impulse
/// that brought its contact point from `u0` (m/s) to `r u0`: 5/7 u0 (1 - r) / R (module
/// documentation).
fn spin_after(r: f64, u0: f64, radius: f64) -> f64 {
    5.0 / 7.0 * u0 * (1.0 - r) / radius
}

/// Closed-form outcome of an oblique impact, where one exists.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Oblique {
    /// Regime of the impact.
    pub regime: Regime,
    /// Contact-point tangential velocity after / before.
    pub tangential_ratio: Option<f64>,
    /// Spin after (rad/s), about n x t.
    pub spin: Option<f64>,
    /// Rebound angle from the normal (degrees).
    pub rebound_angle_deg: Option<f64>,
}

/// The closed-form outcome of `setup` (oblique part only against a wall with tangential
/// speed > 0).
pub fn expected(setup: &ImpactSetup, tangential_damping_matches: bool) -> Option<Expected> {
    let p = &setup.params;
    let coeff = NormalCoefficients {
        kn: p.kn,
        gamma_n: p.gamma_n,
    };
    let (restitution, contact_time) = collision_of(coeff, p.m_eff, setup.setting)?;
    let max_overlap = peak_overlap(coeff, p.m_eff, setup.normal_speed)?;
    let oblique = (setup.tangential_speed > 0.0 && setup.radius2.is_none())
        .then(|| oblique(setup, restitution, tangential_damping_matches));
    Some(Expected {
        restitution,
        contact_time,
        max_overlap,
        oblique,
    })
}

/// The oblique-impact theory of the module documentation for restitution `e`.
/// `ratios_match`: k_t/k_n = gamma_t/gamma_n = m_t / m (2/7 rotating, 1 without rotation).
pub fn oblique(setup: &ImpactSetup, e: f64, ratios_match: bool) -> Oblique {
    use crate::scene::TangentialLawKind as L;
    let (v0, u0, mu) = (setup.normal_speed, setup.tangential_speed, setup.params.mu);
    let c = slip_mass_ratio(setup.rotation);
    let ratio = u0 / v0;
    let coulomb = 1.0 - c * mu * (1.0 + e) / ratio;
    let (regime, r) = if setup.tangential_law == L::Sliding {
        if coulomb > 0.0 {
            (Regime::Sliding, Some(coulomb))
        } else {
            (Regime::Stopped, Some(0.0))
        }
    } else if setup.tangential_law == L::ViscousCoulomb {
        if coulomb > 0.0 && viscous_cap_holds(setup) {
            (Regime::Sliding, Some(coulomb))
        } else {
            (Regime::Transitional, None)
        }
    } else if !ratios_match {
        (Regime::Unmatched, None)
    } else if ratio <= c * mu {
        (Regime::Sticking, Some(-e))
    } else if ratio >= c * mu * (1.0 + e) {
        (Regime::Sliding, Some(1.0 - c * mu * (1.0 + e) / ratio))
    } else {
        (Regime::Transitional, None)
    };
    // A sphere that does not rotate has no spin in any regime.
    let spin = if setup.rotation {
        r.map(|r| spin_after(r, u0, setup.radius1))
    } else {
        Some(0.0)
    };
    Oblique {
        regime,
        tangential_ratio: r,
        spin,
        rebound_angle_deg: r
            .zip(spin)
            .map(|(r, w)| rebound_angle_deg(r, w, u0, e * v0, setup.radius1)),
    }
}

/// Whether the viscous Coulomb law stays at its cap mu F_n throughout the impact (module
/// documentation): gamma_t u(t) >= mu F_n(t) on the closed-form trajectory.
fn viscous_cap_holds(setup: &ImpactSetup) -> bool {
    let p = &setup.params;
    let coeff = NormalCoefficients {
        kn: p.kn,
        gamma_n: p.gamma_n,
    };
    let Some((_, contact_time)) = collision_of(coeff, p.m_eff, setup.setting) else {
        return false;
    };
    let (v0, u0, mu, m) = (setup.normal_speed, setup.tangential_speed, p.mu, p.m_eff);
    let beta = p.gamma_n / (2.0 * m);
    let w = (p.kn / m - beta * beta).sqrt();
    (0..=VISCOUS_CHECK_POINTS).all(|i| {
        let t = contact_time * i as f64 / VISCOUS_CHECK_POINTS as f64;
        let decay = (-beta * t).exp();
        let delta = v0 / w * decay * (w * t).sin();
        let rate = v0 * decay * ((w * t).cos() - beta / w * (w * t).sin());
        let f_n = (p.kn * delta + p.gamma_n * rate).max(0.0);
        let u = u0 - slip_mass_ratio(setup.rotation) * mu * (v0 - rate);
        p.gamma_t * u >= mu * f_n
    })
}

/// Rebound angle from the normal (degrees) of a sphere whose contact point leaves at
/// tangential ratio `r` of `u0` (m/s) with spin `w` (rad/s), normal speed `vn_after` (m/s).
pub fn rebound_angle_deg(r: f64, w: f64, u0: f64, vn_after: f64, radius: f64) -> f64 {
    (r * u0 + w * radius).atan2(vn_after).to_degrees()
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::contact::PairKind;
    use crate::valid::ValidScene;

    #[test]
    fn peak_overlap_of_an_undamped_contact_is_v0_over_w() {
        let scene = ValidScene::load("s46").unwrap();
        let mut setup = scene.impact_setup(PairKind::LowerPlate, 0.1, 0.0);
        setup.params.gamma_n = 0.0;
        let ex = expected(&setup, true).unwrap();
        let w = (setup.params.kn / setup.params.m_eff).sqrt();
        assert!((ex.max_overlap - 0.1 / w).abs() < 1e-12 * ex.max_overlap);
        assert!((ex.restitution - 1.0).abs() < 1e-12);
    }

    #[test]
    fn sliding_impulse_conserves_angular_momentum_about_the_contact_point() {
        let scene = ValidScene::load("s46").unwrap();
        let setup = scene.impact_setup(PairKind::LowerPlate, 0.05, 0.2);
        let ex = expected(&setup, true).unwrap();
        let ob = ex.oblique.unwrap();
        assert_eq!(ob.regime, Regime::Sliding);
        // L about the contact point: m v_t R - I w is conserved with friction at that point.
        let (r, w) = (ob.tangential_ratio.unwrap(), ob.spin.unwrap());
        let radius = setup.radius1;
        let vt_after = r * 0.2 + w * radius;
        let l_before = 0.2 * radius;
        let l_after = vt_after * radius + 0.4 * radius * radius * w;
        assert!(
            (l_after - l_before).abs() < 1e-12,
            "{l_before} vs {l_after}"
        );
    }
}
