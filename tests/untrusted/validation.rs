//! Scene validation: names and descriptions, every number finite and in range, step counts
//! bounded, the drive resolved by dt.

use super::refusal;
use bilayer::scene::{
    presets, Arrangement, Scene, SceneError, MAX_DESCRIPTION_LEN, MAX_NAME_LEN, MAX_STEPS,
    MIN_STEPS_PER_DRIVE_PERIOD,
};
use proptest::prelude::*;

fn s46() -> Scene {
    presets::load("s46").unwrap()
}

fn with_name(name: &str) -> Scene {
    let mut s = s46();
    s.name = name.to_string();
    s
}

fn with_description(text: &str) -> Scene {
    let mut s = s46();
    s.description = text.to_string();
    s
}

/// The rule the name refusal states.
const NAME_RULE: &str = "A-Z a-z 0-9 _ -";

#[test]
fn names_that_are_not_a_plain_word_are_refused_with_the_rule() {
    let long = "a".repeat(MAX_NAME_LEN + 1);
    for name in [
        "a\nshell touch X",
        "../../x",
        "",
        "a b",
        "x/y",
        "..",
        ".hidden",
        "-rf",
        "_x",
        "caf\u{e9}",
        "x\r",
        "x;rm",
        "x\"",
        "x\u{2028}y",
        long.as_str(),
    ] {
        let message = refusal(&with_name(name));
        assert!(
            message.contains("scene field `name`") && message.contains(NAME_RULE),
            "{name:?}: {message}"
        );
        assert!(
            !message.contains('\n'),
            "the refusal itself is one line: {message:?}"
        );
    }
}

#[test]
fn plain_names_are_accepted() {
    let longest = "z".repeat(MAX_NAME_LEN);
    for name in ["s46", "s46_tc1e-4", "A", "9-x_Y", longest.as_str()] {
        with_name(name)
            .validate()
            .unwrap_or_else(|e| panic!("{name:?}: {e}"));
    }
}

#[test]
fn descriptions_with_control_characters_or_line_separators_are_refused() {
    for text in [
        "one\nshell touch X",
        "carriage\rreturn",
        "tab\there",
        "\u{1b}[31mred",
        "nul\0",
        "del\u{7f}",
        "next line\u{85}",
        "line\u{2028}separator",
        "para\u{2029}graph",
        "right-to-left \u{202e}override",
        "isolate \u{2066}x\u{2069}",
        "zero\u{200b}width",
    ] {
        let message = refusal(&with_description(text));
        assert!(
            message.contains("scene field `description`") && message.contains("control"),
            "{text:?}: {message}"
        );
    }
    let long = "x".repeat(MAX_DESCRIPTION_LEN + 1);
    assert!(refusal(&with_description(&long)).contains("at most 200 characters"));
}

#[test]
fn descriptions_in_any_script_are_accepted() {
    for text in [
        "",
        "s46 with Gamma = 3 (sensitivity)",
        "\u{393} = 2, \u{3bc} = 0.3, r/R < 0.5",
        "Einzelkugel auf \u{fc}berdecktem Gitter",
    ] {
        with_description(text)
            .validate()
            .unwrap_or_else(|e| panic!("{text:?}: {e}"));
    }
}

fn name_char() -> impl Strategy<Value = char> {
    prop_oneof![
        proptest::char::range('a', 'z'),
        proptest::char::range('A', 'Z'),
        proptest::char::range('0', '9'),
        Just('_'),
        Just('-'),
    ]
}

fn any_char_biased() -> impl Strategy<Value = char> {
    prop_oneof![
        any::<char>(),
        Just('\n'),
        Just('\r'),
        Just('/'),
        Just('.'),
        Just(' '),
        Just('&'),
        Just('#'),
        Just('"'),
        Just('\u{2028}'),
    ]
}

proptest! {
    #[test]
    fn any_name_with_a_character_outside_the_set_is_refused(
        head in proptest::collection::vec(name_char(), 0..20),
        bad in any_char_biased().prop_filter("outside the set", |c| {
            !(c.is_ascii_alphanumeric() || *c == '_' || *c == '-')
        }),
        tail in proptest::collection::vec(name_char(), 0..20),
    ) {
        let name: String = head.iter().chain([bad].iter()).chain(tail.iter()).collect();
        let message = refusal(&with_name(&name));
        prop_assert!(message.contains(NAME_RULE), "{:?}: {}", name, message);
    }

    #[test]
    fn any_name_of_the_set_starting_with_a_letter_or_digit_is_accepted(
        first in name_char().prop_filter("letter or digit", |c| c.is_ascii_alphanumeric()),
        rest in proptest::collection::vec(name_char(), 0..MAX_NAME_LEN),
    ) {
        let name: String = std::iter::once(first).chain(rest).collect();
        prop_assert!(with_name(&name).validate().is_ok(), "{:?}", name);
    }

    #[test]
    fn any_description_with_a_control_character_is_refused(
        head in "[ -~]{0,30}",
        bad in any::<char>().prop_filter("control", |c| c.is_control()),
        tail in "[ -~]{0,30}",
    ) {
        let text = format!("{head}{bad}{tail}");
        let message = refusal(&with_description(&text));
        prop_assert!(message.contains("description"), "{:?}: {}", text, message);
    }
}

