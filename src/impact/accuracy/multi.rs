//! The multi-contact cases of the accuracy table, without gravity (so "resting" is touching at
//! zero overlap and zero speed), approached across a gap of [`GAP`] lower radii:
//!
//! * **stack hit from above**: a lower sphere on the plate, a second resting on it, a third
//!   falling on the pair along the vertical;
//! * **three-sphere chain**: a lower sphere hits the first of two touching lower spheres, all
//!   on one line, clear of the plate;
//! * **plate + neighbour hit**: a lower sphere on the plate touching a neighbour on the plate,
//!   hit by the tracer at 45 degrees from the vertical, towards the neighbour, so that it is
//!   pressed into the plate and the neighbour at once.
//!
//! The reference of each is the same scheme at n = [`super::REFERENCE_N`].

use super::{scheme_scene, AccuracyError, Measurement, PHASES, REFERENCE_N};
use crate::impact::native::multi::V3;
use crate::impact::native::multi::{run_multi_impact, MultiBody, MultiImpact, MultiOutcome};
use crate::impact::restitution::{elastic_frictionless, IMPACT_SPEED, SPEED_SPREAD};
use crate::scene::{Integrator, Scene};
use crate::valid::ValidScene;
use nalgebra::Vector3;

/// Gap between the striker and its target at the start, in lower radii.
pub const GAP: f64 = 0.02;

/// Collision times after the approach within which a case must have separated.
const MAX_COLLISIONS: f64 = 200.0;

/// The multi-contact cases.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Case {
    /// Lower sphere on the plate, a second on it, a third falling on them.
    Stack,
    /// Three lower spheres on a line, the last two touching.
    Chain,
    /// Lower sphere on the plate touching a neighbour, hit by the tracer at 45 degrees.
    Neighbour,
}

impl Case {
    /// Every case, in table order.
    pub const ALL: [Case; 3] = [Case::Stack, Case::Chain, Case::Neighbour];

    /// The case's name in the table.
    pub fn name(self) -> &'static str {
        match self {
            Case::Stack => "stack hit from above",
            Case::Chain => "three-sphere chain",
            Case::Neighbour => "plate + neighbour hit",
        }
    }

    /// The bodies of the case in `scene` for a striker speed `speed` (m/s).
    pub fn impact(self, scene: &ValidScene, speed: f64) -> MultiImpact {
        let r = scene.species.lower.radius();
        let rt = scene.species.tracer.radius();
        let gap = GAP * r;
        let lower = |position: V3, velocity: V3| MultiBody {
            tracer: false,
            position,
            velocity,
        };
        let bodies = match self {
            Case::Stack => vec![
                lower([0.0, 0.0, r], [0.0; 3]),
                lower([0.0, 0.0, 3.0 * r], [0.0; 3]),
                lower([0.0, 0.0, 5.0 * r + gap], [0.0, 0.0, -speed]),
            ],
            Case::Chain => {
                let z = 10.0 * r;
                vec![
                    lower([-2.0 * r - gap, 0.0, z], [speed, 0.0, 0.0]),
                    lower([0.0, 0.0, z], [0.0; 3]),
                    lower([2.0 * r, 0.0, z], [0.0; 3]),
                ]
            }
            Case::Neighbour => {
                let d = std::f64::consts::FRAC_1_SQRT_2;
                let back = r + rt + gap;
                vec![
                    lower([0.0, 0.0, r], [0.0; 3]),
                    lower([2.0 * r, 0.0, r], [0.0; 3]),
                    MultiBody {
                        tracer: true,
                        position: [-d * back, 0.0, r + d * back],
                        velocity: [d * speed, 0.0, -d * speed],
                    },
                ]
            }
        };
        let tc = scene.contact.collision_time;
        MultiImpact {
            bodies,
            dt: scene.dt(),
            max_time: gap / speed + MAX_COLLISIONS * tc,
            cell_radius: 40.0 * (r + rt),
        }
    }
}

/// The striker speed of onset phase `k` (m/s), as the head-on impacts spread theirs.
fn speed(k: usize) -> f64 {
    IMPACT_SPEED * (1.0 + SPEED_SPREAD * k as f64 / PHASES as f64)
}

