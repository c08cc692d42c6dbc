//! Physics invariants of the native engine, as property tests over bounded strategies.

use bilayer::contact::normal::{AtStep, Clipped};
use bilayer::contact::tangential::{CoulombHistory, ElasticPart, Frictionless};
use bilayer::contact::PairKind;
use bilayer::dem::boundary::{Boundary, Periodic};
use bilayer::dem::Engine;
use bilayer::impact::native::run_impact;
use bilayer::scene::{
    placement::Placement, presets, CoulombTest, Geometry, Integrator, NormalForceSetting, Scene,
};
use nalgebra::Vector3;
use proptest::prelude::*;

/// The scene as the engine takes it, its fields not checked: these tests force scenes the
/// validation may refuse through the engine, to test the engine's own guards and laws.
fn forced(scene: &Scene) -> bilayer::valid::ValidScene {
    bilayer::valid::ValidScene::unchecked(scene.clone()).unwrap()
}

/// The ph preset with gravity and shaking off, every restitution `e` and friction `mu`.
fn quiet_box(e: f64, mu: f64) -> Scene {
    let mut scene = presets::load("ph").unwrap();
    scene.gravity = 0.0;
    scene.drive.gamma_rms = Some(0.0);
    scene.virtual_floor.enabled = false;
    for kind in PairKind::ALL {
        set_pair(&mut scene, kind, e, mu);
    }
    scene
}

fn set_pair(scene: &mut Scene, kind: PairKind, e: f64, mu: f64) {
    let pair = scene.contact.pair_mut(kind);
    pair.restitution = e;
    pair.friction = mu;
}

fn periodic_engine<T: bilayer::contact::tangential::TangentialLaw>(
    scene: &Scene,
    placement: &Placement,
) -> Engine<AtStep<Clipped>, T, Periodic> {
    let Geometry::Periodic { lx, ly } = scene.geometry else {
        panic!("periodic scene")
    };
    Engine::new(
        &forced(scene),
        placement,
        Periodic { lx, ly },
        [0.0, 0.0],
        [lx, ly],
    )
}

/// Kinetic (translation and rotation) plus elastic energy of the particles (J); gravity is off.
fn energy<T: bilayer::contact::tangential::TangentialLaw>(
    e: &Engine<AtStep<Clipped>, T, Periodic>,
    scene: &Scene,
) -> f64 {
    let p = &e.particles;
    let kn = bilayer::contact::ContactTable::from_scene(scene).unwrap();
    let mut total = 0.0;
    for i in p.mobile() {
        total += 0.5 * p.vel[i].norm_squared() / p.inv_mass[i]
            + 0.5 * p.omega[i].norm_squared() / p.inv_inertia[i];
        let plate_overlap = p.radius[i] - p.pos[i][2];
        if plate_overlap > 0.0 {
            total += 0.5 * kn.get(PairKind::LowerPlate).kn * plate_overlap * plate_overlap;
        }
    }
    let b = Periodic {
        lx: 0.0256,
        ly: 0.02217025033688163,
    };
    for i in 0..p.len() {
        for j in 0..i {
            let d = b.separation(p.pos[i] - p.pos[j]);
            let overlap = p.radius[i] + p.radius[j] - d.norm();
            if overlap > 0.0 {
                total += 0.5 * kn.get(PairKind::LowerLower).kn * overlap * overlap;
            }
        }
    }
    total
}

/// Four lower spheres in a row at height `z`, moving at random velocities.
fn four_spheres(z: f64, velocities: &[[f64; 3]; 4]) -> (Placement, [[f64; 3]; 4]) {
    let positions = (0..4)
        .map(|k| [0.003 + 0.0055 * k as f64, 0.011, z])
        .collect();
    (
        Placement {
            positions,
            n_lower: 4,
        },
        *velocities,
    )
}

