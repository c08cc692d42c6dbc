//! Tangential force laws: a spring with history plus a dashpot, with Coulomb friction.
//!
//! With history xi (m), the tangential displacement accumulated over the contact, and v_t the
//! tangential velocity of the contact point of body 1 relative to body 2 (m/s):
//!
//! ```text
//! xi <- R(xi) + v_t dt         (R: onto the current tangent plane, length kept)
//! F_s = -k_t xi                (the elastic part)
//! ```
//!
//! and the Coulomb test in one of two forms ([`crate::scene::CoulombTest`]):
//!
//! * [`ElasticPart`], the test both external codes make (LIGGGHTS 3.8
//!   `tangential_model_history.h`, YADE `Law2_ScGeom_ViscElPhys_Basic`): the elastic part alone
//!   is compared with mu |F_n|:
//!   sliding (|F_s| > mu |F_n|): F_t = mu |F_n| F_s / |F_s| and xi <- -F_t / k_t (no dashpot);
//!   sticking: F_t = F_s - gamma_t v_t (the dashpot may exceed mu |F_n|).
//!   A contact that starts to slip at speed |v_t| sticks for t_s = mu |F_n| / (k_t |v_t|):
//!   the spring is still short while the dashpot already pulls with gamma_t |v_t|, so once dt
//!   resolves t_s the tangential impulse exceeds Coulomb's mu times the normal one, by
//!   mu |F_n| (gamma_t / k_t - t_s / 2) under a constant load (the unit test
//!   `the_elastic_part_excess_appears_only_once_the_step_resolves_the_stick_phase`), in every
//!   code using this test; at a dt longer than t_s the first step already slides and there
//!   is no excess. For one impact the excess converges to a finite value as dt -> 0. t_s
//!   vanishes with the load, so in a layer of barely loaded contacts that restart often (ph's
//!   close-packed layer) no dt resolves them all, and its statistics keep moving as dt falls.
//!   The sizes measured (a fast oblique impact's excess, ph's lower-layer <v^2> against dt)
//!   are in `docs/results.md`, "The elastic-part Coulomb test".
//! * [`TotalForce`], strict Coulomb: the whole force F = F_s - gamma_t v_t is capped; if
//!   |F| > mu |F_n|, F <- mu |F_n| F / |F| and xi <- -(F + gamma_t v_t) / k_t (the history
//!   rewound so spring + dashpot give F).
//!
//! LIGGGHTS projects the history onto the tangent plane (it shrinks as the normal turns), YADE
//! rotates it; bilayer rotates, keeping its length. With mu = 0 everywhere the engine uses
//! [`Frictionless`]: no history, no torque, no rotation.
//!
//! The paper asks only for "a tangential force related to the normal force and respecting
//! Coulomb friction" (Combs et al., section II). Besides the spring with history above
//! ([`crate::scene::TangentialLawKind::SpringHistory`]) its words allow two laws without a
//! spring or history, chosen by `contact.tangential_law`:
//!
//! * [`ViscousCoulomb`], viscous dynamic friction capped by Coulomb (Cundall & Strack's
//!   dashpot without the spring; LIGGGHTS's `tangential no_history`):
//!   F_t = -min(gamma_t |v_t|, mu |F_n|) v_t / |v_t|.
//! * [`Sliding`], pure Coulomb sliding F_t = -mu |F_n| v_t / |v_t|, regularised by the time
//!   step: the force is at most what stops the contact point's tangential motion within one
//!   step, m_t |v_t| / dt, with m_t the tangential effective mass
//!   ([`crate::contact::PairParams::m_t`]: 2/7 m_eff for rolling solid spheres, m_eff when
//!   `contact.rotation = false`). So F_t = -min(m_t |v_t| / dt, mu |F_n|) v_t / |v_t|: slipping contacts
//!   feel exactly mu |F_n| and a contact whose slip would reverse within the step stops
//!   instead (a discrete stick); as dt -> 0 it tends to the ideal Coulomb law.

use super::geometry::{ContactGeom, NormalStep};
use super::PairParams;
use nalgebra::Vector3;

/// A 3-vector of f64 (units of whatever it holds).
type V3 = Vector3<f64>;

