//! Contact-level errors of a scheme at one dt: the restitution of every pair the scene uses,
//! measured from binary impacts at a few onset phases, and the energy balance of a frictionless
//! elastic impact.
//!
//! The onset phase (where within a step the contact begins) is varied through the approach
//! speed: a linear spring-dashpot's restitution does not depend on the impact speed, so a
//! spread of speeds changes only when, between two steps, the bodies first touch.

use crate::contact::PairKind;
use crate::impact::setup::ImpactSetup;
use crate::scene::{Geometry, Scene};
use crate::valid::ValidScene;
use serde::Serialize;

/// Nominal normal approach speed of the impacts (m/s), about the plate's peak speed at
/// Gamma = 2 and 70 Hz (0.06 m/s) rounded up.
pub const IMPACT_SPEED: f64 = 0.1;

/// Relative spread of approach speeds over the onset phases (the k-th of K impacts runs at
/// IMPACT_SPEED (1 + SPEED_SPREAD k / K)).
pub const SPEED_SPREAD: f64 = 0.1;

/// The restitution error of one pair over the onset phases.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct PairError {
    /// Pair (scene field name, e.g. "lower_tracer").
    pub pair: &'static str,
    /// Set restitution.
    pub target: f64,
    /// Largest |e_measured - e_set| / e_set over the phases.
    pub worst: f64,
    /// Root mean square of (e_measured - e_set) / e_set over the phases.
    pub rms: f64,
}

/// Restitution errors of every pair, and their summary over pairs and phases.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct ImpactErrors {
    /// One entry per pair the scene uses.
    pub pairs: Vec<PairError>,
    /// Largest relative error over pairs and phases.
    pub worst: f64,
    /// The pair with the largest error.
    pub worst_pair: &'static str,
    /// Root mean square relative error over pairs and phases.
    pub rms: f64,
}

/// The pairs that can meet in `scene`: no side wall in a periodic box, no floor when it is
/// off, and no lower-lower, lower-plate or lower-wall contact when the lower layer is frozen.
pub fn pairs_in(scene: &Scene) -> Vec<PairKind> {
    let periodic = matches!(scene.geometry, Geometry::Periodic { .. });
    let frozen = scene.lower_layer.frozen;
    PairKind::ALL
        .into_iter()
        .filter(|&k| match k {
            PairKind::LowerLower | PairKind::LowerPlate => !frozen,
            PairKind::LowerWall => !frozen && !periodic,
            PairKind::TracerWall => !periodic,
            PairKind::TracerFloor => scene.virtual_floor.enabled,
            PairKind::LowerTracer | PairKind::TracerPlate => true,
        })
        .collect()
}

/// The impact setups of `scene` at its dt: `phases` head-on impacts per pair, pair by pair.
pub fn setups(scene: &ValidScene, phases: usize) -> Vec<ImpactSetup> {
    let phases = phases.max(1);
    pairs_in(scene)
        .into_iter()
        .flat_map(|kind| {
            (0..phases).map(move |k| {
                let speed = IMPACT_SPEED * (1.0 + SPEED_SPREAD * k as f64 / phases as f64);
                scene.impact_setup(kind, speed, 0.0)
            })
        })
        .collect()
}

/// Summarises measured restitutions, one per setup of `setups` (same order).
pub fn restitution_errors(setups: &[ImpactSetup], restitutions: &[f64]) -> ImpactErrors {
    assert_eq!(
        setups.len(),
        restitutions.len(),
        "one restitution per setup"
    );
    let mut pairs: Vec<PairError> = Vec::new();
    let mut start = 0;
    while start < setups.len() {
        let kind = setups[start].kind;
        let end = start
            + setups[start..]
                .iter()
                .take_while(|s| s.kind == kind)
                .count();
        let target = setups[start].params.restitution;
        let rel: Vec<f64> = restitutions[start..end]
            .iter()
            .map(|e| (e - target) / target)
            .collect();
        pairs.push(PairError {
            pair: kind.field(),
            target,
            worst: rel.iter().fold(0.0, |m, r| m.max(worst_of(*r))),
            rms: rms(&rel),
        });
        start = end;
    }
    summarise(pairs, setups, restitutions)
}

/// |r|, with NaN (an impact that never separated) counted as infinitely wrong.
fn worst_of(r: f64) -> f64 {
    if r.is_nan() {
        f64::INFINITY
    } else {
        r.abs()
    }
}

fn rms(values: &[f64]) -> f64 {
    (values.iter().map(|r| r * r).sum::<f64>() / values.len().max(1) as f64).sqrt()
}

fn summarise(pairs: Vec<PairError>, setups: &[ImpactSetup], restitutions: &[f64]) -> ImpactErrors {
    let worst_entry = pairs
        .iter()
        .max_by(|a, b| a.worst.total_cmp(&b.worst))
        .expect("at least one pair");
    let rel: Vec<f64> = setups
        .iter()
        .zip(restitutions)
        .map(|(s, e)| (e - s.params.restitution) / s.params.restitution)
        .collect();
    ImpactErrors {
        worst: worst_entry.worst,
        worst_pair: worst_entry.pair,
        rms: rms(&rel),
        pairs,
    }
}

/// The scene made elastic and frictionless (every restitution 1, every mu 0), for the energy
/// balance test, validated.
pub fn elastic_frictionless(scene: &Scene) -> Result<ValidScene, crate::scene::SceneError> {
    let mut elastic = scene.clone();
    for kind in PairKind::ALL {
        let pair = elastic.contact.pair_mut(kind);
        pair.restitution = 1.0;
        pair.friction = 0.0;
    }
    elastic.validated()
}

/// Worst relative change of the kinetic energy of the relative motion, |1 - e^2|, over
/// elastic impacts with measured restitutions `restitutions` (NaN counts as infinite).
pub fn energy_error(restitutions: &[f64]) -> f64 {
    restitutions
        .iter()
        .fold(0.0, |m, e| m.max(worst_of(1.0 - e * e)))
}

/// The native engine's restitutions for `setups` on `scene` (its scheme and setting).
pub fn native_restitutions(
    scene: &ValidScene,
    setups: &[ImpactSetup],
) -> Result<Vec<f64>, crate::dem::SimError> {
    setups
        .iter()
        .map(|s| crate::impact::native::run_impact(scene, s).map(|o| o.restitution))
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn errors_are_relative_to_the_set_restitution_and_grouped_by_pair() {
        let scene = ValidScene::load("s46").unwrap();
        let setups = setups(&scene, 2);
        let measured: Vec<f64> = setups
            .iter()
            .enumerate()
            .map(|(i, s)| s.params.restitution * if i == 3 { 1.1 } else { 0.99 })
            .collect();
        let errors = restitution_errors(&setups, &measured);
        assert_eq!(errors.pairs.len(), pairs_in(&scene).len());
        assert_eq!(errors.worst_pair, setups[3].kind.field());
        assert!((errors.worst - 0.1).abs() < 1e-12, "{}", errors.worst);
        assert!((errors.pairs[0].worst - 0.01).abs() < 1e-12);
    }

    #[test]
    fn a_frozen_periodic_scene_has_only_tracer_pairs() {
        let scene = crate::scene::presets::load("fz").unwrap();
        let pairs = pairs_in(&scene);
        assert!(pairs.contains(&PairKind::LowerTracer));
        assert!(!pairs.contains(&PairKind::LowerLower));
        assert!(!pairs.contains(&PairKind::TracerWall));
    }
}