fn velocity() -> impl Strategy<Value = [f64; 3]> {
    [-0.3f64..0.3, -0.3f64..0.3, -0.3f64..0.3]
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 24, .. ProptestConfig::default() })]

    /// e = 1 and mu = 0: energy (kinetic + elastic) is conserved over many collisions within
    /// 0.1 %, neither growing nor lost.
    #[test]
    fn elastic_frictionless_energy_is_conserved(v in [velocity(), velocity(), velocity(), velocity()]) {
        let scene = quiet_box(1.0, 0.0);
        let (placement, v) = four_spheres(0.004, &v);
        let mut engine = periodic_engine::<Frictionless>(&scene, &placement);
        for (i, vi) in v.iter().enumerate() {
            engine.particles.vel[i] = Vector3::from(*vi);
        }
        let e0 = energy(&engine, &scene);
        for _ in 0..20_000 {
            engine.advance().unwrap();
        }
        let e1 = energy(&engine, &scene);
        prop_assert!(
            (e1 / e0 - 1.0).abs() <= 1e-3,
            "energy changed from {e0:e} J to {e1:e} J"
        );
    }

    /// Periodic wrapping keeps every particle in [0, lx) x [0, ly).
    #[test]
    fn periodic_wrap_keeps_particles_in_the_box(v in [velocity(), velocity(), velocity(), velocity()]) {
        let scene = quiet_box(0.5, 0.3);
        let (placement, v) = four_spheres(0.004, &v);
        let mut engine = periodic_engine::<CoulombHistory<ElasticPart>>(&scene, &placement);
        for (i, vi) in v.iter().enumerate() {
            engine.particles.vel[i] = Vector3::new(vi[0] * 10.0, vi[1] * 10.0, vi[2]);
        }
        for _ in 0..5_000 {
            engine.advance().unwrap();
            for p in &engine.particles.pos {
                prop_assert!((0.0..0.0256).contains(&p[0]) && (0.0..0.02217025033688163).contains(&p[1]), "{p:?}");
            }
        }
    }

    /// A lower sphere and the tracer alone (no walls touched, no gravity; masses differ by a
    /// factor ~1.7): linear momentum sum m v is conserved, with friction and rotation, to
    /// rounding, and the collision did happen (the tracer was struck).
    #[test]
    fn pair_collision_conserves_momentum(e in 0.2f64..1.0, mu in 0.0f64..1.0, vt in 0.0f64..0.5) {
        let scene = quiet_box(e, mu);
        // Centres 4.21 mm apart, contact at 3.98 mm: the lower sphere closes the gap in ~1.2 ms.
        let positions = vec![[0.010, 0.011, 0.01], [0.0142, 0.0113, 0.01]];
        let mut engine = periodic_engine::<CoulombHistory<ElasticPart>>(&scene, &Placement { positions, n_lower: 1 });
        engine.particles.vel[0] = Vector3::new(0.2, vt, 0.0);
        let p = &engine.particles;
        prop_assert!(p.inv_mass[0] != p.inv_mass[1], "the two masses should differ");
        let momentum = |p: &bilayer::dem::state::Particles| -> Vec<f64> {
            (0..3).map(|k| p.vel.iter().zip(&p.inv_mass).map(|(v, w)| v[k] / w).sum()).collect()
        };
        let p0 = momentum(&engine.particles);
        let scale = 0.2 / engine.particles.inv_mass[0];
        for _ in 0..3_000 {
            engine.advance().unwrap();
        }
        let p1 = momentum(&engine.particles);
        for k in 0..3 {
            prop_assert!((p1[k] - p0[k]).abs() < 5e-12 * scale, "momentum {k}: {} -> {} kg m/s", p0[k], p1[k]);
        }
        prop_assert!(engine.particles.vel[1][0] > 0.01, "no collision: tracer at {:?}", engine.particles.vel[1]);
    }

    /// The measured restitution of a head-on impact matches the set value, for any pair, speed
    /// and e: clipped within 0.5% at dt = t_c/25, attractive within 1% at t_c/100
    /// (onset-resolved scheme; the attractive end of contact is resolved only to first order).
    #[test]
    fn restitution_matches_its_setting(e in 0.15f64..1.0, speed in 0.01f64..1.0, clipped in any::<bool>(), k in 0usize..7) {
        let mut scene = presets::load("s46").unwrap();
        scene.contact.normal_force = if clipped { NormalForceSetting::Clipped } else { NormalForceSetting::Attractive };
        let kind = PairKind::ALL[k];
        set_pair(&mut scene, kind, e, 0.0);
        scene.time.integrator = Integrator::OnsetResolved;
        scene.time.steps_per_collision = Some(if clipped { 25.0 } else { 100.0 });
        let tolerance = if clipped { 0.005 } else { 0.01 };
        let out = run_impact(&forced(&scene), &forced(&scene).impact_setup(kind, speed, 0.0)).unwrap();
        prop_assert!((out.restitution / e - 1.0).abs() < tolerance, "{kind:?} e = {e}: measured {}", out.restitution);
        prop_assert!((out.contact_time / 2e-5 - 1.0).abs() < 0.01, "{kind:?}: t_c {}", out.contact_time);
    }

    /// Oblique impact on the plate, sliding throughout (v_t well above 7/2 mu (1 + e) v_n),
    /// strict Coulomb test: the tangential impulse is exactly mu times the normal one, so the
    /// contact point loses 7/2 mu (1 + e) v_n of tangential speed (solid sphere: 1 from
    /// translation, 5/2 from the spin the impulse gives).
    #[test]
    fn sliding_impact_obeys_coulomb(mu in 0.05f64..0.5, vt in 1.0f64..3.0) {
        let mut scene = presets::load("s46").unwrap();
        scene.contact.coulomb_test = CoulombTest::TotalForce;
        scene.contact.pair_mut(PairKind::LowerPlate).friction = mu;
        scene.time.steps_per_collision = Some(100.0);
        let vn = 0.1;
        let out = run_impact(&forced(&scene), &forced(&scene).impact_setup(PairKind::LowerPlate, vn, vt)).unwrap();
        let lost = vt * (1.0 - out.tangential_ratio);
        let coulomb = 3.5 * mu * (1.0 + out.restitution) * vn;
        prop_assert!((lost / coulomb - 1.0).abs() < 0.01, "lost {lost} m/s, Coulomb {coulomb} m/s (mu {mu})");
        prop_assert!(out.spin.abs() > 0.0);
    }

    /// The same sliding impact without rotation (`contact.rotation = false`): the tangential
    /// effective mass is the sphere's mass, so the contact point (the centre) loses exactly
    /// mu (1 + e) v_n, and the sphere never spins.
    #[test]
    fn sliding_impact_without_rotation_obeys_coulomb_with_the_full_mass(mu in 0.05f64..0.5, vt in 1.0f64..3.0) {
        let mut scene = presets::load("s46").unwrap();
        scene.contact.coulomb_test = CoulombTest::TotalForce;
        scene.contact.rotation = false;
        scene.contact.pair_mut(PairKind::LowerPlate).friction = mu;
        scene.time.steps_per_collision = Some(100.0);
        let vn = 0.1;
        let out = run_impact(&forced(&scene), &forced(&scene).impact_setup(PairKind::LowerPlate, vn, vt)).unwrap();
        let lost = vt * (1.0 - out.tangential_ratio);
        let coulomb = mu * (1.0 + out.restitution) * vn;
        prop_assert!((lost / coulomb - 1.0).abs() < 0.01, "lost {lost} m/s, Coulomb {coulomb} m/s (mu {mu})");
        prop_assert_eq!(out.spin, 0.0);
    }

    /// The same impact with the external codes' test (elastic part only): the contact sticks
    /// for its first ~0.4 us (the spring is still short) while the dashpot pulls with
    /// gamma_t v_t, adding tangential impulse beyond Coulomb's once dt resolves that phase
    /// (at dt = t_c/25 = 0.8 us the first step already slides and the excess vanishes).
    #[test]
    fn elastic_part_test_exceeds_coulomb_in_a_fast_oblique_impact(n in 100.0f64..400.0) {
        let mut scene = presets::load("s46").unwrap();
        scene.contact.pair_mut(PairKind::LowerPlate).friction = 0.3;
        scene.time.steps_per_collision = Some(n);
        let (vn, vt) = (0.1, 1.0);
        let out = run_impact(&forced(&scene), &forced(&scene).impact_setup(PairKind::LowerPlate, vn, vt)).unwrap();
        let lost = vt * (1.0 - out.tangential_ratio);
        let coulomb = 3.5 * 0.3 * (1.0 + out.restitution) * vn;
        prop_assert!(lost > 1.05 * coulomb, "lost {lost} m/s vs Coulomb {coulomb} m/s at dt = t_c/{n}");
    }
}

