//! Scene + placement -> LIGGGHTS deck (pure text; nothing is run here).
//!
//! The deck simulates the rigid vibrated cell exactly in the plate's frame: the plate
//! (z = 0), the side wall and the virtual floor are static primitive walls, and gravity is
//! g_eff(t) = g - A w^2 sin(w t + phase) (LIGGGHTS 3.8.0 cannot move a primitive wall). x, y,
//! vx, vy are those of the lab frame; z and vz are plate-relative, and the run step converts
//! them back for a lab-frame scene.
//!
//! A rigid-dimer layer (`lower_layer.body = "rigid_dimer"`) is written as `fix rigid
//! molecule` bodies of two atoms each, placed exactly by the data file ([`rigid_dimers`]).

use super::materials::{self, number, FLOOR, LOWER, PLATE, SIDE_WALL, TRACER, TYPE_COUNT};
use super::LIGGGHTS;
use crate::codes::error::CodeError;
use crate::contact::ContactTable;
use crate::scene::placement::Placement;
use crate::scene::{Frame, Geometry, LowerBody, Scene};
use std::fmt::Write as _;
use std::path::Path;

/// The input script of a scene deck.
pub const DECK_INPUT: &str = "in.bilayer";
/// The data file holding the initial positions.
pub const DATA_FILE: &str = "atoms.data";
/// The dump the sample phase writes.
pub const DUMP_FILE: &str = "dump.bilayer";

/// A LIGGGHTS deck: files (name, text) to write into one directory.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Deck {
    /// (file name, file text), the input script first.
    pub files: Vec<(String, String)>,
}

impl Deck {
    /// The text of file `name`, if the deck has it.
    pub fn file(&self, name: &str) -> Option<&str> {
        self.files
            .iter()
            .find(|(n, _)| n == name)
            .map(|(_, t)| t.as_str())
    }
}

/// Writes every file of `deck` into `dir` (created if missing; not a link), each atomically:
/// written to a temporary file in `dir`, then renamed over the target (a symbolic link there
/// is refused, naming it).
pub fn write_deck(dir: &Path, deck: &Deck) -> Result<(), CodeError> {
    crate::codes::shared::write_inputs(dir, &deck.files)
}

/// Largest N LIGGGHTS 3.8 accepts in `run N` and as a dump or thermo interval, 2^31 - 1
/// (beyond it: "ERROR: Invalid run command N value"). Longer phases are written as several
/// `run` commands of whole frames; the dump then writes every frame exactly once.
pub const MAX_RUN_STEPS: u64 = i32::MAX as u64;

/// Refuses scenes whose physics LIGGGHTS 3.8 cannot express: a native-only scheme
/// (`time.integrator`), a polygonal side wall (`geometry.side_faces`), a strict Coulomb test on the total tangential force (`tangential
/// history` tests the elastic part only), or a frame interval beyond [`MAX_RUN_STEPS`] steps.
pub fn check_supported(scene: &Scene) -> Result<(), CodeError> {
    LIGGGHTS.check_integrator(scene)?;
    LIGGGHTS.check_bodies(scene)?;
    if scene.contact.coulomb_test != crate::scene::CoulombTest::ElasticPart {
        return Err(LIGGGHTS.unsupported(
            "contact.coulomb_test = \"total_force\": LIGGGHTS's tangential history model tests \
             Coulomb on the elastic shear force only; use \"elastic_part\""
                .to_string(),
        ));
    }
    if let Some(faces) = scene.side_faces() {
        return Err(LIGGGHTS.unsupported(format!(
            "geometry.side_faces = {faces}: this deck's side wall is the exact cylinder of a \
             primitive zcylinder wall; leave side_faces out (native and YADE run polygonal walls)"
        )));
    }
    super::materials::liggghts_tangential(scene.contact.tangential_law)
        .map_err(|m| LIGGGHTS.unsupported(m))?;
    if scene.frame_stride() > MAX_RUN_STEPS {
        return Err(LIGGGHTS.unsupported(format!(
            "sampling.fps: a frame every {} steps; LIGGGHTS's dump interval is at most {} steps",
            scene.frame_stride(),
            MAX_RUN_STEPS
        )));
    }
    Ok(())
}

