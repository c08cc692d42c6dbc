//! The native DEM engine: state, neighbours, walls, forces, integrator, step loop.
//!
//! [`run`] picks the engine's specialisation once from the scene (normal-force setting,
//! friction or none, circular or periodic) and drives the run's phases: settle, transient,
//! sample (recorded at the camera rate).

pub mod boundary;
pub mod engine;
pub mod forces;
pub mod free_flight;
pub mod integrator;
pub mod neighbours;
pub mod rigid;
pub mod state;
pub mod tether;
pub mod walls;

pub use engine::{Engine, SimError};

use crate::contact::normal::{AtStep, Attractive, Clipped, Matched, NormalLaw, OnsetResolved};
use crate::contact::tangential::{
    CoulombHistory, ElasticPart, Frictionless, Sliding, TangentialLaw, TotalForce, ViscousCoulomb,
};
use crate::contact::PairKind;
use crate::scene::{
    placement, CoulombTest, Integrator, NormalForceSetting, Scene, TangentialLawKind,
};
use crate::trajectory::{FrameSink, TrajectoryHeader};
use crate::valid::ValidScene;
use boundary::{Boundary, Circular, Periodic};

/// Facts about a finished native run.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct NativeRun {
    /// Ensemble member (seed stream) of this run.
    pub run: u64,
    /// Steps taken in all phases.
    pub steps: u64,
    /// Particles in the scene.
    pub particles: usize,
    /// Particles integrated (the frozen layer is not).
    pub mobile: usize,
    /// Wall-clock time of the whole run (s).
    pub wall_seconds: f64,
    /// Neighbour-list builds.
    pub list_builds: u64,
    /// Largest overlap seen, as a fraction of the smaller radius.
    pub max_overlap_ratio: f64,
    /// Sphere pairs evaluated (listed pairs summed over steps).
    pub pairs_evaluated: u64,
    /// Sphere-pair contacts (pairs in touch, summed over steps).
    pub pair_contacts: u64,
    /// Which specialisation ran, e.g. "clipped/coulomb/circular".
    pub specialisation: String,
    /// What closed-form free flight did (None: every sphere stepped).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub free_flight: Option<FreeFlightCounts>,
}

/// The work of closed-form free flight over a run ([`free_flight`]).
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub struct FreeFlightCounts {
    /// Mobile sphere-steps of the run (mobile spheres times steps).
    pub sphere_steps: u64,
    /// Those stepped at dt; the rest were advanced in closed form.
    pub stepped: u64,
    /// Wake bounds computed (one per sphere put to sleep or rescheduled).
    pub wake_bounds: u64,
}

impl FreeFlightCounts {
    /// The fraction of sphere-steps stepped at dt.
    pub fn stepped_fraction(&self) -> f64 {
        self.stepped as f64 / self.sphere_steps.max(1) as f64
    }
}

/// The trajectory header every code's frames of this scene share.
pub fn trajectory_header(scene: &Scene) -> TrajectoryHeader {
    TrajectoryHeader::of(scene)
}

/// True when some pair of the scene has friction (otherwise no tangential work is done).
pub fn has_friction(scene: &Scene) -> bool {
    PairKind::ALL
        .iter()
        .any(|&k| scene.contact.pair(k).friction > 0.0)
}

/// Something to do with an engine specialised for a scene: [`dispatch`] picks the normal law,
/// the tangential law and the boundary once and calls `visit` with them as type parameters.
pub trait EngineVisitor {
    /// What the visit returns.
    type Output;
    /// Called with the scene's specialisation; `name` says which it is, e.g.
    /// "clipped/velocity_verlet/coulomb/circular", and `domain` gives the grid's (lo, extent).
    fn visit<N: NormalLaw, T: TangentialLaw, B: Boundary>(
        self,
        boundary: B,
        domain: Domain,
        name: String,
    ) -> Self::Output;
}

pub use crate::valid::Domain;

/// The native scheme `scene` runs, as a run's record names it (the second field of
/// `clipped/velocity_verlet+closed_form/coulomb_elastic_part/circular`): the integrator, then
/// `+` and the free-flight mode unless every sphere is stepped. Plain velocity Verlet keeps the
/// bare name stored references made before closed-form free flight record.
pub fn scheme_name(scene: &Scene) -> String {
    match scene.free_flight() {
        crate::scene::FreeFlight::Stepped => scene.time.integrator.name().to_string(),
        other => format!("{}+{}", scene.time.integrator.name(), other.name()),
    }
}

/// Calls `visitor` with the engine types the scene requires.
pub fn dispatch<V: EngineVisitor>(scene: &Scene, visitor: V) -> V::Output {
    use NormalForceSetting::{Attractive as A, Clipped as C};
    let scheme = scheme_name(scene);
    let name = |setting: &str| format!("{setting}/{scheme}");
    match (scene.contact.normal_force, scene.time.integrator) {
        (C, Integrator::VelocityVerlet) => {
            with_tangential::<AtStep<Clipped>, V>(scene, visitor, name("clipped"))
        }
        (C, Integrator::OnsetResolved) => {
            with_tangential::<OnsetResolved<Clipped>, V>(scene, visitor, name("clipped"))
        }
        (A, Integrator::VelocityVerlet) => {
            with_tangential::<AtStep<Attractive>, V>(scene, visitor, name("attractive"))
        }
        (A, Integrator::OnsetResolved) => {
            with_tangential::<OnsetResolved<Attractive>, V>(scene, visitor, name("attractive"))
        }
        (C, Integrator::VelocityVerletMatched) => {
            with_tangential::<Matched<Clipped>, V>(scene, visitor, name("clipped"))
        }
        (A, Integrator::VelocityVerletMatched) => {
            with_tangential::<Matched<Attractive>, V>(scene, visitor, name("attractive"))
        }
    }
}

