//! The polygonal side wall (`geometry.side_faces`): N flat faces tangent to the circle of
//! radius R, as the YADE script builds its side wall. A sphere on a face is pushed along that
//! face's normal, one in a corner along both faces' normals, and with many faces the wall is
//! the exact cylinder.

use bilayer::contact::normal::{AtStep, Clipped, LinearNormal};
use bilayer::contact::tangential::Frictionless;
use bilayer::contact::LawParams;
use bilayer::dem::boundary::Circular;
use bilayer::dem::forces::{
    wall_contacts, Diagnostics, FaceSprings, ForceParams, Load, Sphere, WallSlot, FACE_SPRINGS,
    NO_FACE,
};
use bilayer::dem::walls::PlateState;
use bilayer::scene::placement::place;
use bilayer::scene::{presets, Scene};
use bilayer::valid::ValidScene;
use nalgebra::Vector3;
use proptest::prelude::*;
use std::f64::consts::PI;

/// Spring constant of the side wall (N/m); no dashpot, no friction.
const KN: f64 = 1.0e4;
/// Step (s): the at-step law has no look-ahead, so it enters no force here.
const DT: f64 = 1e-6;

type Law = AtStep<Clipped>;

/// The force (N) of the side wall `cell` on a sphere of radius `r` (m) at rest at (x, y), far
/// above the plate.
fn side_force(cell: Circular, x: f64, y: f64, r: f64) -> Vector3<f64> {
    let wall = LawParams::<Law, Frictionless> {
        normal: LinearNormal {
            kn: KN,
            gamma_n: 0.0,
            m_eff: 1e-3,
        },
        tangential: (),
    };
    let params = ForceParams {
        pair: vec![LawParams::default(); 4],
        plate: vec![LawParams::default(); 2],
        side: vec![wall; 2],
        floor: vec![None; 2],
        floor_height: None,
        feels_floor: vec![false; 2],
    };
    let sphere = Sphere {
        index: 0,
        pos: Vector3::new(x, y, 1.0),
        vel: Vector3::zeros(),
        omega: Vector3::zeros(),
        radius: r,
        species: 0,
    };
    let (mut plate, mut side, mut floor) = (Vector3::zeros(), Vector3::zeros(), Vector3::zeros());
    let mut springs: FaceSprings = [(NO_FACE, Vector3::zeros()); FACE_SPRINGS];
    let mut slot = WallSlot {
        plate: &mut plate,
        side: &mut side,
        floor: &mut floor,
        faces: (cell.faces > 0).then_some(&mut springs),
    };
    let mut load = Load {
        force: Vector3::zeros(),
        torque: Vector3::zeros(),
    };
    let mut diag = Diagnostics {
        overlap_limit: 1.0,
        ..Diagnostics::default()
    };
    let at_rest = PlateState {
        z: 0.0,
        vz: 0.0,
        gravity_z: 0.0,
    };
    wall_contacts::<Law, Frictionless, Circular>(
        &sphere, &mut slot, &params, &cell, at_rest, DT, &mut diag, &mut load,
    );
    load.force
}

/// Inward unit normal of face k of N (centred at angle 2 pi k / N).
fn face_normal(k: u32, faces: u32) -> Vector3<f64> {
    let a = 2.0 * PI * f64::from(k) / f64::from(faces);
    Vector3::new(-a.cos(), -a.sin(), 0.0)
}

fn assert_close(got: Vector3<f64>, want: Vector3<f64>, what: &str) {
    assert!(
        (got - want).norm() <= 1e-9 * want.norm(),
        "{what}: force {got:?}, expected {want:?}"
    );
}

const R: f64 = 0.0127;
const RADIUS: f64 = 0.0016;
const OVERLAP: f64 = 1e-6;

/// Asserts that a sphere of radius RADIUS overlapping face `k` of `faces` by OVERLAP, its foot
/// point `fraction` of the way from the face's centre to a corner (signed), is pushed along
/// that face's normal only.
fn assert_pushed_by_face_alone(k: u32, faces: u32, fraction: f64) {
    let (n, sector) = (face_normal(k, faces), 2.0 * PI / f64::from(faces));
    let tangent = Vector3::new(-n.y, n.x, 0.0);
    let along = fraction * R * (0.5 * sector).tan();
    let centre = -n * (R - RADIUS + OVERLAP) + tangent * along;
    let force = side_force(Circular { radius: R, faces }, centre.x, centre.y, RADIUS);
    assert_close(
        force,
        n * (KN * OVERLAP),
        &format!("on face {k} of {faces}"),
    );
}

#[test]
fn a_sphere_resting_on_a_face_off_its_centre_is_pushed_along_the_face_normal() {
    // Face 3 of 16, 0.6 of the way from its centre to its corner: the exact cylinder would
    // push it radially, 0.6 pi/16 = 6.75 degrees away.
    assert_pushed_by_face_alone(3, 16, 0.6);
}

#[test]
fn a_sphere_in_a_corner_touches_both_faces_each_along_its_own_normal() {
    let faces = 8;
    let cell = Circular { radius: R, faces };
    // On the bisector of faces 0 and 1 (angle pi/8), at distance r - overlap from both planes.
    let a = PI / f64::from(faces);
    let rho = (R - RADIUS + OVERLAP) / a.cos();
    let force = side_force(cell, rho * a.cos(), rho * a.sin(), RADIUS);
    let want = (face_normal(0, faces) + face_normal(1, faces)) * (KN * OVERLAP);
    assert_close(force, want, "in the corner of faces 0 and 1");
    // Beyond the circle of radius R, where the exact cylinder would hold it by 2 R (1/cos - 1)
    // more than the faces do.
    assert!(rho > R - RADIUS, "the corner lies beyond the cylinder");
}