/// A tangential law, a type parameter of the engine.
pub trait TangentialLaw: Copy + Send + Sync + 'static {
    /// False when the law never produces a tangential force (rotation is then not integrated).
    const ACTIVE: bool;
    /// True when the law keeps a history per contact (the engine then zeroes it when the
    /// contact opens); false: the history is neither read nor written.
    const HISTORY: bool;
    /// What the law reads for a pair, derived once before the run.
    type Params: Copy + Default + std::fmt::Debug + Send + Sync + 'static;

    /// The parameters for a pair's physical ones, given the normal law's coefficients at the
    /// step (to which k_t and gamma_t keep their ratios, [`NormalStep::tangential`]).
    fn params(pair: &PairParams, normal: NormalStep) -> Self::Params;

    /// The tangential force on body 1 (N) of contact `g` (its normal and contact-point
    /// tangential velocity) under the normal force magnitude `f_n` (N), with the history `xi`
    /// (m), updated in place, over a step `dt` (s).
    fn force(p: &Self::Params, g: &ContactGeom, f_n: f64, xi: &mut V3, dt: f64) -> V3;
}

impl NormalStep {
    /// (k_t (N/m), gamma_t (N s/m)) at the step: the pair's physical ones scaled as the normal
    /// law scaled k_n and gamma_n (unchanged for a law evaluated with the physical ones).
    pub fn tangential(self, pair: &PairParams) -> (f64, f64) {
        let kt = if pair.kn > 0.0 {
            pair.kt * self.kn / pair.kn
        } else {
            pair.kt
        };
        let gamma_t = if pair.gamma_n > 0.0 {
            pair.gamma_t * self.gamma_n / pair.gamma_n
        } else {
            pair.gamma_t
        };
        (kt, gamma_t)
    }
}

/// [`ViscousCoulomb`]'s coefficients at the step (SI).
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct ViscousParams {
    /// gamma_t (N s/m), the force per unit slip speed below the cap.
    pub gamma_t: f64,
    /// Coulomb coefficient mu.
    pub mu: f64,
}

/// The spring-with-history law's coefficients at the step (SI).
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct SpringParams {
    /// k_t (N/m).
    pub kt: f64,
    /// gamma_t (N s/m).
    pub gamma_t: f64,
    /// Coulomb coefficient mu.
    pub mu: f64,
}

/// Viscous dynamic friction capped by Coulomb, no spring, no history (module documentation).
#[derive(Debug, Clone, Copy)]
pub struct ViscousCoulomb;

/// Pure Coulomb sliding, regularised by the time step (module documentation).
#[derive(Debug, Clone, Copy)]
pub struct Sliding;

/// Tangential effective mass of a contact between rolling solid spheres (or a sphere and a
/// wall) over the translational one: m_t = m I / (I + m R^2) = 2/7 m for I = 2/5 m R^2.
pub const TANGENTIAL_MASS_FRACTION: f64 = 2.0 / 7.0;

/// -min(magnitude_per_speed |v_t|, cap) v_t / |v_t|: a viscous force per unit slip speed,
/// capped (N).
#[inline(always)]
fn capped_viscous(v_t: V3, per_speed: f64, cap: f64) -> V3 {
    let speed = v_t.norm();
    if speed == 0.0 {
        return V3::zeros();
    }
    let magnitude = (per_speed * speed).min(cap);
    v_t * (-magnitude / speed)
}

impl TangentialLaw for ViscousCoulomb {
    const ACTIVE: bool = true;
    const HISTORY: bool = false;
    type Params = ViscousParams;
    fn params(pair: &PairParams, normal: NormalStep) -> ViscousParams {
        ViscousParams {
            gamma_t: normal.tangential(pair).1,
            mu: pair.mu,
        }
    }
    #[inline(always)]
    fn force(p: &ViscousParams, g: &ContactGeom, f_n: f64, _: &mut V3, _: f64) -> V3 {
        capped_viscous(g.v_t, p.gamma_t, p.mu * f_n.abs())
    }
}

/// [`Sliding`]'s coefficients: the tangential effective mass m_t (kg) and mu. Its force per
/// unit slip speed, m_t / dt, depends on the step it is evaluated over (a fraction of dt where
/// an onset-resolved contact starts or ends), so it is formed in the force, not here.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct SlidingParams {
    /// Tangential effective mass m_t (kg), [`PairParams::m_t`].
    pub m_t: f64,
    /// Coulomb coefficient mu.
    pub mu: f64,
}

impl TangentialLaw for Sliding {
    const ACTIVE: bool = true;
    const HISTORY: bool = false;
    type Params = SlidingParams;
    fn params(pair: &PairParams, _: NormalStep) -> SlidingParams {
        SlidingParams {
            m_t: pair.m_t,
            mu: pair.mu,
        }
    }
    #[inline(always)]
    fn force(p: &SlidingParams, g: &ContactGeom, f_n: f64, _: &mut V3, dt: f64) -> V3 {
        capped_viscous(g.v_t, p.m_t / dt, p.mu * f_n.abs())
    }
}

