//! Scene -> YADE script (pure text). The script is a data header written here followed by the
//! fixed simulation body `scene_body.py`.
//!
//! Choices, each checked by a test:
//! * **Lab frame.** Plate, side wall, virtual floor (and a frozen layer) are kinematic bodies
//!   moved by one `HarmonicMotionEngine`, its velocity evaluated at mid-step so the plate
//!   follows z_p(t) = A sin(w t + phase) to O(dt^2). A plate-frame scene is run the same way
//!   and recorded with z and vz relative to the plate body.
//! * **Plate and floor**: an infinite `Wall` in a circular cell; in a periodic cell (where a
//!   Wall fails the collider) a tiling of [`PLANE_TILES`]^2 squares of two facets each.
//! * **Side wall**: [`SIDE_FACES`] flat faces (or the scene's `geometry.side_faces`) whose
//!   planes are tangent to the circle of radius R (a face's centre line is at R, not the
//!   chord), face k centred at angle 2 pi k / N as the native polygonal wall's.
//! * **Virtual floor**: its mask bit is shared by the tracer only.
//! * **Masks** (`scene_body.py`): only pairs with a contact to compute become interactions
//!   (no wall-wall, facet-facet, or frozen sphere-sphere and sphere-wall pairs), and
//!   `NewtonIntegrator.mask` leaves the side wall's facets unmoved: they carry the plate's
//!   velocity, and a vertical wall translated vertically is the same surface. Neither changes
//!   a force; both remove work YADE would otherwise repeat every step (see issue 14).
//! * **Collider**: `verletDist` = [`VERLET_DIST_RADII`] x the smaller sphere radius.
//! * **Rigid dimers** (`lower_layer.body = "rigid_dimer"`): lower spheres 2k and 2k + 1 are
//!   made, at the placement's centres (which fix the separation), then joined by
//!   `O.bodies.clump`: mass and inertia are the members' sums (non-overlapping members need
//!   no volume discretisation; docs/dimers.md 1.2 checks them against the closed forms), no
//!   interaction is made between members of one clump, and `NewtonIntegrator`
//!   (`exactAsphericalRot`) advances the clump's angular momentum. Members are recorded as the
//!   spheres are: their velocities are the clump's v + omega x r.
//! * Walls carry [`WALL_MASS`]; `NewtonIntegrator(damping=0)`; `O.dt` = the scene's dt.
//! * Frames: `frames.csv`, one row per particle per frame, `step,time,id,x,y,z,vx,vy,vz`
//!   (SI), the first at the start of the sample phase and then every `frame_stride()` steps.
//!   x, y are not wrapped into a periodic cell (the parser does that). Velocities are YADE's
//!   leapfrog velocities, v(t - dt/2) at a frame of time t; positions are at t.

use super::pairs::{scene_pairs, Material, YadePair, WALL_MASS};
use super::YADE;
use crate::codes::error::CodeError;
use crate::scene::placement::Placement;
use crate::scene::{Frame, LowerBody, Scene};
use std::fmt::Write as _;
use std::path::Path;

/// Flat faces of the polygonal side wall when the scene leaves `geometry.side_faces` out (its
/// stand-in for the exact cylinder); the scene's count otherwise. With R = 12.7 mm a face's
/// corner lies R (1/cos(pi/N) - 1) = 3.8 um beyond the circle.
pub const SIDE_FACES: usize = 128;
/// Tiles per period and axis of a periodic plate: each facet must be under half the period.
pub const PLANE_TILES: usize = 3;
/// Height of a periodic cell (m); z is periodic too, so it is far taller than any hop.
pub const PERIODIC_CELL_HEIGHT: f64 = 0.2;
/// InsertionSortCollider's Verlet distance as a fraction of the smaller sphere radius. The
/// collider keeps every pair within this distance as a potential interaction and re-runs when
/// a body has moved further, so the contacts found do not depend on it; the cost does: YADE's
/// default 0.5 keeps more pairs (each a geometry test per step), smaller values re-run the
/// collider more often. Measured (CPU us per step, 0.0625 / 0.125 / 0.25 / 0.5 / 1): s46 9.5 /
/// 9.2 / 9.1 / 9.5 / 10.1, ph (0.125 / 0.25 / 0.5) 13.3 / 14.4 / 21.9, fz flat (issue 14).
pub const VERLET_DIST_RADII: f64 = 0.125;
/// Side wall band height as a multiple of the lower diameter: faces cover this much above the
/// plate with their full width.
const WALL_HEIGHT_DIAMETERS: f64 = 10.0;
/// File the script records frames to.
pub const FRAMES_FILE: &str = "frames.csv";
/// Line prefix of the script's own timing report.
pub const TIMING_MARKER: &str = "BILAYER_TIMING";
/// Line prefix the script prints last, when every frame is written.
pub const DONE_MARKER: &str = "BILAYER_DONE";

