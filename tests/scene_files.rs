//! Presets load, validate and place their spheres; bad scenes are refused naming the field.

use bilayer::scene::{placement, presets, Scene};

#[test]
fn every_preset_loads_and_places_without_overlap() {
    for name in presets::NAMES {
        let scene = presets::load(name).unwrap();
        let p = placement::place(&scene, 0);
        assert_eq!(p.positions.len(), scene.lower_count() + 1, "{name}");
        let r = scene.species.lower.radius();
        for i in 0..p.n_lower {
            for j in 0..i {
                let (a, b) = (p.positions[i], p.positions[j]);
                let (dx, dy) = placement::horizontal_separation(&scene, a[0] - b[0], a[1] - b[1]);
                let d = (dx * dx + dy * dy + (a[2] - b[2]).powi(2)).sqrt();
                assert!(
                    d >= 2.0 * r * (1.0 - 1e-9),
                    "{name}: spheres {i},{j} overlap, d = {d}"
                );
            }
        }
    }
}

/// The s46 preset's TOML with one line replaced.
fn s46_with(from: &str, to: &str) -> String {
    let text = presets::text("s46").unwrap();
    assert!(text.contains(from), "preset has no line {from}");
    text.replacen(from, to, 1)
}

/// The error message of a scene text that must be refused.
fn refusal(text: &str) -> String {
    match bilayer::valid::ValidScene::from_toml_str(text, "test.toml") {
        Ok(_) => panic!("scene was accepted"),
        Err(e) => e.to_string(),
    }
}

#[test]
fn bad_scenes_are_refused_naming_the_field() {
    let cases = [
        (
            "lower_lower = { restitution = 0.3",
            "lower_lower = { restitution = 1.3",
            "contact.lower_lower.restitution",
        ),
        (
            "lower_lower = { restitution = 0.3",
            "lower_lower = { restitution = 0.0",
            "(0, 1]",
        ),
        (
            "diameter = 0.0032",
            "diameter = -0.0032",
            "species.lower.diameter",
        ),
        (
            "density = 1410.0",
            "density = 0.0",
            "species.tracer.density",
        ),
        ("count = 46", "count = 60", "at most 57 fit by area"),
        (
            "diameter = 0.00476",
            "diameter = 0.03",
            "does not fit in a cell",
        ),
        (
            "steps_per_collision = 25.0",
            "steps_per_collision = 1.0",
            "largest allowed dt",
        ),
        (
            "fps = 955.0",
            "fps = 955.0\nframerate = 1000.0",
            "unknown field `framerate`",
        ),
        ("radius = 0.0127", "radius = \"big\"", "geometry"),
        ("sample = 30.0", "sample = 0.0", "time.sample"),
    ];
    for (from, to, expected) in cases {
        let message = refusal(&s46_with(from, to));
        assert!(
            message.contains(expected),
            "{to}: message {message:?} lacks {expected:?}"
        );
    }
}

#[test]
fn a_time_step_beyond_the_stability_limit_names_the_largest_allowed() {
    let message = refusal(&s46_with(
        "steps_per_collision = 25.0",
        "steps_per_collision = 1.5",
    ));
    assert!(
        message.contains("stability limit") && message.contains("steps_per_collision >="),
        "{message}"
    );
}

#[test]
fn an_unknown_scene_lists_the_presets() {
    let message = bilayer::valid::ValidScene::load("s64")
        .unwrap_err()
        .to_string();
    for name in presets::NAMES {
        assert!(message.contains(name), "{message}");
    }
}

#[test]
fn a_malformed_file_names_the_line() {
    let message = refusal("name = \"x\"\nseed = [\n");
    assert!(
        message.contains("test.toml") && message.contains("line"),
        "{message}"
    );
}

/// Runs of a deterministic lattice still start differently: the tracer's position is drawn
/// per run (run 0 keeps it above the centre, as the committed decks show).
#[test]
fn ensemble_members_of_a_lattice_scene_start_differently() {
    let scene = presets::load("ph").unwrap();
    let starts: Vec<_> = (0..4).map(|k| placement::place(&scene, k)).collect();
    for a in 0..4 {
        for b in 0..a {
            assert_ne!(
                starts[a].positions, starts[b].positions,
                "runs {a} and {b} start alike"
            );
        }
    }
}

/// Every preset, and a periodic scene with every optional field set: the self-documenting
/// TOML of `bilayer scene show` parses back to the same scene (same hash).
#[test]
fn documented_toml_parses_back_to_the_same_scene() {
    let mut scenes: Vec<Scene> = presets::NAMES
        .iter()
        .map(|name| presets::load(name).unwrap())
        .collect();
    let mut other = presets::load("s46").unwrap();
    other.contact.max_overlap_ratio = Some(0.05);
    other.contact.coulomb_test = bilayer::scene::CoulombTest::TotalForce;
    other.contact.rotation = false;
    other.time.integrator = bilayer::scene::Integrator::OnsetResolved;
    other.time.dt = Some(8e-7);
    other.time.steps_per_collision = None;
    other.drive.phase = 0.5;
    other.drive.frame = bilayer::scene::Frame::Plate;
    let mut sliding = other.clone();
    sliding.contact.coulomb_test = bilayer::scene::CoulombTest::default();
    sliding.contact.tangential_law = bilayer::scene::TangentialLawKind::Sliding;
    scenes.push(other);
    scenes.push(sliding);
    for scene in scenes {
        let text = scene.documented_toml();
        let back = bilayer::valid::ValidScene::from_toml_str(&text, "documented")
            .unwrap_or_else(|e| panic!("{}: {e}\n{text}", scene.name));
        assert_eq!(*back, scene, "{}:\n{text}", scene.name);
        assert_eq!(back.hash_hex(), scene.hash_hex(), "{}", scene.name);
        assert_eq!(scene.undocumented_fields(), Vec::<String>::new());
    }
}

/// Defaulted fields are printed with their default, absent optional ones commented out, and
/// every value line has a comment above it.
#[test]
fn documented_toml_states_defaults_and_comments_every_field() {
    let text = presets::load("s46").unwrap().documented_toml();
    for line in [
        "integrator = \"velocity_verlet\"",
        "coulomb_test = \"elastic_part\"",
        "tangential_law = \"spring_history\"",
        "rotation = true",
        "# max_overlap_ratio = 0.02",
        "# dt = 1e-6",
        "height_factor = 0.93",
        "phase = 0.0",
        "frozen = false",
    ] {
        assert!(
            text.lines().any(|l| l == line),
            "no line {line:?} in\n{text}"
        );
    }
    let lines: Vec<&str> = text.lines().collect();
    for (k, line) in lines.iter().enumerate() {
        if !line.starts_with('#') && !line.is_empty() {
            assert!(
                k > 0 && lines[k - 1].starts_with('#'),
                "line {k} `{line}` has no comment above it"
            );
        }
    }
    insta::assert_snapshot!("s46_scene_show", text);
}