/// No tangential force at all.
#[derive(Debug, Clone, Copy)]
pub struct Frictionless;

/// Which force the Coulomb test compares with mu |F_n| (module documentation).
pub trait CoulombTest: Copy + Send + Sync + 'static {
    /// The tangential force from the elastic part `spring` (N), the dashpot `damping`
    /// (N, -gamma_t v_t) and the cap mu |F_n| (N); rewinds the history `xi` (m) when sliding.
    fn apply(spring: V3, damping: V3, cap: f64, kt: f64, xi: &mut V3) -> V3;
}

/// The elastic part alone is tested; the dashpot is dropped when sliding (LIGGGHTS, YADE).
#[derive(Debug, Clone, Copy)]
pub struct ElasticPart;

/// The whole tangential force is capped at mu |F_n| (strict Coulomb).
#[derive(Debug, Clone, Copy)]
pub struct TotalForce;

impl CoulombTest for ElasticPart {
    #[inline(always)]
    fn apply(spring: V3, damping: V3, cap: f64, kt: f64, xi: &mut V3) -> V3 {
        let s2 = spring.norm_squared();
        if s2 > cap * cap {
            let sliding = spring * (cap / s2.sqrt());
            *xi = if kt > 0.0 {
                sliding * (-1.0 / kt)
            } else {
                V3::zeros()
            };
            return sliding;
        }
        spring + damping
    }
}

impl CoulombTest for TotalForce {
    #[inline(always)]
    fn apply(spring: V3, damping: V3, cap: f64, kt: f64, xi: &mut V3) -> V3 {
        let f = spring + damping;
        let f2 = f.norm_squared();
        if f2 > cap * cap {
            let sliding = if f2 > 0.0 {
                f * (cap / f2.sqrt())
            } else {
                V3::zeros()
            };
            *xi = if kt > 0.0 {
                (sliding - damping) * (-1.0 / kt)
            } else {
                V3::zeros()
            };
            return sliding;
        }
        f
    }
}

impl TangentialLaw for Frictionless {
    const ACTIVE: bool = false;
    const HISTORY: bool = false;
    type Params = ();
    fn params(_: &PairParams, _: NormalStep) {}
    #[inline(always)]
    fn force(_: &(), _: &ContactGeom, _: f64, _: &mut V3, _: f64) -> V3 {
        V3::zeros()
    }
}

/// Spring with history and dashpot under the Coulomb test `C` (module documentation).
#[derive(Debug, Clone, Copy)]
pub struct CoulombHistory<C: CoulombTest>(C);

impl<C: CoulombTest> TangentialLaw for CoulombHistory<C> {
    const ACTIVE: bool = true;
    const HISTORY: bool = true;
    type Params = SpringParams;
    fn params(pair: &PairParams, normal: NormalStep) -> SpringParams {
        let (kt, gamma_t) = normal.tangential(pair);
        SpringParams {
            kt,
            gamma_t,
            mu: pair.mu,
        }
    }
    #[inline(always)]
    fn force(p: &SpringParams, g: &ContactGeom, f_n: f64, xi: &mut V3, dt: f64) -> V3 {
        let (kt, gamma_t, mu, n, v_t) = (p.kt, p.gamma_t, p.mu, g.n, g.v_t);
        if f_n == 0.0 {
            // No normal force, no contact: nothing to stick to and nothing to remember. The
            // onset-resolved law looks ahead of the contact with F_n = 0; the total-force test
            // would otherwise rewind the history to -gamma_t v_t / k_t there and start the
            // contact with a preloaded spring, an error that does not vanish as dt -> 0. The
            // elastic-part test reaches the same zero history and force by itself.
            *xi = V3::zeros();
            return V3::zeros();
        }
        rotate_onto_plane(xi, n);
        *xi += v_t * dt;
        C::apply(*xi * -kt, v_t * -gamma_t, mu * f_n.abs(), kt, xi)
    }
}

