//! The scene's contact table as LIGGGHTS atom types and `peratomtypepair` matrices, and the
//! force law LIGGGHTS 3.8.0 applies with them.
//!
//! # The law LIGGGHTS applies (`pair_style gran model hooke/stiffness tangential history`)
//!
//! Read from LIGGGHTS-PUBLIC `normal_model_hooke_stiffness.h`, `tangential_model_history.h` and
//! `surface_model_default.h`. Per contact of spheres i and j (a wall is j with no velocity and
//! no spin): delta_ij = x_i - x_j, r = |delta_ij|, n = delta_ij / r (points from j to i),
//! overlap delta = r_i + r_j - r, contact radii c_i = r_i - delta/2, c_j = r_j - delta/2 (a
//! wall contact has only c_i = r_i - delta/2).
//!
//! * Relative velocity of the contact point, v = v_i - v_j + n x (c_i w_i + c_j w_j); normal
//!   part v_n = v . n (negative while approaching), tangential part v_t = v - v_n n.
//!   Velocities are those LIGGGHTS holds at force time (velocity Verlet: the half-step ones).
//! * A sphere that exactly touches (delta = 0 up to rounding; seen at a wall) already feels
//!   the contact, and then only its damping force -gamma_n v_n: a step-sized kick whose
//!   presence depends on rounding, so an impact benchmark should not start contact at a step.
//! * Normal force along n: F_n = k_n delta - gamma_n v_n. With `limitForce on`, a negative
//!   F_n is set to 0 (the "clipped" setting); with `off` it stays attractive.
//!   (`absolute_damping on`: gamma_n and gamma_t are the given N s/m, not multiplied by m_eff.)
//! * Tangential history s (a displacement, m), per contact, zero when the contact forms and
//!   reset to zero as soon as the surfaces separate. Each step, *first* s += v_t dt, *then*
//!   s -= (s . n) n (the normal part is removed: the history is projected onto the current
//!   tangent plane, not rotated, so its length may shrink).
//! * Trial force F_t = -k_t s. If k_t |s| > mu |F_n| (F_n after clipping) the contact slips:
//!   F_t is scaled to length mu |F_n|, s is set to -F_t / k_t (so k_t |s| = mu |F_n|), and **no
//!   tangential damping** is added that step. Otherwise it sticks and F_t = -k_t s - gamma_t v_t:
//!   the damping term is added *after* the Coulomb test, so |F_t| may exceed mu |F_n| while
//!   sticking: in an oblique impact the first step usually sticks (|s| = |v_t| dt is small)
//!   and F_t ~ gamma_t v_t is then several times mu F_n for that step (measured: 1.63 N against
//!   mu F_n = 0.31 N for a steel sphere at v_t = 0.5 m/s, v_n = 0.1 m/s; 17 % more tangential
//!   impulse than Coulomb sliding gives). The test is strict (slip only if
//!   k_t |s| > mu |F_n|), so a contact whose normal force is clipped to 0 slips with F_t = 0
//!   and s reset to 0, except when s is already exactly 0, where the sticking branch gives
//!   F_t = -gamma_t v_t.
//! * Force on i: F_n n + F_t; on j: the opposite. Torque on i: -c_i n x F_t; on j: -c_j n x F_t
//!   (the same sign: the lever of j is +c_j n and its force -F_t). A wall gets no torque.
//! * No rolling resistance is applied (no `rolling_friction` option is given).
//!
//! # Atom types
//! 1 lower sphere, 2 tracer, 3 plate, 4 side wall, 5 virtual floor: the same numbering in every
//! deck. A pair that never touches (plate with side wall, lower sphere with the tracer-only
//! floor, ...) gets zeros; a periodic deck keeps type 4 with no wall using it.

use crate::contact::{PairKind, PairParams};

/// LIGGGHTS atom type of the lower spheres.
pub const LOWER: usize = 1;
/// LIGGGHTS atom type of the tracer.
pub const TRACER: usize = 2;
/// Material type of the plate wall.
pub const PLATE: usize = 3;
/// Material type of the cylindrical side wall.
pub const SIDE_WALL: usize = 4;
/// Material type of the tracer-only virtual floor.
pub const FLOOR: usize = 5;
/// Number of atom types of a scene deck.
pub const TYPE_COUNT: usize = 5;

