//! Normal force laws: linear spring-dashpot F_n = k_n delta + gamma_n d(delta)/dt, in the two
//! settings of [`crate::scene::NormalForceSetting`], evaluated either plainly at the step or
//! with the contact's start and end resolved within the step ([`OnsetResolved`]). A law is a
//! type parameter of the engine, so the choice is made once per run, not per contact.

use super::geometry::{ContactGeom, NormalStep};
use super::PairParams;

/// Magnitude of the normal force (N, positive = repulsive) of a contact ([`ContactGeom`]:
/// overlap delta (m) and its rate d(delta)/dt (m/s, positive while approaching)), for a step
/// `dt` (s), from the parameters the law derived for the pair ([`NormalLaw::Params`]).
pub trait NormalLaw: Copy + Send + Sync + 'static {
    /// What the law reads for a pair, derived once before the run.
    type Params: Copy + Default + std::fmt::Debug + Send + Sync + 'static;
    /// The parameters the force loop uses for a pair at step `dt` (s), from its physical ones.
    fn params(pair: &PairParams, dt: f64) -> Self::Params;
    /// The stiffness and damping at the step, to which the tangential laws keep their ratios.
    fn step(p: &Self::Params) -> NormalStep;
    /// How far apart (m) two surfaces may still be and feel a force this step: 0 for a law
    /// evaluated at the step.
    fn lookahead(dt: f64) -> f64;
    /// F_n (N) of contact `g` over a step `dt` (s).
    fn force(p: &Self::Params, g: &ContactGeom, dt: f64) -> f64;
    /// The fraction of the step's kick window (0..=1) during which the surfaces of contact `g`
    /// touch: 1 for a law evaluated at the step. The tangential law acts over the same
    /// fraction, so that its Coulomb cap meets the normal force of the time in contact, not its
    /// window average.
    #[inline(always)]
    fn window_fraction(_g: &ContactGeom, _dt: f64) -> f64 {
        1.0
    }
}

/// The linear spring-dashpot's parameters at the step, F_n = k_n delta + gamma_n d(delta)/dt
/// (every law of this module).
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct LinearNormal {
    /// k_n (N/m).
    pub kn: f64,
    /// gamma_n (N s/m).
    pub gamma_n: f64,
    /// The pair's effective mass m_eff (kg), which estimates how fast the force changes.
    pub m_eff: f64,
}

impl LinearNormal {
    /// The physical coefficients of a pair, unchanged.
    pub fn physical(pair: &PairParams) -> LinearNormal {
        LinearNormal {
            kn: pair.kn,
            gamma_n: pair.gamma_n,
            m_eff: pair.m_eff,
        }
    }

    /// The coefficients matched to velocity Verlet's discrete map at `dt` (s),
    /// [`discrete_exact`].
    pub fn matched(pair: &PairParams, dt: f64) -> LinearNormal {
        let (kn, gamma_n) = discrete_exact(pair.kn, pair.gamma_n, pair.m_eff, dt);
        LinearNormal {
            kn,
            gamma_n,
            m_eff: pair.m_eff,
        }
    }

    fn step(&self) -> NormalStep {
        NormalStep {
            kn: self.kn,
            gamma_n: self.gamma_n,
        }
    }
}

/// Whether a law lets the dashpot pull (attractive) or clips the total force at zero.
pub trait Clipping: Copy + Send + Sync + 'static {
    /// The total force after clipping (N).
    fn clip(force: f64) -> f64;
    /// The clipped force averaged over the window [-dt/2, dt/2] (s) around the step, for a
    /// force `force` (N) changing at `rate` (N/s).
    fn clip_in_window(force: f64, rate: f64, dt: f64) -> f64;
}

/// The textbook law: the dashpot may pull at the end of a contact.
#[derive(Debug, Clone, Copy)]
pub struct Attractive;

/// The law clipped at zero: the contact ends when the force would become attractive
/// (as YADE's ViscEl law and LIGGGHTS `limitForce on`).
#[derive(Debug, Clone, Copy)]
pub struct Clipped;

impl Clipping for Attractive {
    #[inline(always)]
    fn clip(force: f64) -> f64 {
        force
    }
    #[inline(always)]
    fn clip_in_window(force: f64, _rate: f64, _dt: f64) -> f64 {
        force
    }
}

