//! Our per-pair constants (k_n, gamma_n, k_t, gamma_t, mu) -> what YADE's
//! `Ip2_ViscElMat_ViscElMat_ViscElPhys` is handed: one `MatchMaker` value of t_c, e_n, e_t and
//! the friction angle per pair of materials.
//!
//! YADE 2023.02a (`pkg/dem/ViscoelasticPM.cpp`, the "tc, en, et" branch after Pournin 2001)
//! computes, with m_R = m1 m2 / (m1 + m2) from the bodies' `state.mass`:
//!
//! * k_n = m_R (pi^2 + ln^2 e_n) / t_c^2,  c_n = -2 m_R ln(e_n) / t_c;
//! * k_s = 2/7 m_R (pi^2 + ln^2 e_t) / t_c^2,  c_s = -4/7 m_R ln(e_t) / t_c,
//!
//! so k_s / k_n = c_s / c_n = 2/7 exactly when e_t = e_n. We invert the normal pair with the
//! m_R YADE will actually use (walls carry [`WALL_MASS`]), which reproduces our k_n and gamma_n
//! to rounding. The tangential pair has one free number (e_t) for two targets: e_t is chosen to
//! give our gamma_t, and a scene whose k_t then differs from YADE's k_s is refused.

use super::YADE;
use crate::codes::error::CodeError;
use crate::contact::formulas::textbook_parameters;
use crate::contact::{ContactTable, NormalCoefficients, PairKind, PairParams};
use crate::scene::{NormalForceSetting, Scene};
use std::f64::consts::PI;

/// Mass given to every kinematic wall body (plate, side wall, floor) (kg): YADE would
/// otherwise use m/2 as the reduced mass of a contact with a massless wall.
pub const WALL_MASS: f64 = 1e3;

/// Largest relative difference between our k_t and YADE's k_s that is accepted.
const TANGENTIAL_TOLERANCE: f64 = 1e-9;

/// The YADE materials of a scene, one per kind of body.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Material {
    /// Lower-layer spheres.
    Lower,
    /// The tracer.
    Tracer,
    /// The vibrated plate.
    Plate,
    /// The side wall of a circular cell.
    Wall,
    /// The virtual floor.
    Floor,
}

impl Material {
    /// The material's key in the script (`mats["lower"]`, ...).
    pub fn key(self) -> &'static str {
        match self {
            Material::Lower => "lower",
            Material::Tracer => "tracer",
            Material::Plate => "plate",
            Material::Wall => "wall",
            Material::Floor => "floor",
        }
    }

    /// The two materials of a pair kind.
    pub fn of(kind: PairKind) -> (Material, Material) {
        match kind {
            PairKind::LowerLower => (Material::Lower, Material::Lower),
            PairKind::LowerTracer => (Material::Lower, Material::Tracer),
            PairKind::LowerPlate => (Material::Lower, Material::Plate),
            PairKind::TracerPlate => (Material::Tracer, Material::Plate),
            PairKind::LowerWall => (Material::Lower, Material::Wall),
            PairKind::TracerWall => (Material::Tracer, Material::Wall),
            PairKind::TracerFloor => (Material::Tracer, Material::Floor),
        }
    }
}

/// What YADE is handed for one pair, and what it will compute from it.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct YadePair {
    /// The pair kind.
    pub kind: PairKind,
    /// Reduced mass m_R YADE computes from the bodies' masses (kg).
    pub reduced_mass: f64,
    /// `tc` MatchMaker value (s): the textbook collision time of our (k_n, gamma_n) at m_R.
    pub tc: f64,
    /// `en` MatchMaker value: the textbook restitution of our (k_n, gamma_n) at m_R.
    pub en: f64,
    /// `et` MatchMaker value, chosen so that YADE's c_s equals our gamma_t.
    pub et: f64,
    /// `frictAngle` MatchMaker value atan(mu) (rad).
    pub friction_angle: f64,
}