/// The deck of `scene` started from `placement` (lab frame at t = 0, plate mean at z = 0).
pub fn emit(scene: &Scene, placement: &Placement) -> Deck {
    Deck {
        files: vec![
            (DECK_INPUT.to_string(), input_script(scene, placement)),
            (DATA_FILE.to_string(), data_file(scene, placement)),
        ],
    }
}

/// Plate height z_p(t) = A sin(w t + phase) (m) and velocity (m/s) at time `t` (s).
pub fn plate_motion(scene: &Scene, t: f64) -> (f64, f64) {
    let (a, w, phase) = (
        scene.drive.amplitude(scene.gravity),
        scene.drive.omega(),
        scene.drive.phase,
    );
    (a * (w * t + phase).sin(), a * w * (w * t + phase).cos())
}

fn input_script(scene: &Scene, placement: &Placement) -> String {
    let table = ContactTable::from_scene(scene).expect("a validated scene has a contact table");
    let mut s = String::new();
    header(&mut s, scene);
    setup(&mut s, scene);
    contacts(&mut s, scene, &table);
    forces_and_walls(&mut s, scene, &table);
    phases(&mut s, scene, placement.positions.len());
    s
}

fn header(s: &mut String, scene: &Scene) {
    let frame = match scene.drive.frame {
        Frame::Lab => "lab: the run converts z, vz back (z + z_p(t), vz + v_p(t))",
        Frame::Plate => "plate: z, vz are reported as they are",
    };
    let _ = write!(
        s,
        "# LIGGGHTS 3.8.0 deck for scene {name}, written by bilayer\n\
         # scene sha256 {hash}\n\
         # Plate frame: plate, side wall and virtual floor are static; gravity is\n\
         # g_eff(t) = g - A w^2 sin(w t + phase). x, y, vx, vy are those of the lab frame;\n\
         # z and vz are relative to the plate. The scene's frame is {frame}.\n\
         # SI units throughout.\n",
        name = crate::codes::comment_safe(&scene.name),
        hash = scene.hash_hex(),
    );
}

fn setup(s: &mut String, scene: &Scene) {
    let boundary = match scene.geometry {
        Geometry::Circular { .. } => "f f fm",
        Geometry::Periodic { .. } => "p p fm",
    };
    let skin = 0.1 * scene.species.lower.diameter;
    let style = if rigid_dimers(scene) {
        "hybrid granular molecular"
    } else {
        "granular"
    };
    let _ = writeln!(s, "\natom_style {style}\natom_modify map array");
    let _ = writeln!(
        s,
        "boundary {boundary}\nnewton off\ncommunicate single vel yes\nunits si"
    );
    let _ = writeln!(s, "read_data {DATA_FILE}");
    let _ = writeln!(s, "neighbor {} bin\nneigh_modify delay 0", number(skin));
    let _ = writeln!(s, "group lower type {LOWER}\ngroup tracer type {TRACER}");
    if scene.lower_layer.frozen {
        let _ = writeln!(
            s,
            "# frozen lower layer: fixed in the plate frame, never integrated"
        );
        let _ = writeln!(s, "group mobile type {TRACER}");
        let _ = writeln!(s, "neigh_modify exclude group lower lower");
    } else {
        let _ = writeln!(s, "group mobile type {LOWER} {TRACER}");
    }
    if rigid_dimers(scene) {
        let _ = writeln!(
            s,
            "# rigid dimers: lower spheres 2k + 1, 2k + 2 are molecule k + 1, one fix rigid body;\n\
             # no pair is computed between the two spheres of a body"
        );
        let _ = writeln!(s, "neigh_modify exclude molecule lower");
    }
}

/// Whether the lower layer is of rigid dimers (`lower_layer.body = "rigid_dimer"`): each is
/// a LAMMPS `fix rigid molecule` body of two atoms, its mass and inertia summed from the
/// atoms' (their own 2/5 m r^2 included), integrated by fix rigid's velocity Verlet with a
/// Richardson-iterated quaternion (docs/dimers.md 1.1: it rolls and slides as the closed forms
/// say, and converges on the tilted-landing reference as dt falls).
fn rigid_dimers(scene: &Scene) -> bool {
    match scene.lower_layer.body {
        None => false,
        Some(LowerBody::RigidDimer { .. }) => true,
        // Refused by check_supported: never written.
        Some(LowerBody::LooseDimer { .. }) => false,
    }
}