/// Removes the normal part of the history and restores its length (the contact frame turned).
/// A history already in the plane (always so against the plate and the floor, whose normal
/// is fixed) is left as it is: the projection and rescaling would give back the same bits.
#[inline(always)]
fn rotate_onto_plane(xi: &mut V3, n: V3) {
    let along = xi.dot(&n);
    if along == 0.0 {
        return;
    }
    let len2 = xi.norm_squared();
    let projected = *xi - n * along;
    let p2 = projected.norm_squared();
    *xi = if p2 > 0.0 {
        projected * (len2 / p2).sqrt()
    } else {
        V3::zeros()
    };
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    fn unit(v: [f64; 3]) -> V3 {
        let v = V3::from(v);
        v * (1.0 / v.norm())
    }

    /// A contact of normal `n` slipping at `v_t` (m/s); the laws here read no overlap.
    fn slipping(n: V3, v_t: V3) -> ContactGeom {
        ContactGeom {
            n,
            delta: 0.0,
            delta_dot: 0.0,
            v_t,
        }
    }

    /// The spring law's force (N) with k_t (N/m), gamma_t (N s/m) and mu.
    fn spring<C: CoulombTest>(
        (kt, gamma_t, mu): (f64, f64, f64),
        f_n: f64,
        g: &ContactGeom,
        xi: &mut V3,
        dt: f64,
    ) -> V3 {
        CoulombHistory::<C>::force(&SpringParams { kt, gamma_t, mu }, g, f_n, xi, dt)
    }

    #[test]
    fn no_normal_force_leaves_no_tangential_force_and_no_history_in_either_test() {
        let (n, v_t) = (V3::new(0.0, 0.0, 1.0), V3::new(0.3, 0.0, 0.0));
        for strict in [false, true] {
            let mut xi = V3::new(2e-6, 1e-6, 0.0);
            let (law, g) = ((1e5, 2.0, 0.3), slipping(n, v_t));
            let f = if strict {
                spring::<TotalForce>(law, 0.0, &g, &mut xi, 1e-6)
            } else {
                spring::<ElasticPart>(law, 0.0, &g, &mut xi, 1e-6)
            };
            // Without the guard the total-force test rewinds xi to -gamma_t v_t / k_t.
            assert_eq!((f, xi), (V3::zeros(), V3::zeros()), "strict = {strict}");
        }
    }

    /// The tangential impulse (N s, along the slip) of a contact that starts at rest history
    /// and slides at `speed` (m/s) under a steady load `f_n` (N) for `duration` (s), stepped
    /// at `dt` (s), with the Coulomb test `C`.
    fn starting_contact_impulse<C: CoulombTest>(
        law: (f64, f64, f64),
        f_n: f64,
        speed: f64,
        duration: f64,
        dt: f64,
    ) -> f64 {
        let g = slipping(V3::z(), V3::new(speed, 0.0, 0.0));
        let mut xi = V3::zeros();
        let steps = (duration / dt).round() as usize;
        (0..steps)
            .map(|_| -spring::<C>(law, f_n, &g, &mut xi, dt).x * dt)
            .sum()
    }

    /// Why no time step converges ph's close-packed layer under the elastic-part test
    /// (`reference/tradeoff/README.md`): a contact that starts sliding at speed V under a load
    /// F_n sticks for t_s = mu F_n / (k_t V), and while it sticks the dashpot adds gamma_t V
    /// uncapped. Once dt resolves t_s that gives an impulse mu F_n (T - t_s / 2) + gamma_t mu
    /// F_n / k_t instead of Coulomb's mu F_n T; at a step longer than t_s the first step
    /// already slides and the excess is absent. t_s shrinks with the load, so a layer whose
    /// contacts restart often under about one sphere's weight meets this threshold at
    /// n = 25-400. Strict Coulomb gives mu F_n T at every step. Numbers: ph's lower-lower pair
    /// as the preset derives it, one lower sphere's weight, a slip of 3 mm/s, over one
    /// collision time.
    #[test]
    fn the_elastic_part_excess_appears_only_once_the_step_resolves_the_stick_phase() {
        let scene = crate::scene::presets::load("ph").unwrap();
        let table = crate::contact::ContactTable::from_scene(&scene).unwrap();
        let pair = table.get(crate::contact::PairKind::LowerLower);
        let law = (pair.kt, pair.gamma_t, pair.mu);
        let t_c = scene.contact.collision_time;
        let (f_n, speed, duration) = (2.0 * pair.m_eff * scene.gravity, 3e-3, t_c);
        let coulomb = law.2 * f_n * duration;
        let t_s = law.2 * f_n / (law.0 * speed);
        // Whole numbers of steps in the duration.
        let (coarse, fine) = (t_c / 25.0, duration / (200.0 * duration / t_s).round());
        assert!(coarse > t_s && fine * 100.0 < t_s, "t_s = {t_s:e} s");
        let relative = |j: f64| j / coulomb - 1.0;
        for dt in [coarse, fine] {
            let strict = starting_contact_impulse::<TotalForce>(law, f_n, speed, duration, dt);
            assert!(
                relative(strict).abs() < 1e-9,
                "strict at dt = {dt:e}: {}",
                relative(strict)
            );
        }
        let at_coarse = starting_contact_impulse::<ElasticPart>(law, f_n, speed, duration, coarse);
        assert!(
            relative(at_coarse).abs() < 1e-9,
            "elastic part at t_c/25: {}",
            relative(at_coarse)
        );
        let at_fine = starting_contact_impulse::<ElasticPart>(law, f_n, speed, duration, fine);
        let expected = (law.1 / law.0 - 0.5 * t_s) / duration;
        assert!(expected > 0.15, "the excess is {expected}");
        assert!(
            (relative(at_fine) / expected - 1.0).abs() < 0.01,
            "elastic part resolved: excess {} against {expected}",
            relative(at_fine)
        );
    }

    proptest! {
        /// After every call the spring carries at most mu |F_n|, the history lies in the
        /// tangent plane, and the force exceeds mu |F_n| only by the sticking dashpot; the
        /// strict law never exceeds mu |F_n|.
        #[test]
        fn coulomb_test_on_the_spring(
            kt in 1e3f64..1e7, gamma_t in 0.0f64..10.0, mu in 0.0f64..10.0, f_n in 0.0f64..10.0,
            n in [-1.0f64..1.0, -1.0f64..1.0, 0.1f64..1.0],
            v in [-1.0f64..1.0, -1.0f64..1.0, -1.0f64..1.0],
            xi0 in [-1e-5f64..1e-5, -1e-5f64..1e-5, -1e-5f64..1e-5],
        ) {
            let n = unit(n);
            let v = V3::from(v);
            let v_t = v - n * v.dot(&n);
            let xi0 = V3::from(xi0);
            let mut xi = xi0;
            let g = slipping(n, v_t);
            let f = spring::<ElasticPart>((kt, gamma_t, mu), f_n, &g, &mut xi, 1e-6);
            let cap = mu * f_n;
            prop_assert!(kt * xi.norm() <= cap * (1.0 + 1e-9),
                "spring {} > mu F_n {cap}", kt * xi.norm());
            let mut xi_strict = xi0;
            let strict = spring::<TotalForce>((kt, gamma_t, mu), f_n, &g, &mut xi_strict, 1e-6);
            prop_assert!(strict.norm() <= cap * (1.0 + 1e-9) + 1e-12, "strict |F_t| {} > {cap}", strict.norm());
            prop_assert!(xi_strict.dot(&n).abs() <= 1e-9 * xi_strict.norm() + 1e-18);
            prop_assert!(xi.dot(&n).abs() <= 1e-9 * xi.norm() + 1e-18, "history leaves the plane");
            prop_assert!(f.norm() <= cap * (1.0 + 1e-9) + gamma_t * v_t.norm() + 1e-12,
                "|F_t| = {} beyond mu F_n + gamma_t |v_t|", f.norm());
        }

        /// The laws without history never exceed mu |F_n|, oppose the slip, leave the history
        /// alone, and are the smaller of their viscous force and the cap.
        #[test]
        fn laws_without_history_oppose_the_slip_within_coulomb(
            gamma_t in 0.0f64..10.0, mu in 0.0f64..2.0, f_n in -10.0f64..10.0,
            m_t in 1e-6f64..1e-3, dt in 1e-8f64..1e-5,
            v_t in [-1.0f64..1.0, -1.0f64..1.0, -1.0f64..1.0],
        ) {
            let v_t = V3::from(v_t);
            let speed = v_t.norm();
            let cap = mu * f_n.abs();
            let g = slipping(V3::z(), v_t);
            let (viscous, sliding) = (ViscousParams { gamma_t, mu }, SlidingParams { m_t, mu });
            for (f, per_speed) in [
                (ViscousCoulomb::force(&viscous, &g, f_n, &mut V3::zeros(), dt), gamma_t),
                (Sliding::force(&sliding, &g, f_n, &mut V3::zeros(), dt), m_t / dt),
            ] {
                let magnitude = f.norm();
                prop_assert!(magnitude <= cap * (1.0 + 1e-12), "{magnitude} > {cap}");
                prop_assert!(f.dot(&v_t) <= 0.0);
                let expected = (per_speed * speed).min(cap);
                prop_assert!((magnitude - expected).abs() <= 1e-12 * expected.max(1e-300), "{magnitude} vs {expected}");
            }
            let mut xi = V3::new(1e-6, 0.0, 0.0);
            ViscousCoulomb::force(&viscous, &g, f_n, &mut xi, dt);
            prop_assert_eq!(xi, V3::new(1e-6, 0.0, 0.0));
        }
    }
}