impl YadePair {
    /// YADE's normal stiffness k_n = m_R (pi^2 + ln^2 e_n) / t_c^2 (N/m).
    pub fn kn(&self) -> f64 {
        self.reduced_mass * (PI * PI + self.en.ln().powi(2)) / (self.tc * self.tc)
    }
    /// YADE's normal damping c_n = -2 m_R ln(e_n) / t_c (N s/m).
    pub fn cn(&self) -> f64 {
        -2.0 * self.reduced_mass * self.en.ln() / self.tc
    }
    /// YADE's shear stiffness k_s = 2/7 m_R (pi^2 + ln^2 e_t) / t_c^2 (N/m).
    pub fn ks(&self) -> f64 {
        2.0 / 7.0 * self.reduced_mass * (PI * PI + self.et.ln().powi(2)) / (self.tc * self.tc)
    }
    /// YADE's shear damping c_s = -4/7 m_R ln(e_t) / t_c (N s/m).
    pub fn cs(&self) -> f64 {
        -4.0 / 7.0 * self.reduced_mass * self.et.ln() / self.tc
    }
}

/// Reduced mass m1 m2 / (m1 + m2) (kg); an infinite mass (an immovable body) is replaced by
/// [`WALL_MASS`], as the scripts do.
pub fn reduced_mass(m1: f64, m2: f64) -> f64 {
    let finite = |m: f64| if m.is_finite() { m } else { WALL_MASS };
    let (m1, m2) = (finite(m1), finite(m2));
    m1 * m2 / (m1 + m2)
}

/// The reduced mass YADE computes for `kind` in a scene script: spheres keep their own mass
/// (frozen ones too), walls carry [`WALL_MASS`].
pub fn scene_reduced_mass(scene: &Scene, kind: PairKind) -> f64 {
    let (m_lower, m_tracer) = (scene.species.lower.mass(), scene.species.tracer.mass());
    match kind {
        PairKind::LowerLower => reduced_mass(m_lower, m_lower),
        PairKind::LowerTracer => reduced_mass(m_lower, m_tracer),
        PairKind::LowerPlate | PairKind::LowerWall => reduced_mass(m_lower, WALL_MASS),
        PairKind::TracerPlate | PairKind::TracerWall | PairKind::TracerFloor => {
            reduced_mass(m_tracer, WALL_MASS)
        }
    }
}

/// Refuses the settings YADE's law cannot reproduce: it always clips attraction.
pub fn check_setting(setting: NormalForceSetting) -> Result<(), CodeError> {
    match setting {
        NormalForceSetting::Clipped => Ok(()),
        NormalForceSetting::Attractive => Err(YADE.unsupported(
            "contact.normal_force = \"attractive\", but Law2_ScGeom_ViscElPhys_Basic always clips \
             the normal force at zero; use normal_force = \"clipped\" for a YADE run"
                .to_string(),
        )),
    }
}

/// Refuses the tangential laws YADE's Law2_ScGeom_ViscElPhys_Basic cannot express: it has the
/// spring with history only. Its shear force is k_s times the accumulated shear plus c_s v_t
/// with the Coulomb test on the elastic part; k_s = 0 leaves an uncapped dashpot (never the
/// capped viscous law), and nothing in it is pure sliding.
pub fn check_tangential_law(law: crate::scene::TangentialLawKind) -> Result<(), CodeError> {
    if law.is_default() {
        return Ok(());
    }
    Err(YADE.unsupported(format!(
        "contact.tangential_law = \"{}\": YADE's ViscElPhys law has only the spring with \
         history (k_s = 0 would leave a dashpot that Coulomb never caps); run it natively{}",
        law.name(),
        if law == crate::scene::TangentialLawKind::ViscousCoulomb {
            " or in LIGGGHTS"
        } else {
            ""
        }
    )))
}

