//! The native engine on a multi-contact impact: several spheres, some at rest touching each
//! other or the plate, one or more moving, without gravity or shaking, run until every body
//! is free of force and no two bodies (or a body and the plate) will meet again. The same
//! `Engine` as a full run (same specialisation and scheme), so a body in several contacts at
//! once sees exactly what it sees in the layer.
//!
//! The outcome is read once the last contact's force is zero at a step, so the last half kick
//! has been applied (the onset-resolved law keeps pushing within the kick window after the
//! surfaces part).

use super::{force_free, quiet_cell};
use crate::contact::normal::NormalLaw;
use crate::contact::tangential::TangentialLaw;
use crate::dem::boundary::Boundary;
use crate::dem::engine::{Engine, SimError};
use crate::dem::state::Particles;
use crate::dem::{dispatch, Domain, EngineVisitor};
use crate::scene::placement::Placement;
use crate::valid::ValidScene;
use nalgebra::Vector3;

/// A vector of the public API (components x, y, z; the unit is the field's).
pub type V3 = [f64; 3];

/// One body of a multi-contact impact (SI units).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct MultiBody {
    /// True for a tracer sphere, false for a lower-layer sphere (the scene's species).
    pub tracer: bool,
    /// Centre at the start (m); the plate's surface is z = 0.
    pub position: V3,
    /// Velocity at the start (m/s).
    pub velocity: V3,
}

/// A multi-contact impact: the bodies and the step.
#[derive(Debug, Clone, PartialEq)]
pub struct MultiImpact {
    /// The bodies, in any order (the outcome keeps it).
    pub bodies: Vec<MultiBody>,
    /// Time step (s).
    pub dt: f64,
    /// Simulated time (s) after which a run that has not separated is an error.
    pub max_time: f64,
    /// Radius of the (circular) cell (m): wide enough that no body reaches its side wall.
    pub cell_radius: f64,
}

/// What a multi-contact impact produced, body by body in the order of
/// [`MultiImpact::bodies`].
#[derive(Debug, Clone, PartialEq)]
pub struct MultiOutcome {
    /// Velocities after the last separation (m/s).
    pub velocities: Vec<V3>,
    /// Angular velocities after the last separation (rad/s).
    pub spins: Vec<V3>,
    /// Kinetic energy (translation and rotation) at the start (J).
    pub kinetic_before: f64,
    /// Kinetic energy after the last separation (J).
    pub kinetic_after: f64,
    /// Steps taken.
    pub steps: u64,
}

/// Why a multi-contact impact has no outcome.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum MultiImpactError {
    /// The engine stopped (blow-up or overlap beyond the bound).
    #[error(transparent)]
    Sim(#[from] SimError),
    /// The bodies were still in contact (or about to meet) at `max_time`.
    #[error(
        "multi-contact impact not separated after {time:.3e} s ({steps} steps): raise \
         max_time or check the bodies' velocities"
    )]
    NotSeparated {
        /// Simulated time reached (s).
        time: f64,
        /// Steps taken.
        steps: u64,
    },
}

/// Runs `impact` in the native engine with `scene`'s species, contact table and scheme
/// (gravity and shaking off, plate fixed at z = 0, virtual floor off).
pub fn run_multi_impact(
    scene: &ValidScene,
    impact: &MultiImpact,
) -> Result<MultiOutcome, MultiImpactError> {
    let quiet = quiet_cell(scene, impact.dt, impact.cell_radius, false);
    let quiet = ValidScene::with_table(quiet, scene.table().clone());
    dispatch(
        &quiet,
        Multi {
            scene: &quiet,
            impact,
        },
    )
}

struct Multi<'a> {
    scene: &'a ValidScene,
    impact: &'a MultiImpact,
}

impl EngineVisitor for Multi<'_> {
    type Output = Result<MultiOutcome, MultiImpactError>;
    fn visit<N: NormalLaw, T: TangentialLaw, B: Boundary>(
        self,
        boundary: B,
        domain: Domain,
        _: String,
    ) -> Self::Output {
        run::<N, T, B>(self.scene, self.impact, boundary, domain)
    }
}