/// A generated script: files (name, text); the first is the one YADE executes.
#[derive(Debug, Clone, PartialEq)]
pub struct Script {
    /// (file name, contents), entry point first.
    pub files: Vec<(String, String)>,
}

impl Script {
    /// File name of the entry point.
    pub fn main_file(&self) -> &str {
        &self.files[0].0
    }
    /// Text of the entry point.
    pub fn main_text(&self) -> &str {
        &self.files[0].1
    }
}

/// Writes every file of `script` into `dir` (created if missing; not a link), each
/// atomically (temporary file, then rename), refusing a symbolic link at any of them.
pub fn write_script(dir: &Path, script: &Script) -> Result<(), CodeError> {
    crate::codes::shared::write_inputs(dir, &script.files)
}

/// The YADE script of `scene` started from `placement`. Refused: a native-only scheme
/// (`time.integrator`), an attractive normal force (YADE always clips), a strict Coulomb test
/// on the total force, tangential constants YADE cannot express, a placement that does not
/// belong to the scene.
pub fn emit(scene: &Scene, placement: &Placement) -> Result<Script, CodeError> {
    check_placement(scene, placement)?;
    YADE.check_integrator(scene)?;
    YADE.check_bodies(scene)?;
    if scene.contact.coulomb_test != crate::scene::CoulombTest::ElasticPart {
        return Err(YADE.unsupported(
            "contact.coulomb_test = \"total_force\": YADE's ViscEl law tests Coulomb on the \
             elastic shear force only; use \"elastic_part\""
                .to_string(),
        ));
    }
    let pairs = scene_pairs(scene)?;
    let mut text = String::new();
    header(&mut text, scene);
    geometry(&mut text, scene);
    species(&mut text, scene, placement);
    contacts(&mut text, &pairs);
    phases(&mut text, scene);
    text.push_str(&scene_body(scene.contact.rotation, rigid_dimers(scene)));
    Ok(Script {
        files: vec![(script_name(&scene.name), text)],
    })
}

/// The line of `scene_body.py` after which a non-rotating scene blocks each mobile sphere's
/// rotations.
const SPHERE_VELOCITY_LINE: &str = "        body.state.vel = (0.0, 0.0, INITIAL_VZ)\n";

/// The line of `scene_body.py` that ends `add_spheres`, after which a rigid-dimer scene
/// clumps the dimers' members.
const LAST_SPHERE_LINE: &str =
    "            raise RuntimeError(\"sphere %d did not get YADE id %d\" % (i, i))\n";

/// Whether the scene's lower layer is of rigid dimers (YADE clumps). Loose dimers are refused
/// by `check_bodies` before anything is written.
fn rigid_dimers(scene: &Scene) -> bool {
    match scene.lower_layer.body {
        None | Some(LowerBody::LooseDimer { .. }) => false,
        Some(LowerBody::RigidDimer { .. }) => true,
    }
}

/// The fixed simulation body; for `contact.rotation = false` the same body with every
/// mobile sphere's rotational degrees of freedom blocked right after it is made (YADE's
/// `State.blockedDOFs` "XYZ" keeps the angular velocity at its value (zero) "regardless of
/// applied force/torque", YADE 2023.02a State documentation); for rigid dimers the body with
/// `scene_clumps.py`'s `add_clumps` defined and called at the end of `add_spheres`. A scene of
/// rotating spheres (every preset) gets `scene_body.py` byte for byte, so the stored YADE
/// references keep the input hashes they record.
fn scene_body(rotation: bool, dimers: bool) -> String {
    let mut body = include_str!("scene_body.py").to_string();
    if dimers {
        assert_eq!(
            body.matches(LAST_SPHERE_LINE).count(),
            1,
            "scene_body.py must end add_spheres with exactly one id check"
        );
        body = body.replacen(
            LAST_SPHERE_LINE,
            &format!(
                "{LAST_SPHERE_LINE}    add_clumps()\n{}",
                include_str!("scene_clumps.py")
            ),
            1,
        );
    }
    if rotation {
        return body;
    }
    assert_eq!(
        body.matches(SPHERE_VELOCITY_LINE).count(),
        1,
        "scene_body.py must set each sphere's velocity on exactly one line"
    );
    body.replacen(
        SPHERE_VELOCITY_LINE,
        &format!(
            "{SPHERE_VELOCITY_LINE}        if not (lower and FROZEN):\n            \
             body.state.blockedDOFs = BLOCKED_ROTATIONS\n"
        ),
        1,
    )
}

