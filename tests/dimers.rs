//! Rigid dimers in the native engine (`lower_layer.body = { kind = "rigid_dimer" }`, issue 32):
//! placement, rigidity through a driven run, a flat landing that is two spheres' landing, the
//! fields validation refuses, and the external codes' decks carrying the bodies.

use bilayer::codes::{liggghts, yade, Code};
use bilayer::contact::normal::NormalLaw;
use bilayer::contact::tangential::TangentialLaw;
use bilayer::dem::boundary::Boundary;
use bilayer::dem::{self, Domain, Engine, EngineVisitor};
use bilayer::scene::placement::{self, Placement};
use bilayer::scene::{presets, Arrangement, FreeFlight, Geometry, Integrator, LowerBody, Scene};
use bilayer::valid::ValidScene;
use nalgebra::Vector3;

/// Centre distance of the main case, d + play / 2 (m).
const SEPARATION: f64 = 4.0e-3;

/// The s46 cell with its 46 lower spheres as 23 rigid dimers and no virtual floor.
fn d23() -> Scene {
    let mut scene = presets::load("s46").unwrap();
    scene.name = "d23-rigid".into();
    scene.lower_layer.body = Some(LowerBody::RigidDimer {
        separation: SEPARATION,
    });
    scene.virtual_floor.enabled = false;
    scene
}

/// The positions and velocities of every particle after `steps` steps of the engine of
/// `scene` from `placed`.
struct Advance<'a> {
    scene: &'a ValidScene,
    placed: &'a Placement,
    steps: u64,
}

type State = (Vec<Vector3<f64>>, Vec<Vector3<f64>>, Vec<Vector3<f64>>);

impl EngineVisitor for Advance<'_> {
    type Output = Vec<State>;
    fn visit<N: NormalLaw, T: TangentialLaw, B: Boundary>(
        self,
        boundary: B,
        domain: Domain,
        _name: String,
    ) -> Vec<State> {
        let mut engine: Engine<N, T, B> =
            Engine::new(self.scene, self.placed, boundary, domain.lo, domain.extent);
        let mut states = Vec::new();
        for _ in 0..self.steps {
            engine.advance().unwrap();
            let p = &engine.particles;
            states.push((p.pos.clone(), p.vel.clone(), p.omega.clone()));
        }
        states
    }
}

fn advance(scene: &ValidScene, placed: &Placement, steps: u64) -> Vec<State> {
    dem::dispatch(
        scene,
        Advance {
            scene,
            placed,
            steps,
        },
    )
}

#[test]
fn rigid_dimers_are_placed_flat_at_their_separation_inside_the_cell_without_overlap() {
    let scene = ValidScene::new(d23()).unwrap();
    let (r, cell) = (scene.species.lower.radius(), scene.cell_radius().unwrap());
    for run in 0..3 {
        let placed = placement::place(&scene, run);
        assert_eq!(placed.n_lower, 46);
        let x: Vec<Vector3<f64>> = placed.positions.iter().map(|&p| p.into()).collect();
        for k in 0..23 {
            let (a, b) = (x[2 * k], x[2 * k + 1]);
            assert!(
                ((a - b).norm() / SEPARATION - 1.0).abs() < 1e-12,
                "dimer {k}"
            );
            assert_eq!(a.z, b.z, "dimer {k} is not horizontal");
        }
        for i in 0..46 {
            assert!(x[i].xy().norm() + r <= cell, "sphere {i} outside the cell");
            for j in (i + 1)..46 {
                if j / 2 != i / 2 {
                    assert!(
                        (x[i] - x[j]).norm() >= 2.0 * r,
                        "spheres {i} and {j} overlap"
                    );
                }
            }
        }
    }
}

