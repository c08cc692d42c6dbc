//! The per-pair contact table derived from a scene: what every code is handed.

use super::formulas::{normal_coefficients, verlet_stability_limit, FormulaError};
use super::species::SpeciesTable;
use super::tangential::TANGENTIAL_MASS_FRACTION;
use crate::scene::{NormalForceSetting, PairKind, Scene};

/// Derived parameters of one pair kind; SI units.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PairParams {
    /// Effective mass m_eff (kg): m1 m2 / (m1 + m2); m of the sphere against a wall, the plate,
    /// the floor or a frozen (kinematic) lower sphere.
    pub m_eff: f64,
    /// Tangential effective mass m_t (kg): the mass the contact point's tangential motion
    /// has, 1/m_t = 1/m_eff + sum R^2/I over the rotating bodies. For solid spheres
    /// (I = 2/5 m R^2) that rotate, m_t = 2/7 m_eff
    /// ([`crate::contact::tangential::TANGENTIAL_MASS_FRACTION`]); with
    /// `contact.rotation = false`, m_t = m_eff.
    pub m_t: f64,
    /// Normal stiffness k_n (N/m).
    pub kn: f64,
    /// Normal damping gamma_n (N s/m).
    pub gamma_n: f64,
    /// Tangential stiffness k_t = ratio k_n (N/m).
    pub kt: f64,
    /// Tangential damping gamma_t = ratio gamma_n (N s/m).
    pub gamma_t: f64,
    /// Coulomb coefficient mu.
    pub mu: f64,
    /// The set restitution e.
    pub restitution: f64,
}

/// Contact parameters for every pair kind of a scene.
#[derive(Debug, Clone, PartialEq)]
pub struct ContactTable {
    /// Normal-force setting the coefficients were derived for.
    pub setting: NormalForceSetting,
    /// Collision time t_c (s).
    pub collision_time: f64,
    params: [PairParams; 7],
    species: SpeciesTable,
}

impl ContactTable {
    /// Derives the table; an error names the scene field at fault.
    pub fn from_scene(scene: &Scene) -> Result<ContactTable, (String, FormulaError)> {
        let m_lower = scene.species.lower.mass();
        let m_tracer = scene.species.tracer.mass();
        let frozen = scene.lower_layer.frozen;
        let c = &scene.contact;
        let mut params = [None; 7];
        for (slot, kind) in params.iter_mut().zip(PairKind::ALL) {
            let spec = c.pair(kind);
            let m_eff = match kind {
                PairKind::LowerLower => 0.5 * m_lower,
                PairKind::LowerTracer if frozen => m_tracer,
                PairKind::LowerTracer => m_lower * m_tracer / (m_lower + m_tracer),
                PairKind::LowerPlate | PairKind::LowerWall => m_lower,
                PairKind::TracerPlate | PairKind::TracerWall | PairKind::TracerFloor => m_tracer,
            };
            let field = format!("contact.{}.restitution", kind.field());
            let n = normal_coefficients(spec.restitution, c.collision_time, m_eff, c.normal_force)
                .map_err(|e| (field, e))?;
            *slot = Some(PairParams {
                m_eff,
                m_t: if c.rotation {
                    TANGENTIAL_MASS_FRACTION * m_eff
                } else {
                    m_eff
                },
                kn: n.kn,
                gamma_n: n.gamma_n,
                kt: c.tangential_stiffness_ratio * n.kn,
                gamma_t: c.tangential_damping_ratio * n.gamma_n,
                mu: spec.friction,
                restitution: spec.restitution,
            });
        }
        let species = SpeciesTable::of(scene);
        debug_assert!(species.missing_pairs().is_empty(), "{species:?}");
        Ok(ContactTable {
            setting: c.normal_force,
            collision_time: c.collision_time,
            params: params.map(|p| p.expect("every kind filled")),
            species,
        })
    }

    /// The scene's species and the pair kind of each pair and surface contact.
    pub fn species(&self) -> &SpeciesTable {
        &self.species
    }

    /// Parameters of one pair kind.
    pub fn get(&self, kind: PairKind) -> &PairParams {
        &self.params[kind as usize]
    }

    /// Largest stable velocity-Verlet step (s) over all pairs, normal and tangential, and the
    /// pair that sets it. The tangential oscillation has effective mass m_t
    /// ([`PairParams::m_t`]: 2/7 m_eff for rolling solid spheres, m_eff without rotation).
    pub fn stability_limit(&self) -> (f64, PairKind) {
        PairKind::ALL
            .iter()
            .map(|&kind| {
                let p = self.get(kind);
                let normal = verlet_stability_limit(p.kn, p.gamma_n, p.m_eff);
                let tangential = if p.mu > 0.0 && p.kt > 0.0 {
                    verlet_stability_limit(p.kt, p.gamma_t, p.m_t)
                } else {
                    f64::INFINITY
                };
                (normal.min(tangential), kind)
            })
            .fold((f64::INFINITY, PairKind::LowerLower), |a, b| {
                if b.0 < a.0 {
                    b
                } else {
                    a
                }
            })
    }
}

impl ContactTable {
    /// Largest step (s) at which a velocity-Verlet kick of the dashpot alone does not reverse
    /// the relative velocity, over all pairs, and the pair that sets it: m_eff / gamma_n
    /// (the kick multiplies the approach speed by 1 - gamma_n dt / m_eff), normal and, with
    /// friction, tangential (effective mass m_t). Beyond it the step is still stable but
    /// an overdamped contact (e near 0) rebounds spuriously; only the at-step force needs it
    /// (the onset-resolved scheme's matched damping stays below it at any dt).
    pub fn dashpot_limit(&self) -> (f64, PairKind) {
        let limit = |m: f64, gamma: f64| {
            if gamma > 0.0 {
                m / gamma
            } else {
                f64::INFINITY
            }
        };
        PairKind::ALL
            .iter()
            .map(|&kind| {
                let p = self.get(kind);
                let tangential = if p.mu > 0.0 {
                    limit(p.m_t, p.gamma_t)
                } else {
                    f64::INFINITY
                };
                (limit(p.m_eff, p.gamma_n).min(tangential), kind)
            })
            .fold((f64::INFINITY, PairKind::LowerLower), |a, b| {
                if b.0 < a.0 {
                    b
                } else {
                    a
                }
            })
    }
}