#[test]
fn a_sphere_near_a_corner_but_clear_of_one_face_touches_only_the_other() {
    // Face 1 of 8, half way from its centre to its corner with face 2 (2.6 mm away): the
    // sphere clears face 2's plane by 1.4 mm, and the exact cylinder would push it radially.
    assert_pushed_by_face_alone(1, 8, -0.5);
}

proptest! {
    /// With many faces a sphere against the wall is pushed as by the exact cylinder: its
    /// force differs by at most k_n times the polygon's largest departure from the circle,
    /// R (1 - cos(pi/N)), and points within pi/N of the radial normal, both of which vanish as
    /// N grows. (The sphere's foot point lies on one face; within a sphere radius of a corner,
    /// a fraction r / R of the wall, it may touch two.)
    #[test]
    fn with_many_faces_the_polygonal_wall_is_the_exact_cylinder(
        faces in 4096u32..65536,
        radius in 0.012f64..0.05,
        r_fraction in 0.01f64..0.1,
        face in 0u32..65536,
        offset in -0.85f64..0.85,
        overlap in 1e-7f64..1e-6,
    ) {
        let (face, r) = (face % faces, r_fraction * radius);
        let sector = 2.0 * PI / f64::from(faces);
        let angle = (f64::from(face) + 0.5 * offset) * sector;
        let rho = radius - r + overlap;
        let (x, y) = (rho * angle.cos(), rho * angle.sin());
        let polygon = side_force(Circular { radius, faces }, x, y, r);
        let cylinder = side_force(Circular { radius, faces: 0 }, x, y, r);
        let departure = radius * (1.0 - (0.5 * sector).cos());
        prop_assert!(cylinder.norm() > 0.0 && polygon.norm() > 0.0);
        prop_assert!((polygon.norm() - cylinder.norm()).abs() <= KN * departure * (1.0 + 1e-6),
            "|F| {} against {} (bound {})", polygon.norm(), cylinder.norm(), KN * departure);
        let turn = polygon.normalize().dot(&cylinder.normalize()).clamp(-1.0, 1.0).acos();
        prop_assert!(turn <= 0.5 * sector * (1.0 + 1e-6) + 1e-12,
            "normal turned by {turn} rad, more than pi/N = {}", 0.5 * sector);
    }
}

fn s46_with(edit: &str) -> Result<Scene, String> {
    let text = presets::text("s46").expect("s46 is a preset");
    let text = text.replacen(
        "radius = 0.0127\n",
        &format!("radius = 0.0127\n{edit}\n"),
        1,
    );
    let valid = ValidScene::from_toml_str(&text, "my.toml").map_err(|e| e.to_string())?;
    Ok(valid.into_scene())
}

#[test]
fn fewer_than_eight_faces_are_refused_naming_the_field() {
    let err = s46_with("side_faces = 4").unwrap_err();
    assert!(err.contains("geometry.side_faces"), "{err}");
    assert!(err.contains("between 8"), "{err}");
}

#[test]
fn an_absent_side_faces_leaves_the_canonical_scene_and_its_hash_alone() {
    let plain = s46_with("").unwrap();
    let faceted = s46_with("side_faces = 128").unwrap();
    assert_eq!(plain.side_faces(), None);
    assert_eq!(faceted.side_faces(), Some(128));
    assert!(!plain.to_toml_string().contains("side_faces"));
    assert!(faceted.to_toml_string().contains("side_faces = 128"));
    assert_ne!(plain.hash_hex(), faceted.hash_hex());
}

#[test]
fn liggghts_refuses_a_polygonal_side_wall_and_yade_builds_the_scenes_count() {
    let faceted = s46_with("side_faces = 64").unwrap();
    let err = bilayer::codes::liggghts::check_supported(&faceted).unwrap_err();
    assert!(err.to_string().contains("geometry.side_faces"), "{err}");
    let script = |scene: &Scene| {
        let script = bilayer::codes::yade::emit::emit(scene, &place(scene, 0)).unwrap();
        script.main_text().to_string()
    };
    assert!(script(&faceted).contains("SIDE_FACES = 64\n"));
    assert!(script(&s46_with("").unwrap()).contains("SIDE_FACES = 128\n"));
}

#[test]
fn closed_form_free_flight_misses_no_contact_in_the_corners_of_eight_faces() {
    // The wall bound of closed-form free flight is the circle of radius R, the polygon's
    // inscribed circle: no sleeper may sleep into a corner, which lies R (1/cos(pi/8) - 1) =
    // 1.0 mm beyond it. Shaken hard so that spheres reach the wall often.
    let mut scene = s46_with("side_faces = 8").unwrap();
    scene.drive.gamma_rms = Some(6.0);
    scene.time.settle = 0.1;
    scene.time.transient = 0.0;
    scene.time.sample = 2.0 * scene.frame_interval();
    scene.time.free_flight = Some(bilayer::scene::FreeFlight::ClosedFormChecked);
    let valid = ValidScene::new(scene).unwrap();
    let mut sink = |_: &bilayer::trajectory::TrajectoryHeader, _: &bilayer::trajectory::Frame| {};
    let run =
        bilayer::dem::run(&valid, 0, &mut sink, &mut |_| {}).unwrap_or_else(|e| panic!("{e}"));
    let slept = 1.0
        - run
            .free_flight
            .expect("closed-form counts")
            .stepped_fraction();
    assert!(
        slept > 0.01,
        "only {:.1} % of sphere-steps slept",
        100.0 * slept
    );
}
