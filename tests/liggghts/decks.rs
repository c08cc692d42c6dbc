//! The emitted decks: the committed copies in liggghts_inputs/ are the golden files (no
//! snapshot duplicates them), and the facts each deck must state.

use bilayer::codes::liggghts::{emit, write_deck, Deck, DATA_FILE, DECK_INPUT};
use bilayer::contact::{ContactTable, PairKind};
use bilayer::scene::{placement, presets, Scene};
use std::path::PathBuf;

use crate::support::UPDATE_GOLDEN;
const REGENERATE: &str = "BILAYER_UPDATE_GOLDEN=1 cargo test --test main committed_";

fn deck_of(name: &str) -> (Scene, Deck) {
    let scene = presets::load(name).unwrap();
    let deck = emit(&scene, &placement::place(&scene, 0));
    (scene, deck)
}

fn inputs_dir(name: &str) -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join("liggghts_inputs")
        .join(name)
}

fn script(deck: &Deck) -> &str {
    deck.file(DECK_INPUT).unwrap()
}

/// The values of a `fix ... property/global NAME peratomtypepair N v11 v12 ...` line.
fn matrix(deck: &Deck, property: &str) -> Vec<f64> {
    let key = format!(" {property} peratomtypepair ");
    let line = script(deck)
        .lines()
        .find(|l| l.contains(&key))
        .unwrap_or_else(|| panic!("no {property} matrix"));
    let mut words = line.split(&key).nth(1).unwrap().split_whitespace();
    let n: usize = words.next().unwrap().parse().unwrap();
    let values: Vec<f64> = words.map(|w| w.parse().unwrap()).collect();
    assert_eq!(values.len(), n * n, "{line}");
    values
}

#[test]
fn committed_decks_match_generator() {
    let update = std::env::var_os(UPDATE_GOLDEN).is_some();
    for (name, scene) in crate::support::golden_scenes() {
        let deck = emit(&scene, &placement::place(&scene, 0));
        let dir = inputs_dir(&name);
        if update {
            write_deck(&dir, &deck).unwrap();
            continue;
        }
        for (file, text) in &deck.files {
            let path = dir.join(file);
            let committed = std::fs::read_to_string(&path).unwrap_or_default();
            assert!(
                committed == *text,
                "{} differs from what the generator writes now; regenerate with `{REGENERATE}`",
                path.display()
            );
        }
    }
}

#[test]
fn contact_matrices_carry_the_contact_table() {
    let (scene, deck) = deck_of("s46");
    let table = ContactTable::from_scene(&scene).unwrap();
    // (type a, type b) -> kind, types 1 lower, 2 tracer, 3 plate, 4 side wall, 5 floor.
    let pairs = [
        (1, 1, PairKind::LowerLower),
        (1, 2, PairKind::LowerTracer),
        (1, 3, PairKind::LowerPlate),
        (2, 3, PairKind::TracerPlate),
        (1, 4, PairKind::LowerWall),
        (2, 4, PairKind::TracerWall),
        (2, 5, PairKind::TracerFloor),
    ];
    let kn = matrix(&deck, "kn");
    let gt = matrix(&deck, "gammat_abs");
    let mu = matrix(&deck, "coefficientFriction");
    for (a, b, kind) in pairs {
        let p = table.get(kind);
        for (i, j) in [(a, b), (b, a)] {
            let at = (i - 1) * 5 + (j - 1);
            assert_eq!(kn[at], p.kn, "kn of {kind:?}");
            assert_eq!(gt[at], p.gamma_t, "gammat_abs of {kind:?}");
            assert_eq!(mu[at], p.mu, "coefficientFriction of {kind:?}");
        }
    }
    assert_eq!(kn[2 * 5 + 3], 0.0, "plate with side wall never touch");
    assert_eq!(
        kn[4], 0.0,
        "lower sphere never touches the tracer-only floor"
    );
}

#[test]
fn circular_deck_has_plate_side_wall_and_tracer_floor() {
    let (scene, deck) = deck_of("s46");
    let text = script(&deck);
    assert!(text.contains("boundary f f fm"), "{text}");
    assert!(text.contains("primitive type 3 zplane 0.0 absolute_damping on limitForce on"));
    let side = format!("zcylinder {:e} 0.0 0.0", scene.cell_radius().unwrap());
    assert!(text.contains(&side), "no `{side}`");
    let floor = "fix floor tracer wall/gran";
    let at = format!("zplane {:e}", scene.floor_offset());
    assert!(
        text.lines()
            .any(|l| l.starts_with(floor) && l.contains(&at)),
        "no tracer-only floor at {at}"
    );
    assert!(text.contains("fix integrate mobile nve/sphere"));
    assert!(text.contains("group mobile type 1 2"));
}

