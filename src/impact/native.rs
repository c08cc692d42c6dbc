//! The native engine on a single binary impact ([`crate::impact::setup`]): the same
//! `Engine` as a full run (same specialisation and scheme), with gravity and shaking off, two
//! bodies set on a collision course.

use super::setup::{ImpactOutcome, ImpactSetup};
use crate::contact::normal::NormalLaw;
use crate::contact::tangential::TangentialLaw;
use crate::contact::PairKind;
use crate::dem::boundary::Boundary;
use crate::dem::engine::{Engine, SimError};
use crate::dem::{dispatch, Domain, EngineVisitor};
use crate::scene::{placement::Placement, Geometry, NormalForceSetting, Scene};
use crate::valid::ValidScene;
use nalgebra::Vector3;

pub mod multi;

/// Runs one impact of `setup` in the native engine. `scene` supplies species and contact
/// parameters (the setup's kind selects the pair); its gravity and drive are switched off.
pub fn run_impact(scene: &ValidScene, setup: &ImpactSetup) -> Result<ImpactOutcome, SimError> {
    let (quiet, radius) = quiet_scene(scene, setup);
    // Masses and contact parameters are the scene's: so is the contact table.
    let quiet = ValidScene::with_table(quiet, scene.table().clone());
    dispatch(
        &quiet,
        Impact {
            scene: &quiet,
            setup,
            radius,
        },
    )
}

struct Impact<'a> {
    scene: &'a ValidScene,
    setup: &'a ImpactSetup,
    radius: f64,
}

impl EngineVisitor for Impact<'_> {
    type Output = Result<ImpactOutcome, SimError>;
    fn visit<N: NormalLaw, T: TangentialLaw, B: Boundary>(
        self,
        boundary: B,
        domain: Domain,
        _: String,
    ) -> Self::Output {
        impact::<N, T, B>(self.scene, self.setup, self.radius, boundary, domain)
    }
}

/// The bodies of an impact: sphere 1 index, sphere 2 index (None: a wall), the unit normal
/// from body 2 to sphere 1, and the placement.
struct Layout {
    one: usize,
    two: Option<usize>,
    normal: Vector3<f64>,
    placement: Placement,
}

/// Gap between the bodies at the start, as a fraction of sphere 1's radius.
const APPROACH_GAP: f64 = 0.02;

/// Places the two bodies a small gap apart along the normal of the pair's contact.
fn layout(scene: &Scene, setup: &ImpactSetup, radius: f64) -> Layout {
    let gap = APPROACH_GAP * setup.radius1;
    let z_mid = 0.5 * radius; // well clear of plate and floor for sphere pairs
    match setup.kind {
        PairKind::LowerLower | PairKind::LowerTracer => {
            let r2 = setup.radius2.expect("sphere pair");
            // Sphere 2 (lower) at the origin side, sphere 1 approaching from +x.
            let n_lower = if setup.kind == PairKind::LowerLower {
                2
            } else {
                1
            };
            let (one, two) = if n_lower == 2 { (0, 1) } else { (1, 0) };
            let mut positions = vec![[0.0; 3]; 2];
            positions[two] = [0.0, 0.0, z_mid];
            positions[one] = [r2 + setup.radius1 + gap, 0.0, z_mid];
            Layout {
                one,
                two: Some(two),
                normal: Vector3::x(),
                placement: Placement { positions, n_lower },
            }
        }
        PairKind::LowerPlate | PairKind::TracerPlate => Layout {
            one: 0,
            two: None,
            normal: Vector3::z(),
            placement: single(setup.kind, [0.0, 0.0, setup.radius1 + gap]),
        },
        PairKind::TracerFloor => Layout {
            one: 0,
            two: None,
            normal: Vector3::z(),
            placement: single(
                setup.kind,
                [0.0, 0.0, scene.floor_offset() + setup.radius1 + gap],
            ),
        },
        PairKind::LowerWall | PairKind::TracerWall => Layout {
            one: 0,
            two: None,
            normal: Vector3::new(-1.0, 0.0, 0.0),
            placement: single(
                setup.kind,
                [radius - setup.radius1 - gap, 0.0, 0.5 * radius],
            ),
        },
    }
}

fn single(kind: PairKind, position: [f64; 3]) -> Placement {
    let n_lower = usize::from(matches!(kind, PairKind::LowerPlate | PairKind::LowerWall));
    Placement {
        positions: vec![position],
        n_lower,
    }
}

/// The scene with gravity and shaking off, in a cell wide enough for the layout.
fn quiet_scene(scene: &Scene, setup: &ImpactSetup) -> (Scene, f64) {
    let radius = match (setup.kind, &scene.geometry) {
        (PairKind::LowerWall | PairKind::TracerWall, Geometry::Circular { radius, .. }) => *radius,
        _ => 20.0 * (setup.radius1 + setup.radius2.unwrap_or(0.0)),
    };
    let quiet = quiet_cell(scene, setup.dt, radius, setup.kind == PairKind::TracerFloor);
    (quiet, radius)
}