/// `<name>.py`, with characters other than letters, digits, '-' and '_' replaced by '_' (and
/// a leading '-', which YADE would read as an option, by '_').
fn script_name(scene_name: &str) -> String {
    let safe: String = scene_name
        .chars()
        .enumerate()
        .map(|(i, c)| {
            if c.is_ascii_alphanumeric() || (c == '-' && i > 0) || c == '_' {
                c
            } else {
                '_'
            }
        })
        .collect();
    if safe.is_empty() {
        return "scene.py".to_string();
    }
    format!("{safe}.py")
}

fn check_placement(scene: &Scene, placement: &Placement) -> Result<(), CodeError> {
    // The unmoved side wall's full-width band: from a lower radius under the plate's lowest
    // position up WALL_HEIGHT (scene_body.py, add_side_wall).
    let band_top = WALL_HEIGHT_DIAMETERS * scene.species.lower.diameter
        - scene.drive.amplitude(scene.gravity)
        - scene.species.lower.radius();
    if let Some(top) = placement.positions.iter().map(|p| p[2]).reduce(f64::max) {
        if scene.cell_radius().is_some() && top > band_top {
            return Err(YADE.unsupported(format!(
                "a sphere starts at z = {top} m, above the side wall's full-width band \
                 (its top {band_top} m above the plate's mean height)"
            )));
        }
    }
    let expected = scene.lower_count() + 1;
    if placement.n_lower != scene.lower_count() || placement.positions.len() != expected {
        return Err(YADE.unsupported(format!(
            "the placement has {} lower spheres and {} particles, the scene {} and {expected}",
            placement.n_lower,
            placement.positions.len(),
            scene.lower_count()
        )));
    }
    Ok(())
}

/// A Python float literal that reads back to the same f64 (validated scenes are finite).
fn py(x: f64) -> String {
    format!("{x:?}")
}

fn py_option(x: Option<f64>) -> String {
    x.map_or_else(|| "None".to_string(), py)
}

/// The script's opening comments and constants. Scene text reaches the script only here, in
/// comments, through [`crate::codes::comment_safe`] (no line break can end the comment, no
/// `coding:` can set the encoding on line 1); never as Python code or a string literal.
fn header(s: &mut String, scene: &Scene) {
    let _ = writeln!(
        s,
        "# YADE 2023.02a script for scene \"{}\" (sha256 {}).",
        crate::codes::comment_safe(&scene.name),
        scene.hash_hex()
    );
    let _ = writeln!(
        s,
        "# Generated by bilayer (src/codes/yade/emit.rs); do not edit. SI units."
    );
    let _ = writeln!(s, "# Run: yade -n -j1 -x {}", script_name(&scene.name));
    let _ = writeln!(s, "DT = {}  # time step (s)", py(scene.dt()));
    let _ = writeln!(s, "GRAVITY = {}  # g along -z (m/s^2)", py(scene.gravity));
    let d = &scene.drive;
    let _ = writeln!(
        s,
        "AMPLITUDE = {}  # peak plate amplitude A (m)",
        py(d.amplitude(scene.gravity))
    );
    let _ = writeln!(s, "FREQUENCY = {}  # f (Hz)", py(d.frequency));
    let _ = writeln!(s, "PHASE = {}  # plate phase at t = 0 (rad)", py(d.phase));
    let plate_frame = d.frame == Frame::Plate;
    let _ = writeln!(
        s,
        "PLATE_FRAME = {}  # record z, vz relative to the plate",
        if plate_frame { "True" } else { "False" }
    );
    let v0 = if plate_frame {
        d.amplitude(scene.gravity) * d.omega() * d.phase.cos()
    } else {
        0.0
    };
    let _ = writeln!(
        s,
        "INITIAL_VZ = {}  # lab vz of every sphere at t = 0: at rest in the scene's frame (m/s)",
        py(v0)
    );
    let _ = writeln!(
        s,
        "WALL_MASS = {}  # mass of each kinematic wall body (kg)",
        py(WALL_MASS)
    );
}