// ---- every number --------------------------------------------------------------------------

/// Dotted paths (arrays as `[i]`) of every float leaf of a TOML table.
fn float_paths(value: &toml::Value, path: &str, out: &mut Vec<String>) {
    match value {
        toml::Value::Float(_) => out.push(path.to_string()),
        toml::Value::Table(t) => {
            for (k, v) in t {
                let p = if path.is_empty() {
                    k.clone()
                } else {
                    format!("{path}.{k}")
                };
                float_paths(v, &p, out);
            }
        }
        toml::Value::Array(a) => {
            for (i, v) in a.iter().enumerate() {
                float_paths(v, &format!("{path}[{i}]"), out);
            }
        }
        _ => {}
    }
}

fn leaf_mut<'v>(value: &'v mut toml::Value, path: &str) -> &'v mut toml::Value {
    let mut v = value;
    for part in path.split('.') {
        let (key, index) = match part.split_once('[') {
            Some((k, i)) => (k, Some(i.trim_end_matches(']').parse::<usize>().unwrap())),
            None => (part, None),
        };
        v = v.get_mut(key).unwrap();
        if let Some(i) = index {
            v = v.get_mut(i).unwrap();
        }
    }
    v
}

/// Scenes that between them have every float field of the model: a random circular cell with
/// an absolute dt and an overlap limit, and a frozen hexagonal lattice in a periodic box.
fn scenes_with_every_float_field() -> Vec<Scene> {
    let mut circular = s46();
    circular.time.steps_per_collision = None;
    circular.time.dt = Some(circular.contact.collision_time / 25.0);
    circular.contact.max_overlap_ratio = Some(0.03);
    circular.drive.phase = 0.5;
    let mut lattice = presets::load("fz").unwrap();
    lattice.drive.gamma = lattice.drive.gamma_rms.take();
    lattice.drive.gamma_kind = Some(bilayer::scene::GammaKind::Peak);
    assert!(matches!(
        lattice.lower_layer.arrangement,
        Arrangement::Hexagonal { .. }
    ));
    for s in [&circular, &lattice] {
        s.validate().unwrap();
    }
    vec![circular, lattice]
}

/// The field a path's refusal must name: arrays by their own name.
fn field_of(path: &str) -> &str {
    path.split('[').next().unwrap()
}

#[test]
fn every_float_field_that_is_nan_or_infinite_is_refused_naming_it() {
    let mut checked = std::collections::BTreeSet::new();
    for scene in scenes_with_every_float_field() {
        let base: toml::Value = toml::from_str(&scene.to_toml_string()).unwrap();
        let mut paths = Vec::new();
        float_paths(&base, "", &mut paths);
        for path in &paths {
            for bad in [f64::NAN, f64::INFINITY, f64::NEG_INFINITY] {
                let mut v = base.clone();
                *leaf_mut(&mut v, path) = toml::Value::Float(bad);
                let text = toml::to_string(&v).unwrap();
                match bilayer::valid::ValidScene::from_toml_str(&text, "test.toml") {
                    Ok(_) => panic!("{path} = {bad} was accepted"),
                    Err(SceneError::Invalid { field, message }) => {
                        let expected = field_of(path);
                        assert!(
                            field.starts_with(expected),
                            "{path} = {bad}: refused for `{field}`: {message}"
                        );
                    }
                    Err(other) => panic!("{path} = {bad}: not a field refusal: {other}"),
                }
            }
            checked.insert(field_of(path).to_string());
        }
    }
    // Every f64 of the model (src/scene/model.rs) was among them.
    for field in [
        "gravity",
        "geometry.radius",
        "geometry.lx",
        "geometry.ly",
        "drive.frequency",
        "drive.gamma_rms",
        "drive.gamma",
        "drive.phase",
        "species.lower.diameter",
        "species.lower.density",
        "species.tracer.diameter",
        "species.tracer.density",
        "lower_layer.arrangement.spacing",
        "contact.collision_time",
        "contact.tangential_stiffness_ratio",
        "contact.tangential_damping_ratio",
        "contact.max_overlap_ratio",
        "contact.lower_lower.restitution",
        "contact.tracer_floor.friction",
        "virtual_floor.height_factor",
        "time.dt",
        "time.steps_per_collision",
        "time.settle",
        "time.transient",
        "time.sample",
        "sampling.fps",
        "sampling.radial_cuts",
        "sampling.pdf_bin_width",
    ] {
        assert!(checked.contains(field), "{field} never tried: {checked:?}");
    }
}