/// s46 without rotation (friction on every pair, as in the preset): after 20 000 steps of
/// settling every angular velocity is still exactly zero, and the tangential force did act on
/// the centres (the run differs from the frictionless one).
#[test]
fn without_rotation_spins_stay_zero_and_friction_still_acts() {
    use bilayer::contact::tangential::CoulombHistory;
    use bilayer::dem::boundary::Circular;
    let run = |mu: Option<f64>| {
        let mut scene = presets::load("s46").unwrap();
        scene.contact.rotation = false;
        if let Some(mu) = mu {
            for kind in PairKind::ALL {
                scene.contact.pair_mut(kind).friction = mu;
            }
        }
        let valid = scene.validated().unwrap();
        let placement = bilayer::scene::placement::place(&valid, 0);
        let Geometry::Circular { radius, .. } = valid.geometry else {
            panic!("s46 is circular")
        };
        let domain = bilayer::dem::Domain::of(&valid.geometry);
        let mut engine = Engine::<AtStep<Clipped>, CoulombHistory<ElasticPart>, Circular>::new(
            &valid,
            &placement,
            Circular { radius, faces: 0 },
            domain.lo,
            domain.extent,
        );
        engine.advance_steps(20_000).unwrap();
        engine.particles
    };
    let still = run(None);
    assert!(still.inv_inertia.iter().all(|&w| w == 0.0));
    for (i, w) in still.omega.iter().enumerate() {
        assert_eq!(*w, Vector3::zeros(), "sphere {i} spins");
    }
    let smooth = run(Some(0.0));
    let moved: f64 = still
        .vel
        .iter()
        .zip(&smooth.vel)
        .map(|(a, b)| (a - b).norm())
        .fold(0.0, f64::max);
    assert!(
        moved > 1e-3,
        "friction changed no velocity by more than {moved} m/s"
    );
}