fn contacts(s: &mut String, scene: &Scene, table: &ContactTable) {
    let _ = writeln!(
        s,
        "\n# Contact parameters per type pair, derived by bilayer's ContactTable."
    );
    let _ = writeln!(
        s,
        "# Types: {LOWER} lower sphere, {TRACER} tracer, {PLATE} plate, {SIDE_WALL} side wall, \
         {FLOOR} virtual floor; 0 = never in contact."
    );
    for (i, property) in materials::PROPERTIES.iter().enumerate() {
        let _ = writeln!(s, "# {}", property.meaning);
        let line = materials::matrix_line(&format!("m{}", i + 1), property, TYPE_COUNT, |a, b| {
            materials::pair_of_types(a, b).map(|k| table.get(k))
        });
        let _ = writeln!(s, "{line}");
    }
    let (model, options) =
        materials::model_options(scene.contact.normal_force, scene.contact.tangential_law);
    let _ = writeln!(s, "pair_style gran {model} {options}\npair_coeff * *");
    let _ = writeln!(s, "timestep {}", number(scene.dt()));
}

fn forces_and_walls(s: &mut String, scene: &Scene, table: &ContactTable) {
    let (a, w) = (scene.drive.amplitude(scene.gravity), scene.drive.omega());
    let _ = writeln!(
        s,
        "\n# g_eff(t) = g - A w^2 sin(w t + phase), A = {}",
        number(a)
    );
    let _ = writeln!(
        s,
        "variable geff equal {}-{}*sin({}*time+{})",
        number(scene.gravity),
        number(a * w * w),
        number(w),
        number(scene.drive.phase)
    );
    let _ = writeln!(s, "fix gravity mobile gravity v_geff vector 0 0 -1");
    let (model, options) = materials::model_options(table.setting, scene.contact.tangential_law);
    let wall = |s: &mut String, id: &str, group: &str, ty: usize, shape: String| {
        let _ = writeln!(
            s,
            "fix {id} {group} wall/gran {model} primitive type {ty} {shape} {options}"
        );
    };
    wall(s, "plate", "mobile", PLATE, "zplane 0.0".to_string());
    if let Geometry::Circular { radius, .. } = scene.geometry {
        wall(
            s,
            "side",
            "mobile",
            SIDE_WALL,
            format!("zcylinder {} 0.0 0.0", number(radius)),
        );
    }
    if scene.virtual_floor.enabled {
        let _ = writeln!(s, "# virtual floor: acts on the tracer only");
        wall(
            s,
            "floor",
            "tracer",
            FLOOR,
            format!("zplane {}", number(scene.floor_offset())),
        );
    }
    if rigid_dimers(scene) {
        let _ = writeln!(s, "{}", integrate_fix("tracer", scene.contact.rotation));
        let _ = writeln!(s, "fix dimers lower rigid molecule");
    } else {
        let _ = writeln!(s, "{}", integrate_fix("mobile", scene.contact.rotation));
    }
}

/// The integration fix of group `group`: `nve/sphere` (velocity Verlet of position, velocity
/// and angular velocity) when the spheres rotate; `nve` (position and velocity only: omega
/// keeps its initial zero and the torque is never integrated) when `contact.rotation` is
/// false. LIGGGHTS-PUBLIC doc/fix_nve_sphere: "This fix differs from the fix nve command,
/// which assumes point particles and only updates their position and velocity."
pub fn integrate_fix(group: &str, rotation: bool) -> String {
    if rotation {
        format!("fix integrate {group} nve/sphere")
    } else {
        format!(
            "# contact.rotation = false: positions and velocities only, omega stays 0\n\
             fix integrate {group} nve"
        )
    }
}

fn phases(s: &mut String, scene: &Scene, n_atoms: usize) {
    let unrecorded = scene.steps_for(scene.time.settle) + scene.steps_for(scene.time.transient);
    let sample = scene.steps_for(scene.time.sample);
    let stride = scene.frame_stride();
    let _ = writeln!(
        s,
        "\nthermo {}",
        stride.saturating_mul(100).min(MAX_RUN_STEPS)
    );
    if unrecorded > 0 {
        let _ = writeln!(s, "# settle + transient, not recorded");
        run_commands(s, unrecorded, stride);
    }
    let _ = writeln!(
        s,
        "# sample: a frame every {stride} steps ({} s), {} frames of {n_atoms} atoms",
        number(scene.frame_interval()),
        sample / stride + 1
    );
    let _ = writeln!(
        s,
        "dump frames all custom {stride} {DUMP_FILE} id type x y z vx vy vz"
    );
    let _ = writeln!(
        s,
        "dump_modify frames sort id format \"%d %d %.17g %.17g %.17g %.17g %.17g %.17g\""
    );
    run_commands(s, sample, stride);
}