#[test]
fn huge_counts_are_refused_without_overflow() {
    for (path, value) in [
        ("lower_layer.arrangement.count", i64::MAX),
        ("lower_layer.arrangement.nx", i64::MAX),
        ("lower_layer.arrangement.ny", i64::MAX),
    ] {
        let name = if path.ends_with("count") { "s46" } else { "fz" };
        let mut v: toml::Value = toml::from_str(presets::text(name).unwrap()).unwrap();
        *leaf_mut(&mut v, path) = toml::Value::Integer(value);
        let text = toml::to_string(&v).unwrap();
        let message = bilayer::valid::ValidScene::from_toml_str(&text, "test.toml")
            .unwrap_err()
            .to_string();
        assert!(message.contains("lower_layer"), "{path}: {message}");
    }
}

#[test]
fn a_phase_nan_or_beyond_two_pi_and_a_nan_lattice_spacing_are_refused() {
    for phase in [f64::NAN, f64::INFINITY, 1e20, -7.0] {
        let mut s = s46();
        s.drive.phase = phase;
        assert!(refusal(&s).contains("drive.phase"), "{phase}");
    }
    let mut s = s46();
    s.drive.phase = -std::f64::consts::PI;
    s.validate().unwrap();
    let mut fz = presets::load("fz").unwrap();
    if let Arrangement::Hexagonal { spacing, .. } = &mut fz.lower_layer.arrangement {
        *spacing = f64::NAN;
    }
    assert!(refusal(&fz).contains("lower_layer.arrangement.spacing"));
}

#[test]
fn a_disabled_floor_still_needs_a_finite_height() {
    let mut s = s46();
    s.virtual_floor.enabled = false;
    s.virtual_floor.height_factor = 0.2;
    s.validate()
        .expect("out of range is fine when the floor is off");
    s.virtual_floor.height_factor = f64::NAN;
    assert!(refusal(&s).contains("virtual_floor.height_factor"));
}

#[test]
fn the_overlap_limit_must_lie_below_the_blow_up_bound() {
    for limit in [0.0, -0.1, 0.5, 0.7, f64::NAN] {
        let mut s = s46();
        s.contact.max_overlap_ratio = Some(limit);
        let message = refusal(&s);
        assert!(
            message.contains("contact.max_overlap_ratio") && message.contains("(0, 0.5)"),
            "{limit}: {message}"
        );
    }
}

#[test]
fn an_omitted_overlap_limit_keeps_the_scene_hash() {
    // The field is new: scenes written before it (and every preset) serialise as before.
    let s = s46();
    assert!(!s.to_toml_string().contains("max_overlap_ratio"));
    let mut opted = s.clone();
    opted.contact.max_overlap_ratio = Some(0.1);
    assert!(opted.to_toml_string().contains("max_overlap_ratio = 0.1"));
    assert_ne!(opted.hash_hex(), s.hash_hex());
}

#[test]
fn a_duration_whose_step_count_overflows_is_refused_with_the_bound() {
    let mut s = s46();
    s.time.sample = 1.5e13;
    let message = refusal(&s);
    assert!(
        message.contains("scene field `time`") && message.contains("1e11 steps"),
        "{message}"
    );
    // Just inside the bound is accepted, and the step count is exact and unwrapped.
    let mut s = s46();
    s.time.settle = 0.0;
    s.time.transient = 0.0;
    s.time.sample = 0.99 * MAX_STEPS as f64 * s.dt();
    s.validate().unwrap();
    let steps = bilayer::dem::total_steps(&s);
    assert!(steps > MAX_STEPS / 2 && steps <= MAX_STEPS, "{steps}");
}

#[test]
fn a_camera_slower_than_the_step_bound_is_refused_without_overflow() {
    let mut s = s46();
    s.sampling.fps = 1e-300;
    assert!(refusal(&s).contains("sampling.fps"));
}

#[test]
fn the_pdf_bin_width_is_bounded() {
    for width in [1e-9, 1.0, f64::NAN] {
        let mut s = s46();
        s.sampling.pdf_bin_width = width;
        assert!(refusal(&s).contains("sampling.pdf_bin_width"), "{width}");
    }
}

#[test]
fn a_cell_thousands_of_diameters_across_is_refused_before_allocating_a_grid() {
    let mut s = presets::load("fz").unwrap();
    s.geometry = bilayer::scene::Geometry::Periodic { lx: 1e6, ly: 1e6 };
    assert!(refusal(&s).contains("diameters across"));
}

#[test]
fn a_drive_period_not_resolved_by_dt_is_refused_with_the_numbers() {
    let mut s = s46();
    let dt = s.dt();
    // 40 steps per period: below the minimum of 50.
    s.drive.frequency = 1.0 / (40.0 * dt);
    let message = refusal(&s);
    assert!(
        message.contains("drive.frequency")
            && message.contains("40.000 steps")
            && message.contains(&format!("at least {MIN_STEPS_PER_DRIVE_PERIOD}")),
        "{message}"
    );
    s.drive.frequency = 1.0 / (60.0 * dt);
    s.validate().expect("60 steps per period are enough");
}