impl Clipping for Clipped {
    #[inline(always)]
    fn clip(force: f64) -> f64 {
        force.max(0.0)
    }
    /// A falling force F + F' tau that vanishes at s = -F / F' inside the window contributes
    /// the impulse F (s + h) + F' (s^2 - h^2) / 2 (h = dt/2), not F dt.
    #[inline(always)]
    fn clip_in_window(force: f64, rate: f64, dt: f64) -> f64 {
        let h = 0.5 * dt;
        if rate < 0.0 && force.abs() < -rate * h {
            let s = -force / rate;
            (force * (s + h) + 0.5 * rate * (s * s - h * h)) / dt
        } else {
            force.max(0.0)
        }
    }
}

/// The force at the step, as velocity Verlet in LAMMPS/LIGGGHTS/YADE evaluates it. Its
/// restitution error is first order in dt: the dashpot switches on (and, attractive, off)
/// abruptly, at a random point of the step.
#[derive(Debug, Clone, Copy)]
pub struct AtStep<C: Clipping>(C);

impl<C: Clipping> NormalLaw for AtStep<C> {
    type Params = LinearNormal;
    fn params(pair: &PairParams, _dt: f64) -> LinearNormal {
        LinearNormal::physical(pair)
    }
    fn step(p: &LinearNormal) -> NormalStep {
        p.step()
    }
    #[inline(always)]
    fn lookahead(_dt: f64) -> f64 {
        0.0
    }
    #[inline(always)]
    fn force(p: &LinearNormal, g: &ContactGeom, _dt: f64) -> f64 {
        C::clip(p.kn * g.delta + p.gamma_n * g.delta_dot)
    }
}

/// bilayer's scheme: velocity Verlet whose binary contact is exact at the steps, with the
/// contact's start and end resolved within the step. **Binary contacts only**: both
/// corrections assume the pair is alone (delta'' = -F / m_eff of that pair, coefficients matched
/// to that pair's oscillator), so a body in several contacts at once (a resting layer hit from
/// above, a chain) gets no such guarantee, and on the many-body statistics of s46 it does not
/// beat plain Verlet at equal cost (`reference/tradeoff/`). Two corrections:
///
/// 1. Coefficients matched to the discrete map ([`discrete_exact`]), so that inside a contact
///    the overlap at the steps is the exact damped oscillation (no O(dt) damping lag, no
///    O(dt^2) frequency shift).
/// 2. The force averaged over the kick window [t - dt/2, t + dt/2] of the step when the
///    contact starts or ends inside it, and, clipped, when the force vanishes inside it
///    ([`Clipping::clip_in_window`]).
///
/// Within the window the overlap is taken as linear in time, delta(t + tau) = delta +
/// delta_dot tau; it is zero at s = delta / |delta_dot| before (approach) or after
/// (separation) the step, s < 0 when the surfaces are still (or already) apart at the step.
/// When s < dt/2 the contact fills only u = s + dt/2 of the window (nothing if u <= 0), and the
/// exact impulses of the linear overlap are
///
/// ```text
/// spring:  k_n |delta_dot| u^2 / 2,    dashpot:  gamma_n delta_dot u,
/// ```
///
/// so the force applied for the step is their sum / dt. At s = dt/2 this equals the plain
/// force, so the law is continuous; away from the contact's ends it *is* the plain force.
#[derive(Debug, Clone, Copy)]
pub struct OnsetResolved<C: Clipping>(C);

/// Closing speed (m/s) up to which [`OnsetResolved`] finds a contact that starts in the second
/// half of a kick window; a faster approach loses part of its first window's impulse.
pub const LOOKAHEAD_SPEED: f64 = 10.0;