#[test]
fn rigid_dimers_stay_rigid_and_move_as_rigid_bodies_through_a_driven_run() {
    let mut scene = d23();
    scene.time.settle = 0.0;
    let scene = ValidScene::new(scene).unwrap();
    let placed = placement::place(&scene, 0);
    // 0.2 s: the stack collapses onto the driven plate.
    let steps = (0.2 / scene.dt()).round() as u64;
    let states = advance(&scene, &placed, steps);
    let (x, v, w) = states.last().unwrap();
    let mut moved = 0.0f64;
    for k in 0..23 {
        let (a, b) = (2 * k, 2 * k + 1);
        let arm = x[b] - x[a];
        assert!(
            ((arm.norm() / SEPARATION) - 1.0).abs() < 1e-12,
            "dimer {k}: {}",
            arm.norm()
        );
        // One angular velocity, and the members' relative velocity is its rigid one.
        assert_eq!(w[a], w[b], "dimer {k}");
        let rigid = w[a].cross(&arm);
        assert!(
            (v[b] - v[a] - rigid).norm() <= 1e-12 * (1.0 + rigid.norm()),
            "dimer {k}"
        );
        moved = moved.max((x[a] - Vector3::from(placed.positions[a])).norm());
    }
    assert!(moved > 1e-3, "the layer hardly moved ({moved} m)");
    let r = scene.species.lower.radius();
    let cell = scene.cell_radius().unwrap();
    for (i, xi) in x.iter().enumerate().take(46) {
        assert!(
            xi.xy().norm() + r <= cell * (1.0 + 1e-3),
            "sphere {i} left the cell"
        );
        assert!(xi.z > -0.01, "sphere {i} fell through the plate");
    }
}

/// One dimer dropped flat (axis along x) onto the plate at rest, the tracer resting far from
/// it: by symmetry no torque acts, so each member must move as a lone sphere of its mass does
/// (the same spheres without the body), and the dimer must not turn.
#[test]
fn a_dimer_landing_flat_on_a_still_plate_moves_as_two_spheres_and_does_not_turn() {
    let mut scene = presets::load("s46").unwrap();
    scene.lower_layer.arrangement = Arrangement::Random { count: 2 };
    scene.virtual_floor.enabled = false;
    scene.drive.gamma_rms = Some(0.0);
    let (r, r_t) = (scene.species.lower.radius(), scene.species.tracer.radius());
    let placed = Placement {
        positions: vec![
            [-0.5 * SEPARATION, 0.0, r + 1e-3],
            [0.5 * SEPARATION, 0.0, r + 1e-3],
            [8e-3, 0.0, r_t],
        ],
        n_lower: 2,
    };
    let spheres = ValidScene::new(scene.clone()).unwrap();
    scene.lower_layer.body = Some(LowerBody::RigidDimer {
        separation: SEPARATION,
    });
    let dimer = ValidScene::new(scene).unwrap();
    // 20 ms: the fall (14 ms), the bounce and the start of the rebound.
    let steps = (0.02 / dimer.dt()).round() as u64;
    let (lone, joined) = (
        advance(&spheres, &placed, steps),
        advance(&dimer, &placed, steps),
    );
    let mut bounced = false;
    for ((x, v, _), (y, u, w)) in lone.iter().zip(&joined) {
        for i in 0..2 {
            assert!((x[i] - y[i]).norm() < 1e-12, "{:?} vs {:?}", x[i], y[i]);
            assert!((v[i] - u[i]).norm() < 1e-9, "{:?} vs {:?}", v[i], u[i]);
            assert!(w[i].norm() < 1e-9, "the dimer turns: {:?}", w[i]);
        }
        bounced |= u[0].z > 0.0;
    }
    assert!(bounced, "the dimer never rebounded");
}

#[test]
fn validation_refuses_dimers_where_the_engine_does_not_carry_them_naming_the_field() {
    let refused = |change: &dyn Fn(&mut Scene), field: &str| {
        let mut scene = d23();
        change(&mut scene);
        let error = ValidScene::new(scene).unwrap_err().to_string();
        assert!(error.contains(field), "{field}: {error}");
    };
    refused(
        &|s| s.lower_layer.arrangement = Arrangement::Random { count: 45 },
        "lower_layer.arrangement.count",
    );
    refused(
        &|s| s.lower_layer.body = Some(LowerBody::RigidDimer { separation: 3.0e-3 }),
        "lower_layer.body.separation",
    );
    refused(
        &|s| {
            s.lower_layer.body = Some(LowerBody::RigidDimer {
                separation: f64::NAN,
            })
        },
        "lower_layer.body.separation",
    );
    refused(
        &|s| s.time.integrator = Integrator::OnsetResolved,
        "time.integrator",
    );
    refused(
        &|s| s.time.free_flight = Some(FreeFlight::ClosedForm),
        "time.free_flight",
    );
    refused(&|s| s.contact.rotation = false, "contact.rotation");
    refused(
        &|s| s.geometry = Geometry::Periodic { lx: 0.03, ly: 0.03 },
        "geometry",
    );
    // Accepted: the default free flight resolves to stepped for bodies.
    let scene = ValidScene::new(d23()).unwrap();
    assert_eq!(scene.free_flight(), FreeFlight::Stepped);
}