/// The pair kind of two scene types (1-based, either order), or None if they never touch.
pub fn pair_of_types(a: usize, b: usize) -> Option<PairKind> {
    let (lo, hi) = (a.min(b), a.max(b));
    match (lo, hi) {
        (LOWER, LOWER) => Some(PairKind::LowerLower),
        (LOWER, TRACER) => Some(PairKind::LowerTracer),
        (LOWER, PLATE) => Some(PairKind::LowerPlate),
        (TRACER, PLATE) => Some(PairKind::TracerPlate),
        (LOWER, SIDE_WALL) => Some(PairKind::LowerWall),
        (TRACER, SIDE_WALL) => Some(PairKind::TracerWall),
        (TRACER, FLOOR) => Some(PairKind::TracerFloor),
        _ => None,
    }
}

/// One per-pair property LIGGGHTS reads from a `property/global ... peratomtypepair` fix.
#[derive(Debug, Clone, Copy)]
pub struct Property {
    /// LIGGGHTS property name.
    pub name: &'static str,
    /// What it is, for the deck comment.
    pub meaning: &'static str,
    /// The value of a pair.
    pub value: fn(&PairParams) -> f64,
}

/// The five properties `hooke/stiffness` with `absolute_damping on` and `tangential history`
/// needs.
pub const PROPERTIES: [Property; 5] = [
    Property {
        name: "kn",
        meaning: "normal stiffness k_n (N/m)",
        value: |p| p.kn,
    },
    Property {
        name: "kt",
        meaning: "tangential stiffness k_t (N/m)",
        value: |p| p.kt,
    },
    Property {
        name: "gamman_abs",
        meaning: "normal damping gamma_n (N s/m)",
        value: |p| p.gamma_n,
    },
    Property {
        name: "gammat_abs",
        meaning: "tangential damping gamma_t (N s/m)",
        value: |p| p.gamma_t,
    },
    Property {
        name: "coefficientFriction",
        meaning: "Coulomb coefficient mu",
        value: |p| p.mu,
    },
];

/// The `fix property/global` line of one property over `n` types, with `params_of(a, b)`
/// giving the parameters of types a, b (1-based) or None for zeros (never in contact).
pub fn matrix_line<'a>(
    fix_id: &str,
    property: &Property,
    n: usize,
    params_of: impl Fn(usize, usize) -> Option<&'a PairParams>,
) -> String {
    let mut line = format!(
        "fix {fix_id} all property/global {} peratomtypepair {n}",
        property.name
    );
    for a in 1..=n {
        for b in 1..=n {
            let value = params_of(a, b).map_or(0.0, property.value);
            line.push(' ');
            line.push_str(&number(value));
        }
    }
    line
}

/// A number as the deck writes it: shortest text that reads back to the same f64.
pub fn number(x: f64) -> String {
    format!("{x:e}")
}

/// The model part of a `pair_style gran` or `wall/gran` line for a normal-force setting and
/// a tangential law LIGGGHTS expresses ([`liggghts_tangential`]).
pub fn model_options(
    setting: crate::scene::NormalForceSetting,
    law: crate::scene::TangentialLawKind,
) -> (&'static str, String) {
    use crate::scene::TangentialLawKind as L;
    let limit = match setting {
        crate::scene::NormalForceSetting::Clipped => "on",
        crate::scene::NormalForceSetting::Attractive => "off",
    };
    let model = match law {
        L::SpringHistory => "model hooke/stiffness tangential history",
        // Refused by check_supported before a deck is written.
        L::ViscousCoulomb | L::Sliding => "model hooke/stiffness tangential no_history",
    };
    (model, format!("absolute_damping on limitForce {limit}"))
}

/// Refuses the tangential laws LIGGGHTS 3.8 cannot express. `tangential history` is the
/// spring with history; `tangential no_history` (LIGGGHTS-PUBLIC
/// `tangential_model_no_history.h`) is F_t = -min(mu |F_n|, gamma_t |v_t|) v_t/|v_t|, the
/// viscous Coulomb law, with gamma_t the `hooke/stiffness` tangential damping. Nothing in it
/// is Coulomb sliding regularised by the time step.
pub fn liggghts_tangential(law: crate::scene::TangentialLawKind) -> Result<(), String> {
    match law {
        crate::scene::TangentialLawKind::Sliding => Err(
            "contact.tangential_law = \"sliding\": LIGGGHTS 3.8 has no Coulomb sliding law \
             regularised by the time step (its no_history model is \"viscous_coulomb\"); \
             run it natively"
                .to_string(),
        ),
        _ => Ok(()),
    }
}