impl<C: Clipping> NormalLaw for OnsetResolved<C> {
    type Params = LinearNormal;
    fn params(pair: &PairParams, dt: f64) -> LinearNormal {
        LinearNormal::matched(pair, dt)
    }
    fn step(p: &LinearNormal) -> NormalStep {
        p.step()
    }
    /// Surfaces closing at up to [`LOOKAHEAD_SPEED`] meet within the kick window.
    #[inline(always)]
    fn lookahead(dt: f64) -> f64 {
        0.5 * LOOKAHEAD_SPEED * dt
    }
    #[inline(always)]
    fn force(p: &LinearNormal, g: &ContactGeom, dt: f64) -> f64 {
        let (kn, gamma_n, m_eff) = (p.kn, p.gamma_n, p.m_eff);
        let (delta, delta_dot) = (g.delta, g.delta_dot);
        let speed = delta_dot.abs();
        let half = 0.5 * dt;
        if delta >= speed * half {
            // Where a clipped force vanishes inside the window, only its positive part acts:
            // its rate is k_n delta' + gamma_n delta'', with delta'' = -F / m_eff (binary).
            let force = kn * delta + gamma_n * delta_dot;
            let rate = kn * delta_dot - gamma_n * force / m_eff;
            return C::clip_in_window(force, rate, dt);
        }
        let u = delta / speed + half;
        if u <= 0.0 {
            return 0.0;
        }
        C::clip((0.5 * kn * speed * u * u + gamma_n * delta_dot * u) / dt)
    }
    /// u / dt where the contact starts or ends inside the window (u as in [`Self::force`]),
    /// else 1.
    #[inline(always)]
    fn window_fraction(g: &ContactGeom, dt: f64) -> f64 {
        let (delta, delta_dot) = (g.delta, g.delta_dot);
        let speed = delta_dot.abs();
        let half = 0.5 * dt;
        if delta >= speed * half {
            return 1.0;
        }
        ((delta / speed + half) / dt).clamp(0.0, 1.0)
    }
}

/// The force at the step, as [`AtStep`], with the coefficients matched to velocity Verlet's
/// discrete map ([`discrete_exact`]) instead of the physical ones.
#[derive(Debug, Clone, Copy)]
pub struct Matched<C: Clipping>(C);

impl<C: Clipping> NormalLaw for Matched<C> {
    type Params = LinearNormal;
    fn params(pair: &PairParams, dt: f64) -> LinearNormal {
        LinearNormal::matched(pair, dt)
    }
    fn step(p: &LinearNormal) -> NormalStep {
        p.step()
    }
    #[inline(always)]
    fn lookahead(dt: f64) -> f64 {
        AtStep::<C>::lookahead(dt)
    }
    #[inline(always)]
    fn force(p: &LinearNormal, g: &ContactGeom, dt: f64) -> f64 {
        AtStep::<C>::force(p, g, dt)
    }
}

/// Coefficients (k_d, gamma_d) for which velocity Verlet, with the dashpot fed the half-step
/// velocity as in LAMMPS, reproduces *exactly* at the steps the damped oscillation of the
/// physical (k_n, gamma_n) of effective mass m. The discrete map
///   v_{n+3/2} = v_{n+1/2} - dt (w_d^2 x_{n+1} + 2 beta_d v_{n+1/2})
/// has characteristic roots with product 1 - 2 b and sum 2 - 2 b - W, where b = beta_d dt and
/// W = w_d^2 dt^2. The exact solution has roots exp((-beta +- i w) dt), beta = gamma_n / (2 m),
/// w^2 = k_n / m - beta^2. Equating: b = (1 - exp(-2 beta dt)) / 2 and
/// W = 2 - 2 b - 2 exp(-beta dt) cos(w dt) (cosh for an overdamped pair), then
/// k_d = m W / dt^2, gamma_d = 2 m b / dt.
pub fn discrete_exact(kn: f64, gamma_n: f64, m_eff: f64, dt: f64) -> (f64, f64) {
    let beta = gamma_n / (2.0 * m_eff);
    let w2 = kn / m_eff - beta * beta;
    let oscillation = if w2 >= 0.0 {
        (w2.sqrt() * dt).cos()
    } else {
        ((-w2).sqrt() * dt).cosh()
    };
    let decay = (-beta * dt).exp();
    let b = 0.5 * (1.0 - decay * decay);
    let big_w = 2.0 - 2.0 * b - 2.0 * decay * oscillation;
    (m_eff * big_w / (dt * dt), 2.0 * m_eff * b / dt)
}