/// The engine's order of the bodies (lower spheres first, then tracers): `order[k]` is the
/// index in `bodies` of engine particle k.
fn engine_order(bodies: &[MultiBody]) -> Vec<usize> {
    let lower = (0..bodies.len()).filter(|&i| !bodies[i].tracer);
    let tracers = (0..bodies.len()).filter(|&i| bodies[i].tracer);
    lower.chain(tracers).collect()
}

fn run<N: NormalLaw, T: TangentialLaw, B: Boundary>(
    scene: &ValidScene,
    impact: &MultiImpact,
    boundary: B,
    domain: Domain,
) -> Result<MultiOutcome, MultiImpactError> {
    let order = engine_order(&impact.bodies);
    let placement = Placement {
        positions: order.iter().map(|&i| impact.bodies[i].position).collect(),
        n_lower: impact.bodies.iter().filter(|b| !b.tracer).count(),
    };
    let mut engine = Engine::<N, T, B>::new(scene, &placement, boundary, domain.lo, domain.extent);
    for (k, &i) in order.iter().enumerate() {
        engine.particles.vel[k] = Vector3::from(impact.bodies[i].velocity);
    }
    let kinetic_before = kinetic_energy(&engine.particles);
    let limit = (impact.max_time / impact.dt).ceil() as u64;
    let mut touched = false;
    loop {
        if engine.step >= limit {
            return Err(MultiImpactError::NotSeparated {
                time: engine.time(),
                steps: engine.step,
            });
        }
        engine.advance()?;
        let p = &engine.particles;
        let free = p.mobile().all(|i| force_free(p, i));
        touched |= !free;
        if touched && free && !any_will_meet(p) {
            break;
        }
    }
    let p = &engine.particles;
    let mut velocities = vec![[0.0; 3]; order.len()];
    let mut spins = vec![[0.0; 3]; order.len()];
    for (k, &i) in order.iter().enumerate() {
        velocities[i] = p.vel[k].into();
        spins[i] = p.omega[k].into();
    }
    Ok(MultiOutcome {
        velocities,
        spins,
        kinetic_before,
        kinetic_after: kinetic_energy(p),
        steps: engine.step,
    })
}

/// Kinetic energy of translation and rotation of the mobile particles (J).
fn kinetic_energy(p: &Particles) -> f64 {
    p.mobile()
        .map(|i| 0.5 * p.vel[i].norm_squared() / p.inv_mass[i] + p.rotational_energy(i))
        .sum()
}

/// Whether, moving on in straight lines, some body will reach the plate (z = 0) or another.
fn any_will_meet(p: &Particles) -> bool {
    let falling = p.mobile().any(|i| p.vel[i].z < 0.0);
    falling
        || p.mobile().any(|i| {
            (i + 1..p.len()).any(|j| {
                will_meet(
                    p.pos[i] - p.pos[j],
                    p.vel[i] - p.vel[j],
                    p.radius[i] + p.radius[j],
                )
            })
        })
}

/// Whether two spheres at relative position `r` (m) and velocity `v` (m/s) come closer than
/// `contact` (m, the sum of their radii) on straight paths: they approach (r . v < 0) and
/// their closest distance, |r - (r . v / |v|^2) v|, is below it.
fn will_meet(r: Vector3<f64>, v: Vector3<f64>, contact: f64) -> bool {
    let rv = r.dot(&v);
    if rv >= 0.0 {
        return false;
    }
    let t = -rv / v.norm_squared();
    (r + t * v).norm_squared() < contact * contact
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn spheres_moving_apart_or_passing_wide_do_not_meet() {
        let contact = 2.0;
        let v = |x, y, z| Vector3::new(x, y, z);
        assert!(!will_meet(v(3.0, 0.0, 0.0), v(1.0, 0.0, 0.0), contact));
        assert!(!will_meet(v(3.0, 0.0, 0.0), v(0.0, 0.0, 0.0), contact));
        assert!(!will_meet(v(3.0, 2.5, 0.0), v(-1.0, 0.0, 0.0), contact));
        assert!(will_meet(v(3.0, 1.5, 0.0), v(-1.0, 0.0, 0.0), contact));
    }

    #[test]
    fn the_engine_order_puts_lower_spheres_first_and_keeps_their_order() {
        let body = |tracer| MultiBody {
            tracer,
            position: [0.0; 3],
            velocity: [0.0; 3],
        };
        assert_eq!(
            engine_order(&[body(true), body(false), body(false)]),
            vec![1, 2, 0]
        );
    }
}