/// `scene` with gravity and shaking off, step `dt` (s), in a circular cell of radius
/// `radius` (m), the plate fixed at z = 0 and the virtual floor on only when `floor`.
fn quiet_cell(scene: &Scene, dt: f64, radius: f64, floor: bool) -> Scene {
    let mut quiet = scene.clone();
    quiet.gravity = 0.0;
    quiet.drive.gamma_rms = Some(0.0);
    quiet.drive.gamma = None;
    quiet.drive.gamma_kind = None;
    quiet.drive.frame = crate::scene::Frame::Lab;
    quiet.time.dt = Some(dt);
    quiet.time.steps_per_collision = None;
    quiet.geometry = Geometry::Circular {
        radius,
        side_faces: None,
    };
    quiet.virtual_floor.enabled = floor;
    quiet
}

fn impact<N: NormalLaw, T: TangentialLaw, B: Boundary>(
    quiet: &ValidScene,
    setup: &ImpactSetup,
    radius: f64,
    boundary: B,
    domain: Domain,
) -> Result<ImpactOutcome, SimError> {
    let lay = layout(quiet, setup, radius);
    let mut engine =
        Engine::<N, T, B>::new(quiet, &lay.placement, boundary, domain.lo, domain.extent);
    let n = lay.normal;
    let tangent = if n.z != 0.0 {
        Vector3::x()
    } else {
        Vector3::z()
    };
    let (vn, vt) = (setup.normal_speed, setup.tangential_speed);
    engine.particles.vel[lay.one] = n * -vn + tangent * vt;
    // Set sphere 1 back by its tangential drift over the approach, so that it touches sphere 2
    // along n (a flat wall does not care where it is touched).
    if lay.two.is_some() {
        let drift = APPROACH_GAP * setup.radius1 / vn * vt;
        engine.particles.pos[lay.one] += tangent * -drift;
    }
    let r2 = setup.radius2.unwrap_or(0.0);
    // Contact-point velocity of sphere 1 relative to body 2: v1 - v2 - (r1 w1 + r2 w2) x n.
    let contact_velocity = |e: &Engine<N, T, B>| -> Vector3<f64> {
        let p = &e.particles;
        let (mut v, mut spin) = (p.vel[lay.one], p.omega[lay.one] * setup.radius1);
        if let Some(two) = lay.two {
            v -= p.vel[two];
            spin += p.omega[two] * r2;
        }
        v - spin.cross(&n)
    };
    let gap_of = |e: &Engine<N, T, B>| -> f64 {
        let x1 = e.particles.pos[lay.one];
        match lay.two {
            Some(two) => (x1 - e.particles.pos[two]).norm() - setup.radius1 - r2,
            None => wall_distance(setup.kind, x1, quiet, radius) - setup.radius1,
        }
    };
    let before = contact_velocity(&engine);
    let (mut start, mut end, mut max_overlap) = (None, None, 0.0f64);
    let (mut prev_gap, mut prev_force) = (gap_of(&engine), 0.0f64);
    let approach = prev_gap / setup.normal_speed;
    let limit = ((approach + 20.0 * quiet.contact.collision_time) / setup.dt).ceil() as u64;
    let clipped = setup.setting == NormalForceSetting::Clipped;
    for _ in 0..limit {
        engine.advance()?;
        let gap = gap_of(&engine);
        // The physical (unclipped) normal force k_n delta + gamma_n d(delta)/dt, whose zero
        // ends a clipped contact.
        let force =
            -setup.params.kn * gap - setup.params.gamma_n * contact_velocity(&engine).dot(&n);
        let t = engine.time();
        if start.is_none() && gap < 0.0 {
            start = Some(t - setup.dt * gap / (gap - prev_gap));
        }
        if start.is_some() {
            max_overlap = max_overlap.max(-gap);
            if end.is_none() && clipped && prev_gap < 0.0 && prev_force > 0.0 && force <= 0.0 {
                end = Some(t - setup.dt * force / (force - prev_force));
            }
            if end.is_none() && !clipped && prev_gap < 0.0 && gap >= 0.0 {
                end = Some(t - setup.dt * gap / (gap - prev_gap));
            }
            // Apart, and no force left for the next step's opening half kick (the
            // onset-resolved law still pushes within the kick window after separation).
            if end.is_some() && gap > 0.0 && force_free(&engine.particles, lay.one) {
                break;
            }
        }
        prev_gap = gap;
        prev_force = force;
    }
    let after = contact_velocity(&engine);
    let tangential_before = before.dot(&tangent);
    Ok(ImpactOutcome {
        restitution: after.dot(&n) / before.dot(&n).abs(),
        contact_time: match (start, end) {
            (Some(s), Some(e)) => e - s,
            _ => f64::NAN,
        },
        max_overlap,
        tangential_ratio: if tangential_before != 0.0 {
            after.dot(&tangent) / tangential_before
        } else {
            0.0
        },
        spin: engine.particles.omega[lay.one].dot(&n.cross(&tangent)),
    })
}

/// True when particle `i` feels no contact force or torque at the current step, so its
/// velocities are final: the opening half kick of the next step would change nothing.
pub(crate) fn force_free(p: &crate::dem::state::Particles, i: usize) -> bool {
    p.force[i] == Vector3::zeros() && p.torque[i] == Vector3::zeros()
}

fn wall_distance(kind: PairKind, x: Vector3<f64>, scene: &Scene, radius: f64) -> f64 {
    match kind {
        PairKind::LowerWall | PairKind::TracerWall => radius - (x.x * x.x + x.y * x.y).sqrt(),
        PairKind::TracerFloor => x.z - scene.floor_offset(),
        _ => x.z,
    }
}