#[test]
fn the_external_codes_write_rigid_dimers_as_their_own_rigid_bodies() {
    let scene = ValidScene::new(d23()).unwrap();
    for code in [Code::Liggghts, Code::Yade] {
        code.sim().inputs(&scene, 0).unwrap();
    }
    let placed = placement::place(&scene, 0);
    // LIGGGHTS: one fix rigid body per molecule, the tracer alone integrated as a sphere.
    let deck = liggghts::emit(&scene, &placed);
    let input = deck.file(liggghts::DECK_INPUT).unwrap();
    for line in [
        "atom_style hybrid granular molecular",
        "neigh_modify exclude molecule lower",
        "fix integrate tracer nve/sphere",
        "fix dimers lower rigid molecule",
    ] {
        assert!(input.lines().any(|l| l == line), "no `{line}` in\n{input}");
    }
    assert!(!input.contains("integrate mobile"), "{input}");
    let data = deck.file(liggghts::DATA_FILE).unwrap();
    let atoms: Vec<Vec<&str>> = data
        .split("\nAtoms\n")
        .nth(1)
        .and_then(|rest| rest.split("\nVelocities\n").next())
        .unwrap()
        .lines()
        .filter(|l| !l.trim().is_empty())
        .map(|l| l.split_whitespace().collect())
        .collect();
    assert_eq!(atoms.len(), 47);
    for (i, atom) in atoms.iter().enumerate() {
        let want = if i < 46 { i / 2 + 1 } else { 0 };
        assert_eq!(atom.len(), 8, "atom {}: {atom:?}", i + 1);
        // id type x y z diameter density molecule
        let diameter: f64 = atom[5].parse().unwrap();
        let species = if i < 46 {
            &scene.species.lower
        } else {
            &scene.species.tracer
        };
        assert_eq!(diameter, species.diameter, "diameter of atom {}", i + 1);
        assert_eq!(atom[7], want.to_string(), "molecule of atom {}", i + 1);
    }
    // YADE: the members made as spheres, then clumped.
    let script = yade::emit(&scene, &placed).unwrap();
    let text = script.main_text();
    assert!(text.contains("\n    add_clumps()\n") && text.contains("\ndef add_clumps():\n"));
    // The presets keep their spheres.
    let s46 = presets::load("s46").unwrap();
    let plain = liggghts::emit(&s46, &placement::place(&s46, 0));
    assert!(plain
        .file(liggghts::DECK_INPUT)
        .unwrap()
        .contains("\natom_style granular\n"));
    let script = yade::emit(&s46, &placement::place(&s46, 0)).unwrap();
    assert!(!script.main_text().contains("clump"));
}

#[test]
fn a_dimer_scene_keeps_its_field_through_the_scene_file_and_the_presets_keep_their_text() {
    let scene = d23();
    let text = toml::to_string(&scene).unwrap();
    assert!(text.contains("rigid_dimer"), "{text}");
    let back: Scene = toml::from_str(&text).unwrap();
    assert_eq!(back, scene);
    for name in presets::NAMES {
        let text = toml::to_string(&presets::load(name).unwrap()).unwrap();
        assert!(!text.contains("body"), "{name}: {text}");
    }
}

/// The experiment's play (m) and the lower-lower pair's restitution for the tether's stop.
const PLAY: f64 = 1.6e-3;

/// d23 with loose dimers: free spheres held within d + play by a one-sided tether.
fn d23_loose() -> Scene {
    let mut scene = d23();
    scene.name = "d23-loose".into();
    scene.lower_layer.body = Some(LowerBody::LooseDimer {
        play: PLAY,
        stop_restitution: 0.3,
    });
    scene
}