fn with_tangential<N: NormalLaw, V: EngineVisitor>(
    scene: &Scene,
    visitor: V,
    name: String,
) -> V::Output {
    if has_friction(scene) {
        match (scene.contact.tangential_law, scene.contact.coulomb_test) {
            (TangentialLawKind::SpringHistory, CoulombTest::ElasticPart) => {
                with_boundary::<N, CoulombHistory<ElasticPart>, V>(
                    scene,
                    visitor,
                    format!("{name}/coulomb_elastic_part"),
                )
            }
            (TangentialLawKind::SpringHistory, CoulombTest::TotalForce) => {
                with_boundary::<N, CoulombHistory<TotalForce>, V>(
                    scene,
                    visitor,
                    format!("{name}/coulomb_total_force"),
                )
            }
            (TangentialLawKind::ViscousCoulomb, _) => with_boundary::<N, ViscousCoulomb, V>(
                scene,
                visitor,
                format!("{name}/viscous_coulomb"),
            ),
            (TangentialLawKind::Sliding, _) => {
                with_boundary::<N, Sliding, V>(scene, visitor, format!("{name}/sliding"))
            }
        }
    } else {
        with_boundary::<N, Frictionless, V>(scene, visitor, format!("{name}/frictionless"))
    }
}

fn with_boundary<N: NormalLaw, T: TangentialLaw, V: EngineVisitor>(
    scene: &Scene,
    visitor: V,
    name: String,
) -> V::Output {
    use crate::scene::Geometry::{Circular as C, Periodic as P};
    let domain = Domain::of(&scene.geometry);
    match scene.geometry {
        C { radius, side_faces } => {
            let faces = side_faces.unwrap_or(0);
            let cell = Circular { radius, faces };
            visitor.visit::<N, T, Circular>(cell, domain, format!("{name}/circular"))
        }
        P { lx, ly } => {
            visitor.visit::<N, T, Periodic>(Periodic { lx, ly }, domain, format!("{name}/periodic"))
        }
    }
}

/// Runs ensemble member `run` of a validated scene natively, feeding the sample phase's camera
/// frames to `sink` and the number of steps done so far to `progress`.
pub fn run(
    scene: &ValidScene,
    run: u64,
    sink: &mut dyn FrameSink,
    progress: &mut dyn FnMut(u64),
) -> Result<NativeRun, SimError> {
    dispatch(
        scene,
        FullRun {
            scene,
            run,
            sink,
            progress,
        },
    )
}

struct FullRun<'a> {
    scene: &'a ValidScene,
    run: u64,
    sink: &'a mut dyn FrameSink,
    progress: &'a mut dyn FnMut(u64),
}

impl EngineVisitor for FullRun<'_> {
    type Output = Result<NativeRun, SimError>;
    fn visit<N: NormalLaw, T: TangentialLaw, B: Boundary>(
        self,
        boundary: B,
        domain: Domain,
        name: String,
    ) -> Self::Output {
        let placement = placement::place(self.scene, self.run);
        let engine =
            Engine::<N, T, B>::new(self.scene, &placement, boundary, domain.lo, domain.extent);
        drive(
            engine,
            self.scene,
            self.run,
            self.sink,
            self.progress,
            &name,
        )
    }
}

fn drive<N: NormalLaw, T: TangentialLaw, B: Boundary>(
    mut engine: Engine<N, T, B>,
    scene: &Scene,
    run: u64,
    sink: &mut dyn FrameSink,
    progress: &mut dyn FnMut(u64),
    name: &str,
) -> Result<NativeRun, SimError> {
    let start = std::time::Instant::now();
    let stride = scene.frame_stride();
    let unrecorded = scene.steps_for(scene.time.settle) + scene.steps_for(scene.time.transient);
    engine.advance_by(unrecorded, stride, progress)?;
    let intervals = scene.steps_for(scene.time.sample) / stride;
    engine.record(intervals, stride, &trajectory_header(scene), sink, progress)?;
    Ok(NativeRun {
        run,
        steps: engine.step,
        particles: engine.particles.len(),
        mobile: engine.particles.mobile().len(),
        wall_seconds: start.elapsed().as_secs_f64(),
        list_builds: engine.list_builds(),
        max_overlap_ratio: engine.max_overlap_ratio(),
        pairs_evaluated: engine.pair_counts().0,
        pair_contacts: engine.pair_counts().1,
        specialisation: name.to_string(),
        free_flight: engine
            .free_flight_counts()
            .map(|(sphere_steps, stepped, wake_bounds)| FreeFlightCounts {
                sphere_steps,
                stepped,
                wake_bounds,
            }),
    })
}

/// Total steps of a native run of the scene (settle + transient + sample).
pub fn total_steps(scene: &Scene) -> u64 {
    scene.steps_for(scene.time.settle)
        + scene.steps_for(scene.time.transient)
        + scene.steps_for(scene.time.sample)
}