fn geometry(s: &mut String, scene: &Scene) {
    match scene.periods() {
        Some((lx, ly)) => {
            let _ = writeln!(
                s,
                "PERIODIC = ({}, {})  # periods lx, ly (m)",
                py(lx),
                py(ly)
            );
            let _ = writeln!(
                s,
                "CELL_HEIGHT = {}  # z period, far above any hop (m)",
                py(PERIODIC_CELL_HEIGHT)
            );
            let _ = writeln!(
                s,
                "Z_OFFSET = {}  # YADE z = scene z + Z_OFFSET, inside the cell (m)",
                py(0.5 * PERIODIC_CELL_HEIGHT)
            );
        }
        None => {
            let _ = writeln!(s, "PERIODIC = None");
            let _ = writeln!(s, "CELL_HEIGHT = None");
            let _ = writeln!(s, "Z_OFFSET = 0.0  # YADE z = scene z (m)");
        }
    }
    let _ = writeln!(
        s,
        "PLANE_TILES = {PLANE_TILES}  # periodic plate: tiles per period and axis"
    );
    let _ = writeln!(
        s,
        "CELL_RADIUS = {}  # side wall radius R (m)",
        py_option(scene.cell_radius())
    );
    let faces = scene.side_faces().map_or(SIDE_FACES, |n| n as usize);
    let _ = writeln!(s, "SIDE_FACES = {faces}");
    let min_radius = scene
        .species
        .lower
        .radius()
        .min(scene.species.tracer.radius());
    let _ = writeln!(
        s,
        "VERLET_DIST = {}  # collider Verlet distance: {VERLET_DIST_RADII} x the smaller sphere radius (m)",
        py(VERLET_DIST_RADII * min_radius)
    );
    let wall_height = WALL_HEIGHT_DIAMETERS * scene.species.lower.diameter;
    let _ = writeln!(
        s,
        "WALL_HEIGHT = {}  # side wall band height (m)",
        py(wall_height)
    );
    let floor = scene.virtual_floor.enabled.then(|| scene.floor_offset());
    let _ = writeln!(
        s,
        "FLOOR_OFFSET = {}  # virtual floor above the plate (m), tracer only",
        py_option(floor)
    );
}

fn species(s: &mut String, scene: &Scene, placement: &Placement) {
    let (lower, tracer) = (&scene.species.lower, &scene.species.tracer);
    let _ = writeln!(s, "LOWER_RADIUS = {}  # (m)", py(lower.radius()));
    let _ = writeln!(s, "LOWER_DENSITY = {}  # (kg/m^3)", py(lower.density));
    let _ = writeln!(s, "TRACER_RADIUS = {}  # (m)", py(tracer.radius()));
    let _ = writeln!(s, "TRACER_DENSITY = {}  # (kg/m^3)", py(tracer.density));
    let frozen = if scene.lower_layer.frozen {
        "True"
    } else {
        "False"
    };
    let _ = writeln!(
        s,
        "FROZEN = {frozen}  # lower layer kinematic, moving with the plate"
    );
    let _ = writeln!(s, "N_LOWER = {}", placement.n_lower);
    if rigid_dimers(scene) {
        let _ = writeln!(
            s,
            "# Rigid dimers: lower spheres 2k, 2k + 1 form dimer k, a YADE clump (add_clumps)."
        );
    }
    if !scene.contact.rotation {
        let _ = writeln!(
            s,
            "BLOCKED_ROTATIONS = \"XYZ\"  # contact.rotation = false: angular velocities stay 0"
        );
    }
    let _ = writeln!(s, "# Initial centres (m), lab frame at t = 0, plate mean at z = 0; lower spheres, then the tracer.");
    let _ = writeln!(s, "POSITIONS = [");
    for p in &placement.positions {
        let _ = writeln!(s, "    ({}, {}, {}),", py(p[0]), py(p[1]), py(p[2]));
    }
    let _ = writeln!(s, "]");
}

fn contacts(s: &mut String, pairs: &[YadePair]) {
    let _ = writeln!(
        s,
        "# Per pair: materials, tc (s), en, et, friction angle (rad). They make YADE's ViscElPhys"
    );
    let _ = writeln!(s, "# k_n, c_n, k_s, c_s equal bilayer's k_n, gamma_n, k_t, gamma_t (see src/codes/yade/pairs.rs).");
    let _ = writeln!(s, "PAIRS = [");
    for p in pairs {
        let (a, b) = Material::of(p.kind);
        let _ = writeln!(
            s,
            "    (\"{}\", \"{}\", {}, {}, {}, {}),  # {}: kn {:.6e} N/m, cn {:.6e} N s/m",
            a.key(),
            b.key(),
            py(p.tc),
            py(p.en),
            py(p.et),
            py(p.friction_angle),
            p.kind.field(),
            p.kn(),
            p.cn()
        );
    }
    let _ = writeln!(s, "]");
}

fn phases(s: &mut String, scene: &Scene) {
    let unrecorded = scene.steps_for(scene.time.settle) + scene.steps_for(scene.time.transient);
    let stride = scene.frame_stride();
    let _ = writeln!(s, "UNRECORDED_STEPS = {unrecorded}  # settle + transient");
    let _ = writeln!(
        s,
        "FRAME_STRIDE = {stride}  # steps between frames ({} s)",
        py(scene.frame_interval())
    );
    let _ = writeln!(
        s,
        "SAMPLE_INTERVALS = {}  # frames recorded: one more than this",
        scene.steps_for(scene.time.sample) / stride
    );
    let _ = writeln!(s, "FRAMES_FILE = \"{FRAMES_FILE}\"");
}