/// Through 0.2 s of the stack collapsing onto the driven plate, every loose dimer keeps its
/// centres within [d, d + play] to the contacts' and the stop's overlaps (both of order 1e-3
/// of d at this drive), the separations use the play (they are not rigid), and the spheres of a
/// dimer turn independently.
#[test]
fn loose_dimers_stay_within_their_play_and_are_not_rigid_through_a_driven_run() {
    let mut scene = d23_loose();
    scene.time.settle = 0.0;
    let scene = ValidScene::new(scene).unwrap();
    let placed = placement::place(&scene, 0);
    let d = scene.species.lower.diameter;
    for k in 0..23 {
        let (a, b) = (placed.positions[2 * k], placed.positions[2 * k + 1]);
        let s = Vector3::from(a) - Vector3::from(b);
        assert!(
            (s.norm() - (d + 0.5 * PLAY)).abs() < 1e-12,
            "dimer {k} placed at {}",
            s.norm()
        );
    }
    let steps = (0.2 / scene.dt()).round() as u64;
    let states = advance(&scene, &placed, steps);
    let (mut shortest, mut longest) = (f64::INFINITY, 0.0f64);
    for (x, _, _) in states.iter().step_by(50) {
        for k in 0..23 {
            let s = (x[2 * k + 1] - x[2 * k]).norm();
            shortest = shortest.min(s);
            longest = longest.max(s);
        }
    }
    println!("loose dimers over 0.2 s: centre distance {shortest:.6e} to {longest:.6e} m");
    assert!(
        longest <= (d + PLAY) * (1.0 + 1e-2),
        "a tether stretched to {longest} m"
    );
    assert!(
        shortest >= d * (1.0 - 1e-2),
        "two members overlap to {shortest} m"
    );
    assert!(
        longest - shortest > 0.5 * PLAY,
        "the separations hardly use the play ({shortest} to {longest} m)"
    );
    let (_, _, w) = states.last().unwrap();
    assert!(
        (0..23).any(|k| (w[2 * k] - w[2 * k + 1]).norm() > 1e-3),
        "members spin alike"
    );
}

#[test]
fn loose_dimer_fields_are_validated_and_the_external_codes_refuse_the_tether() {
    let refused = |body: LowerBody, field: &str| {
        let mut scene = d23_loose();
        scene.lower_layer.body = Some(body);
        let error = ValidScene::new(scene).unwrap_err().to_string();
        assert!(error.contains(field), "{field}: {error}");
    };
    let loose = |play, stop_restitution| LowerBody::LooseDimer {
        play,
        stop_restitution,
    };
    refused(loose(0.0, 0.3), "lower_layer.body.play");
    refused(loose(f64::NAN, 0.3), "lower_layer.body.play");
    refused(loose(4e-3, 0.3), "lower_layer.body.play");
    refused(loose(PLAY, 0.0), "lower_layer.body.stop_restitution");
    refused(loose(PLAY, 1.5), "lower_layer.body.stop_restitution");
    refused(loose(PLAY, f64::NAN), "lower_layer.body.stop_restitution");
    // A loose dimer's members are free spheres: it needs no rotation.
    let mut scene = d23_loose();
    scene.contact.rotation = false;
    ValidScene::new(scene).unwrap();
    let scene = ValidScene::new(d23_loose()).unwrap();
    assert_eq!(scene.free_flight(), FreeFlight::Stepped);
    for code in [Code::Liggghts, Code::Yade] {
        let error = code.sim().inputs(&scene, 0).unwrap_err().to_string();
        assert!(error.contains("loose_dimer"), "{error}");
    }
}

/// The contact ladder of a dimer scene impacts lone spheres (`impact::benchmarks` drops the
/// body): before it did, the ladder's two lower spheres were one dimer's members, never met,
/// and every sphere-sphere row read restitution error -1 and contact time NaN.
#[test]
fn the_contact_ladder_of_a_dimer_scene_impacts_lone_spheres() {
    let root = std::path::Path::new(env!("CARGO_MANIFEST_DIR"));
    for scene in ["d23-rigid", "d23-loose"] {
        let file = root.join(format!("docs/dimers/scenes/{scene}.toml"));
        let out = crate::support::bilayer_in(
            root,
            &[
                "validate",
                file.to_str().unwrap(),
                "--impacts-only",
                "--codes",
                "native",
                "--json",
                "--quiet",
            ],
        );
        let text = String::from_utf8_lossy(&out.stdout);
        assert!(out.status.success(), "{scene}: {text}");
        let json: serde_json::Value = serde_json::from_str(&text).unwrap();
        assert_eq!(json["verdict"], "agree", "{scene}: {text}");
        assert!(!text.contains("NaN"), "{scene}: {text}");
    }
}
