//! A changed scene or generator without regenerated references fails here, with the command
//! that regenerates them.

use super::{root, CODES};
use bilayer::reference::{check, default_size, load, reference_dir, PRESETS};

#[test]
fn stored_references_match_current_scenes_and_generators() {
    let mut problems = Vec::new();
    for scene in PRESETS {
        for code in CODES {
            let dir = reference_dir(&root(), scene, code).unwrap();
            match load(&dir) {
                Ok(stored) => {
                    if let Err(drift) = check(&stored, scene, code) {
                        problems.push(drift.to_string());
                    }
                }
                Err(e) => {
                    let size = default_size(scene, code);
                    problems.push(format!(
                        "{e}; make it with `cargo run --release -- reference regenerate --scene {scene} --code {} --duration {} --runs {}`",
                        code.name(),
                        size.sample_s,
                        size.runs
                    ));
                }
            }
        }
    }
    assert!(
        problems.is_empty(),
        "stale or missing references:\n{}",
        problems.join("\n")
    );
}

#[test]
fn stored_provenance_records_code_version_and_durations() {
    for scene in PRESETS {
        for code in CODES {
            let Ok(stored) = load(&reference_dir(&root(), scene, code).unwrap()) else {
                continue;
            };
            let p = &stored.provenance;
            assert_eq!(p.code, code.name());
            assert!(
                p.code_version.is_some(),
                "{}: no code version",
                stored.dir.display()
            );
            assert!(p.sample_s > 0.0 && p.runs as usize == p.run_wall_seconds.len());
            assert_eq!(p.inputs_sha256.is_some(), code.name() != "native");
            assert!(
                !stored.estimates.is_empty(),
                "{}: no camera groups",
                stored.dir.display()
            );
        }
    }
}

#[test]
fn a_changed_generator_or_scene_is_reported_with_the_regeneration_command() {
    let dir = reference_dir(&root(), "s46", bilayer::codes::Code::Liggghts).unwrap();
    let stored = load(&dir).unwrap_or_else(|e| panic!("{e}"));
    let mut changed_deck = stored.clone();
    changed_deck.provenance.inputs_sha256 = Some("0".repeat(64));
    let msg = check(&changed_deck, "s46", bilayer::codes::Code::Liggghts)
        .unwrap_err()
        .to_string();
    assert!(
        msg.contains("input generated for s46 changed")
            && msg.contains("reference regenerate --scene s46 --code liggghts"),
        "{msg}"
    );
    let mut changed_scene = stored;
    changed_scene.provenance.scene_sha256 = "f".repeat(64);
    let msg = check(&changed_scene, "s46", bilayer::codes::Code::Liggghts)
        .unwrap_err()
        .to_string();
    assert!(
        msg.contains("s46 scene changed") && msg.contains("--force"),
        "{msg}"
    );
}

/// A native reference made with another scheme than the scene runs now does not describe it,
/// even where the scene's text is unchanged: the plain-Verlet s46 reference (stepped, made
/// before closed-form free flight became the default; its scene has no free_flight line) is
/// refused against the s46 preset, naming both schemes and the regeneration command, and one
/// that keeps no run records cannot show its scheme and is refused too. The stored s46
/// reference (closed form) checks.
#[test]
fn a_native_reference_of_another_scheme_is_reported_with_the_regeneration_command() {
    use bilayer::codes::Code;
    let stored = load(&root().join("equivalence/s46-stepped/native")).unwrap();
    let msg = check(&stored, "s46", Code::Native).unwrap_err().to_string();
    assert!(
        msg.contains("made with the native scheme velocity_verlet,")
            && msg.contains("now runs velocity_verlet+closed_form")
            && msg.contains("reference regenerate --scene s46 --code native"),
        "{msg}"
    );
    let mut unrecorded = stored;
    unrecorded.provenance.run_records.clear();
    let msg = check(&unrecorded, "s46", Code::Native)
        .unwrap_err()
        .to_string();
    assert!(msg.contains("native scheme none recorded"), "{msg}");
    let current = load(&reference_dir(&root(), "s46", Code::Native).unwrap()).unwrap();
    check(&current, "s46", Code::Native).unwrap();
}