#[test]
fn periodic_frozen_deck_integrates_only_the_tracer() {
    let (scene, deck) = deck_of("fz");
    let text = script(&deck);
    assert!(text.contains("boundary p p fm"), "{text}");
    assert!(!text.contains("zcylinder"));
    assert!(text.contains("group mobile type 2\n"));
    assert!(text.contains("neigh_modify exclude group lower lower"));
    let data = deck.file(DATA_FILE).unwrap();
    let (lx, ly) = scene.periods().unwrap();
    assert!(data.contains(&format!("0e0 {lx:e} xlo xhi")), "{data}");
    assert!(data.contains(&format!("0e0 {ly:e} ylo yhi")), "{data}");
    // Frozen spheres are at rest in the plate frame; the tracer starts at rest in the lab.
    let velocities: Vec<&str> = data
        .split("Velocities\n\n")
        .nth(1)
        .unwrap()
        .lines()
        .collect();
    let n = scene.lower_count();
    assert!(velocities[..n]
        .iter()
        .all(|l| l.ends_with(" 0 0 0e0 0 0 0")));
    let v_p = scene.drive.amplitude(scene.gravity) * scene.drive.omega();
    assert!(
        velocities[n].contains(&format!(" {:e} ", -v_p)),
        "{}",
        velocities[n]
    );
}

#[test]
fn deck_gives_time_step_phases_and_dump_stride() {
    let (scene, deck) = deck_of("s46");
    let text = script(&deck);
    assert!(text.contains(&format!("timestep {:e}\n", scene.dt())));
    let unrecorded = scene.steps_for(scene.time.settle) + scene.steps_for(scene.time.transient);
    let sample = scene.steps_for(scene.time.sample);
    let runs: Vec<&str> = text.lines().filter(|l| l.starts_with("run ")).collect();
    assert_eq!(runs, [format!("run {unrecorded}"), format!("run {sample}")]);
    let dump = format!("dump frames all custom {} ", scene.frame_stride());
    assert!(text.contains(&dump), "no `{dump}`");
    assert!(text.contains("id type x y z vx vy vz"));
}

#[test]
fn data_file_holds_the_placement_in_the_plate_frame() {
    let mut scene = presets::load("s46").unwrap();
    scene.drive.phase = 0.7; // the plate is off its mean position at t = 0
    let placed = placement::place(&scene, 0);
    let deck = emit(&scene, &placed);
    let data = deck.file(DATA_FILE).unwrap();
    let atoms = data.split("Atoms\n\n").nth(1).unwrap();
    let z_p = scene.drive.amplitude(scene.gravity) * 0.7f64.sin();
    for (line, p) in atoms.lines().zip(&placed.positions) {
        let f: Vec<f64> = line
            .split_whitespace()
            .map(|w| w.parse().unwrap())
            .collect();
        assert_eq!([f[4], f[5]], [p[0], p[1]], "{line}");
        assert!(
            (f[6] - (p[2] - z_p)).abs() < 1e-15,
            "{line}: z not plate-relative"
        );
    }
}

#[test]
fn write_deck_replaces_files_and_leaves_no_temporaries() {
    let dir = tempfile::tempdir().unwrap();
    let (_, deck) = deck_of("ph");
    std::fs::write(dir.path().join(DECK_INPUT), "stale").unwrap();
    write_deck(dir.path(), &deck).unwrap();
    let mut names: Vec<String> = std::fs::read_dir(dir.path())
        .unwrap()
        .map(|e| e.unwrap().file_name().into_string().unwrap())
        .collect();
    names.sort();
    assert_eq!(names, [DATA_FILE, DECK_INPUT]);
    let written = std::fs::read_to_string(dir.path().join(DECK_INPUT)).unwrap();
    assert_eq!(written, script(&deck));
}

/// `contact.rotation = false` integrates with `fix nve` (positions and velocities only) in
/// place of `nve/sphere`; nothing else in the deck changes but the scene hash.
#[test]
fn non_rotating_scene_integrates_with_fix_nve() {
    let (scene, default) = deck_of("s46");
    let mut still = scene.clone();
    still.contact.rotation = false;
    let deck = emit(&still, &placement::place(&still, 0));
    let text = script(&deck);
    assert!(text.contains("\nfix integrate mobile nve\n"), "{text}");
    assert!(!text.contains("nve/sphere"), "{text}");
    assert!(script(&default).contains("\nfix integrate mobile nve/sphere\n"));
    let back = text
        .replacen(
            "# contact.rotation = false: positions and velocities only, omega stays 0\nfix integrate mobile nve\n",
            "fix integrate mobile nve/sphere\n",
            1,
        )
        .replacen(&still.hash_hex(), &scene.hash_hex(), 1);
    assert_eq!(back, script(&default));
    assert_eq!(deck.file(DATA_FILE), default.file(DATA_FILE));
}
