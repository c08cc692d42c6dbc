//! Tangential force laws: a spring with history plus a dashpot, capped by Coulomb friction.
//!
//! With history xi (m), the tangential displacement accumulated over the contact, and v_t the
//! tangential velocity of the contact point of body 1 relative to body 2 (m/s):
//!   xi <- R(xi) + v_t dt         (R: projection onto the current tangent plane, length kept)
//!   F_t = -k_t xi - gamma_t v_t
//!   if |F_t| > mu F_n: F_t <- mu F_n F_t / |F_t| and xi <- -(F_t + gamma_t v_t) / k_t
//! (the history is rewound so the spring alone carries the Coulomb force minus the dashpot,
//! the "history" model of LIGGGHTS `tangential_model_history.h` and Cundall & Strack 1979).
//! With mu = 0 everywhere the engine uses [`Frictionless`]: no history, no torque, no rotation.

use crate::dem::vec3::{axpy, dot, norm2, scale, sub, V3};

/// A tangential law, a type parameter of the engine.
pub trait TangentialLaw: Copy + Send + Sync + 'static {
    /// False when the law never produces a tangential force (rotation is then not integrated).
    const ACTIVE: bool;

    /// The tangential force on body 1 (N) from the contact-point tangential velocity `v_t`
    /// (m/s), the unit normal `n` (from body 2 to body 1), the normal force magnitude `f_n`
    /// (N), and the history `xi` (m), updated in place, over a step `dt` (s).
    #[allow(clippy::too_many_arguments)]
    fn force(kt: f64, gamma_t: f64, mu: f64, f_n: f64, n: V3, v_t: V3, xi: &mut V3, dt: f64) -> V3;
}

/// No tangential force at all.
#[derive(Debug, Clone, Copy)]
pub struct Frictionless;

/// Spring with history, dashpot, Coulomb cap (module documentation).
#[derive(Debug, Clone, Copy)]
pub struct CoulombHistory;

impl TangentialLaw for Frictionless {
    const ACTIVE: bool = false;
    #[inline(always)]
    fn force(_: f64, _: f64, _: f64, _: f64, _: V3, _: V3, _: &mut V3, _: f64) -> V3 {
        [0.0; 3]
    }
}

impl TangentialLaw for CoulombHistory {
    const ACTIVE: bool = true;
    #[inline(always)]
    fn force(kt: f64, gamma_t: f64, mu: f64, f_n: f64, n: V3, v_t: V3, xi: &mut V3, dt: f64) -> V3 {
        rotate_onto_plane(xi, n);
        axpy(xi, dt, v_t);
        let mut f = [0.0; 3];
        axpy(&mut f, -kt, *xi);
        axpy(&mut f, -gamma_t, v_t);
        let f2 = norm2(f);
        let cap = mu * f_n.max(0.0);
        if f2 > cap * cap {
            let f_cap = if f2 > 0.0 {
                scale(f, cap / f2.sqrt())
            } else {
                [0.0; 3]
            };
            if kt > 0.0 {
                let mut rewound = scale(f_cap, -1.0 / kt);
                axpy(&mut rewound, -gamma_t / kt, v_t);
                *xi = rewound;
            }
            return f_cap;
        }
        f
    }
}

/// Removes the normal part of the history and restores its length (the contact frame turned).
#[inline(always)]
fn rotate_onto_plane(xi: &mut V3, n: V3) {
    let len2 = norm2(*xi);
    if len2 == 0.0 {
        return;
    }
    let projected = sub(*xi, scale(n, dot(*xi, n)));
    let p2 = norm2(projected);
    *xi = if p2 > 0.0 {
        scale(projected, (len2 / p2).sqrt())
    } else {
        [0.0; 3]
    };
}