/// The reference outcomes of one case: one per onset phase.
#[derive(Debug, Clone)]
pub struct Reference {
    /// Which case.
    pub case: Case,
    /// Outcome at each phase, at n = [`REFERENCE_N`].
    pub outcomes: Vec<MultiOutcome>,
}

/// The reference outcomes of every case for `integrator`.
pub fn references(scene: &Scene, integrator: Integrator) -> Result<Vec<Reference>, AccuracyError> {
    let fine = scheme_scene(scene, integrator, REFERENCE_N)?;
    Case::ALL
        .into_iter()
        .map(|case| {
            let outcomes = (0..PHASES)
                .map(|k| run_multi_impact(&fine, &case.impact(&fine, speed(k))))
                .collect::<Result<Vec<_>, _>>()
                .map_err(|e| AccuracyError::Reference {
                    case: case.name().to_string(),
                    message: e.to_string(),
                })?;
            Ok(Reference { case, outcomes })
        })
        .collect()
}

/// The multi-contact errors of `scene` (one scheme and n) against `references`.
pub fn measure(scene: &ValidScene, references: &[Reference]) -> Vec<Measurement> {
    let elastic = elastic_frictionless(scene).map_err(|e| e.to_string());
    let mut out = Vec::new();
    for reference in references {
        let case = reference.case;
        let velocities = worst_over_phases(|k| {
            let impact = case.impact(scene, speed(k));
            let o = run_multi_impact(scene, &impact).map_err(|e| e.to_string())?;
            Ok(velocity_error(scene, &impact, &o, &reference.outcomes[k]))
        });
        let energy = elastic.as_ref().map_err(Clone::clone).and_then(|elastic| {
            worst_over_phases(|k| {
                let o = run_multi_impact(elastic, &case.impact(elastic, speed(k)))
                    .map_err(|e| e.to_string())?;
                Ok((o.kinetic_after / o.kinetic_before - 1.0).abs())
            })
        });
        out.push(Measurement {
            case: case.name().to_string(),
            observable: "velocities",
            error: velocities,
            reference: "n = 2000",
        });
        out.push(Measurement {
            case: case.name().to_string(),
            observable: "energy (elastic)",
            error: energy,
            reference: "conservation",
        });
    }
    out
}

/// The largest of `error(k)` over the phases; a NaN counts as infinite.
fn worst_over_phases(error: impl Fn(usize) -> Result<f64, String>) -> Result<f64, String> {
    (0..PHASES).try_fold(0.0f64, |worst, k| {
        let e = error(k)?;
        Ok(worst.max(if e.is_nan() { f64::INFINITY } else { e }))
    })
}

/// The largest change of a body's velocity, or of its spin times its radius, between `o` and
/// `reference`, over the striker's speed.
fn velocity_error(
    scene: &ValidScene,
    impact: &MultiImpact,
    o: &MultiOutcome,
    reference: &MultiOutcome,
) -> f64 {
    let v0 = impact
        .bodies
        .iter()
        .map(|b| Vector3::from(b.velocity).norm())
        .fold(0.0, f64::max);
    impact
        .bodies
        .iter()
        .enumerate()
        .map(|(i, b)| {
            let radius = if b.tracer {
                scene.species.tracer.radius()
            } else {
                scene.species.lower.radius()
            };
            let dv =
                (Vector3::from(o.velocities[i]) - Vector3::from(reference.velocities[i])).norm();
            let dw =
                (Vector3::from(o.spins[i]) - Vector3::from(reference.spins[i])).norm() * radius;
            dv.max(dw) / v0
        })
        .fold(0.0, f64::max)
}

/// Every (case, observable, reference) of the multi-contact cases, in table order.
pub fn case_names() -> Vec<(String, &'static str, &'static str)> {
    Case::ALL
        .iter()
        .flat_map(|c| {
            [
                (c.name().to_string(), "velocities", "n = 2000"),
                (c.name().to_string(), "energy (elastic)", "conservation"),
            ]
        })
        .collect()
}