/// The YADE constants of one pair with parameters `params`, for reduced mass `m_r` (kg).
pub fn yade_pair(kind: PairKind, params: &PairParams, m_r: f64) -> Result<YadePair, CodeError> {
    let normal = NormalCoefficients {
        kn: params.kn,
        gamma_n: params.gamma_n,
    };
    let (tc, en) = textbook_parameters(normal, m_r).ok_or_else(|| CodeError::Pair {
        code: YADE.name,
        pair: kind.field(),
        message: format!(
            "k_n = {:e} N/m, gamma_n = {:e} N s/m is overdamped at m = {:e} kg; YADE's tc/en \
             parameters cannot express it",
            params.kn, params.gamma_n, m_r
        ),
    })?;
    // c_s = -4/7 m_R ln(e_t) / t_c = gamma_t.
    let et = (-7.0 * params.gamma_t * tc / (4.0 * m_r)).exp();
    let pair = YadePair {
        kind,
        reduced_mass: m_r,
        tc,
        en,
        et,
        friction_angle: params.mu.atan(),
    };
    let ks = pair.ks();
    if params.mu > 0.0 && ((ks - params.kt) / params.kt).abs() > TANGENTIAL_TOLERANCE {
        return Err(CodeError::Pair {
            code: YADE.name,
            pair: kind.field(),
            message: format!(
                "k_t = {:e} N/m, gamma_t = {:e} N s/m cannot both be given to YADE: its ViscElPhys \
                 derives k_s and c_s from one e_t, and the e_t matching gamma_t gives k_s = {:e} \
                 N/m. YADE reproduces k_t/k_n = gamma_t/gamma_n = 2/7 exactly: set \
                 contact.tangential_stiffness_ratio = tangential_damping_ratio = 2/7",
                params.kt, params.gamma_t, ks
            ),
        });
    }
    Ok(pair)
}

/// The YADE constants of every pair of `scene`, in [`PairKind::ALL`] order.
pub fn scene_pairs(scene: &Scene) -> Result<Vec<YadePair>, CodeError> {
    check_setting(scene.contact.normal_force)?;
    check_tangential_law(scene.contact.tangential_law)?;
    let table = ContactTable::from_scene(scene)
        .map_err(|(field, e)| YADE.unsupported(format!("{field}: {e}")))?;
    PairKind::ALL
        .iter()
        .map(|&kind| yade_pair(kind, table.get(kind), scene_reduced_mass(scene, kind)))
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::scene::presets;

    #[test]
    fn yade_formulas_reproduce_our_constants_for_every_preset_pair() {
        for name in presets::NAMES {
            let scene = presets::load(name).unwrap();
            let table = ContactTable::from_scene(&scene).unwrap();
            for pair in scene_pairs(&scene).unwrap() {
                let p = table.get(pair.kind);
                for (what, ours, yade) in [
                    ("kn", p.kn, pair.kn()),
                    ("gamma_n", p.gamma_n, pair.cn()),
                    ("kt", p.kt, pair.ks()),
                    ("gamma_t", p.gamma_t, pair.cs()),
                ] {
                    assert!(
                        ((yade - ours) / ours).abs() < 1e-9,
                        "{name} {:?} {what}: ours {ours:e}, YADE {yade:e}",
                        pair.kind
                    );
                }
            }
        }
    }

    #[test]
    fn attractive_scene_is_refused() {
        let mut scene = presets::load("s46").unwrap();
        scene.contact.normal_force = NormalForceSetting::Attractive;
        let err = scene_pairs(&scene).unwrap_err().to_string();
        assert!(err.contains("always clips"), "{err}");
    }

    #[test]
    fn tangential_ratios_yade_cannot_express_are_refused() {
        let mut scene = presets::load("s46").unwrap();
        scene.contact.tangential_stiffness_ratio = 1.0;
        let err = scene_pairs(&scene).unwrap_err().to_string();
        assert!(
            err.contains("contact.lower_lower") && err.contains("2/7"),
            "{err}"
        );
    }
}