/// `run` commands for `steps` steps (a multiple of `stride`), each at most
/// [`MAX_RUN_STEPS`] and a whole number of frames.
fn run_commands(s: &mut String, steps: u64, stride: u64) {
    let chunk = (MAX_RUN_STEPS / stride.max(1)) * stride.max(1);
    let mut left = steps;
    while chunk > 0 && left > chunk {
        let _ = writeln!(s, "run {chunk}");
        left -= chunk;
    }
    let _ = writeln!(s, "run {left}");
}

fn data_file(scene: &Scene, placement: &Placement) -> String {
    let (z_p, v_p) = plate_motion(scene, 0.0);
    // A lab-frame scene starts at rest in the lab: in the plate frame that is vz = -v_p(0).
    let vz_mobile = match scene.drive.frame {
        Frame::Lab => -v_p,
        Frame::Plate => 0.0,
    };
    let (lo, hi) = box_bounds(scene, placement, z_p);
    // The first line is the data file's title (read_data skips it); a line break in it would
    // start header lines of its own, so the name is written comment-safe here too.
    let mut s = format!(
        "LIGGGHTS data file of scene {}, written by bilayer\n\n",
        crate::codes::comment_safe(&scene.name)
    );
    let _ = writeln!(
        s,
        "{} atoms\n{TYPE_COUNT} atom types\n",
        placement.positions.len()
    );
    for (axis, name) in ["x", "y", "z"].iter().enumerate() {
        let _ = writeln!(
            s,
            "{} {} {name}lo {name}hi",
            number(lo[axis]),
            number(hi[axis])
        );
    }
    let _ = writeln!(s, "\nAtoms\n");
    for (i, p) in placement.positions.iter().enumerate() {
        let lower = i < placement.n_lower;
        let (ty, species) = if lower {
            (LOWER, &scene.species.lower)
        } else {
            (TRACER, &scene.species.tracer)
        };
        let (id, sphere) = (
            i + 1,
            number(species.diameter) + " " + &number(species.density),
        );
        let centre = format!("{} {} {}", number(p[0]), number(p[1]), number(p[2] - z_p));
        if rigid_dimers(scene) {
            // atom_style hybrid granular molecular: id type x y z, then each sub-style's
            // fields (diameter density; the molecule: dimer k + 1 for lower spheres 2k and
            // 2k + 1, 0, no body, for the tracer).
            let molecule = if lower { i / 2 + 1 } else { 0 };
            let _ = writeln!(s, "{id} {ty} {centre} {sphere} {molecule}");
        } else {
            // atom_style granular: id type diameter density x y z.
            let _ = writeln!(s, "{id} {ty} {sphere} {centre}");
        }
    }
    let _ = writeln!(s, "\nVelocities\n");
    for i in 0..placement.positions.len() {
        let frozen = i < placement.n_lower && scene.lower_layer.frozen;
        let vz = if frozen { 0.0 } else { vz_mobile };
        let _ = writeln!(s, "{} 0 0 {} 0 0 0", i + 1, number(vz));
    }
    s
}

/// Box corners (m, plate frame): the cell plus a margin of one lower diameter horizontally;
/// z from half a lower diameter under the plate to a tracer diameter over the highest sphere
/// (the upper bound then grows with the particles: `fm`).
fn box_bounds(scene: &Scene, placement: &Placement, z_p: f64) -> ([f64; 3], [f64; 3]) {
    let margin = scene.species.lower.diameter;
    let top = placement
        .positions
        .iter()
        .map(|p| p[2] - z_p)
        .fold(0.0, f64::max);
    let z_lo = -0.5 * scene.species.lower.diameter;
    let z_hi = top + scene.species.tracer.diameter;
    match scene.geometry {
        Geometry::Circular { radius, .. } => (
            [-radius - margin, -radius - margin, z_lo],
            [radius + margin, radius + margin, z_hi],
        ),
        Geometry::Periodic { lx, ly } => ([0.0, 0.0, z_lo], [lx, ly, z_hi]),
    }
}
