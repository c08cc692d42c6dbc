//! The emitted scripts: the committed copies in yade_scripts/ are the golden files (no
//! snapshot duplicates them), refusals, periodic and plate-frame data.

use super::{preset, script_of};
use bilayer::codes::yade::{self, emit};
use bilayer::scene::{placement, NormalForceSetting};
use std::path::PathBuf;

/// Set to regenerate the golden files, `yade_scripts/` with `liggghts_inputs/`.
const REGENERATE: &str = crate::support::UPDATE_GOLDEN;

#[test]
fn committed_yade_scripts_match_the_generator() {
    let dir = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("yade_scripts");
    for (name, scene) in crate::support::golden_scenes() {
        let script = script_of(&scene);
        if std::env::var_os(REGENERATE).is_some() {
            yade::write_script(&dir, &script).unwrap();
        }
        let path = dir.join(script.main_file());
        let committed = std::fs::read_to_string(&path).unwrap_or_default();
        assert!(
            committed == script.main_text(),
            "{} differs from what the generator emits for preset {name}; regenerate with \
             `{REGENERATE}=1 cargo test --test main committed_`",
            path.display()
        );
    }
}

#[test]
fn attractive_normal_force_is_refused() {
    let mut scene = preset("s46");
    scene.contact.normal_force = NormalForceSetting::Attractive;
    let err = emit(&scene, &placement::place(&scene, 0))
        .unwrap_err()
        .to_string();
    assert!(
        err.contains("always clips") && err.contains("clipped"),
        "{err}"
    );
}

#[test]
fn placement_of_another_scene_is_refused() {
    let (s46, s52) = (preset("s46"), preset("s52"));
    let err = emit(&s46, &placement::place(&s52, 0))
        .unwrap_err()
        .to_string();
    assert!(err.contains("52 lower spheres"), "{err}");
}

#[test]
fn sphere_starting_above_the_side_wall_is_refused() {
    let scene = preset("s46");
    let mut p = placement::place(&scene, 0);
    p.positions[0][2] = 0.05;
    let err = emit(&scene, &p).unwrap_err().to_string();
    assert!(err.contains("above the side wall"), "{err}");
}

#[test]
fn periodic_script_uses_a_facet_plate_and_shifts_z_into_the_cell() {
    let text = script_of(&preset("ph")).main_text().to_string();
    assert!(
        text.contains("PERIODIC = (0.0256, 0.02217025033688163)"),
        "periods"
    );
    assert!(text.contains("Z_OFFSET = 0.1"), "z offset");
    assert!(text.contains("CELL_RADIUS = None"), "no side wall");
    let fz = script_of(&preset("fz")).main_text().to_string();
    assert!(fz.contains("FROZEN = True"), "frozen layer");
}

#[test]
fn plate_frame_scene_records_plate_relative_z_and_starts_at_rest_on_the_plate() {
    let mut scene = preset("s46");
    scene.drive.frame = bilayer::scene::Frame::Plate;
    let text = script_of(&scene).main_text().to_string();
    let v0 = scene.drive.amplitude(scene.gravity) * scene.drive.omega();
    assert!(text.contains("PLATE_FRAME = True"), "plate frame flag");
    assert!(
        text.contains(&format!("INITIAL_VZ = {v0:?}")),
        "initial vz {v0:?}"
    );
}

/// `contact.rotation = false` blocks the rotations of every mobile sphere (and only the
/// mobile ones: a frozen sphere keeps YADE's `fixed`), and changes nothing else: the script is
/// the default one with the constant and the two blocking lines added.
#[test]
fn non_rotating_scene_blocks_the_rotations_of_the_mobile_spheres_only() {
    for name in ["s46", "fz"] {
        let default = script_of(&preset(name));
        let mut scene = preset(name);
        scene.contact.rotation = false;
        let blocked = script_of(&scene);
        let text = blocked.main_text();
        let blocking = "        if not (lower and FROZEN):\n            \
                        body.state.blockedDOFs = BLOCKED_ROTATIONS\n";
        assert_eq!(text.matches(blocking).count(), 1, "{text}");
        assert!(
            text.contains("\nBLOCKED_ROTATIONS = \"XYZ\"  # contact.rotation = false"),
            "{text}"
        );
        assert!(!default.main_text().contains("blockedDOFs"));
        let header_line = text
            .lines()
            .find(|l| l.starts_with("BLOCKED_ROTATIONS"))
            .unwrap();
        // Removing what was added (and the scene hash, which names the scene) gives the
        // default script back.
        let stripped = text
            .replacen(blocking, "", 1)
            .replacen(&format!("{header_line}\n"), "", 1)
            .replacen(&scene.hash_hex(), &preset(name).hash_hex(), 1);
        assert_eq!(stripped, default.main_text(), "{name}");
    }
}
