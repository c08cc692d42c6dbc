//! What a contact law is handed: the contact's geometry and kinematics at the step, computed
//! once by the force loop ([`ContactGeom`]), and the coefficients each law derived for the pair
//! from the scene before the run ([`LawParams`]).
//!
//! The laws own their parameters, as LAMMPS's granular sub-models (`pair_style granular`, one
//! class per normal, damping and tangential model, each reading its own coefficients) and
//! LIGGGHTS's contact-model templates (`ContactModel<GranStyle<Normal, Tangential, ...>>`) do:
//! the force loop neither knows nor passes which numbers a law needs.

use super::normal::NormalLaw;
use super::tangential::TangentialLaw;
use nalgebra::Vector3;

/// A 3-vector of f64 (units of whatever it holds).
type V3 = Vector3<f64>;

/// One contact between body 1 and body 2 at the step (SI). Body 2 may be a wall, the plate or
/// the virtual floor (infinite mass, lever arm 0).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ContactGeom {
    /// Unit normal, from body 2 to body 1.
    pub n: V3,
    /// Overlap delta (m): the sum of the radii minus the distance; > 0 in contact.
    pub delta: f64,
    /// Rate of overlap d(delta)/dt = -v_rel . n (m/s), positive while the surfaces approach.
    pub delta_dot: f64,
    /// Tangential velocity of body 1's contact point relative to body 2's, v_rel - (v_rel . n) n
    /// (m/s).
    pub v_t: V3,
}

impl ContactGeom {
    /// The contact of normal `n` and overlap `delta` (m) whose contact points move at `v_rel`
    /// (m/s, body 1 relative to body 2).
    #[inline(always)]
    pub fn new(n: V3, delta: f64, v_rel: V3) -> ContactGeom {
        let vn = v_rel.dot(&n);
        ContactGeom {
            n,
            delta,
            delta_dot: -vn,
            v_t: v_rel - n * vn,
        }
    }
}

/// The normal law's stiffness k_n (N/m) and damping gamma_n (N s/m) at the step, next to the
/// physical ones: the tangential laws keep their coefficients' ratios to the normal ones
/// (k_t = ratio k_n, gamma_t = ratio gamma_n), so a law whose normal coefficients are matched to
/// the step scales its tangential ones alike.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct NormalStep {
    /// k_n at the step (N/m).
    pub kn: f64,
    /// gamma_n at the step (N s/m).
    pub gamma_n: f64,
}

/// The coefficients of one pair (or sphere-surface pair) as the engine's laws `N` and `T`
/// derived them for the step: what the force loop reads for every contact of that pair.
pub struct LawParams<N: NormalLaw, T: TangentialLaw> {
    /// The normal law's parameters.
    pub normal: N::Params,
    /// The tangential law's parameters.
    pub tangential: T::Params,
}

impl<N: NormalLaw, T: TangentialLaw> LawParams<N, T> {
    /// The coefficients the two laws use at step `dt` (s) for a pair's physical parameters.
    pub fn for_step(pair: &super::PairParams, dt: f64) -> Self {
        let normal = N::params(pair, dt);
        let tangential = T::params(pair, N::step(&normal));
        LawParams { normal, tangential }
    }
}

// Written out: a derive would ask N and T themselves (marker types) to be Clone, Debug.
impl<N: NormalLaw, T: TangentialLaw> Clone for LawParams<N, T> {
    fn clone(&self) -> Self {
        *self
    }
}
impl<N: NormalLaw, T: TangentialLaw> Copy for LawParams<N, T> {}
impl<N: NormalLaw, T: TangentialLaw> std::fmt::Debug for LawParams<N, T> {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("LawParams")
            .field("normal", &self.normal)
            .field("tangential", &self.tangential)
            .finish()
    }
}
impl<N: NormalLaw, T: TangentialLaw> Default for LawParams<N, T> {
    fn default() -> Self {
        LawParams {
            normal: N::Params::default(),
            tangential: T::Params::default(),
        }
    }
}
