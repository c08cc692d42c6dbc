//! The emitters never paste scene text unescaped: whatever a scene's name and description
//! hold (validation bypassed), the deck and the script differ from a harmless scene's only
//! inside comment lines, line for line.

use bilayer::codes::{comment_safe, liggghts, yade};
use bilayer::scene::placement::{self, Placement};
use bilayer::scene::{presets, Scene};
use proptest::prelude::*;

/// A preset whose name and description are replaced, not validated.
fn hostile(preset: &str, name: &str, description: &str) -> Scene {
    let mut s = presets::load(preset).unwrap();
    s.name = name.to_string();
    s.description = description.to_string();
    s
}

/// Lines of `hostile` that differ from `benign`'s; the two must have as many lines (no line
/// break was smuggled in).
fn differing_lines<'a>(file: &str, hostile: &'a str, benign: &str) -> Vec<(usize, &'a str)> {
    let (h, b): (Vec<&str>, Vec<&str>) = (hostile.lines().collect(), benign.lines().collect());
    assert_eq!(
        h.len(),
        b.len(),
        "{file}: {} lines, the harmless scene's has {}:\n{hostile}",
        h.len(),
        b.len()
    );
    assert_eq!(
        hostile.matches(['\r', '\u{b}', '\u{c}']).count(),
        0,
        "{file}: a carriage return, vertical tab or form feed (line breaks to some parsers)"
    );
    h.iter()
        .zip(&b)
        .enumerate()
        .filter(|(_, (x, y))| x != y)
        .map(|(i, (x, _))| (i, *x))
        .collect()
}

/// Every way the deck of `scene` may differ from the same scene named "benign": in `#`
/// comment lines of the input script, and in the data file's title line (which read_data
/// skips). A comment line must also not end in `&`, which would join the next line to it.
fn assert_liggghts_text_only_in_comments(scene: &Scene, placement: &Placement) {
    let mut benign = scene.clone();
    benign.name = "benign".to_string();
    benign.description = String::new();
    let (deck, base) = (
        liggghts::emit(scene, placement),
        liggghts::emit(&benign, placement),
    );
    for ((file, text), (_, base_text)) in deck.files.iter().zip(&base.files) {
        for (i, line) in differing_lines(file, text, base_text) {
            let in_comment = line.trim_start().starts_with('#') && !line.trim_end().ends_with('&');
            let title = file == liggghts::DATA_FILE && i == 0;
            assert!(
                (file == liggghts::DECK_INPUT && in_comment) || title,
                "{file} line {}: {line:?} is not a comment",
                i + 1
            );
        }
    }
}

/// As [`assert_liggghts_text_only_in_comments`] for the YADE script: differences only in `#`
/// lines, no Python source-encoding declaration on the first two lines, and a file name that
/// is one plain word ending in .py.
fn assert_yade_text_only_in_comments(scene: &Scene, placement: &Placement) {
    let mut benign = scene.clone();
    benign.name = "benign".to_string();
    benign.description = String::new();
    let (script, base) = (
        yade::emit(scene, placement).unwrap(),
        yade::emit(&benign, placement).unwrap(),
    );
    let text = script.main_text();
    for (i, line) in differing_lines(script.main_file(), text, base.main_text()) {
        assert!(
            line.trim_start().starts_with('#'),
            "script line {}: {line:?} is not a comment",
            i + 1
        );
    }
    for line in text.lines().take(2) {
        let after_hash = line.split_once('#').map_or("", |(_, c)| c);
        assert!(
            !after_hash.contains("coding:") && !after_hash.contains("coding="),
            "an encoding declaration: {line:?}"
        );
    }
    let file = script.main_file();
    assert!(
        file.ends_with(".py")
            && !file.starts_with(['-', '.'])
            && file
                .chars()
                .all(|c| c.is_ascii_alphanumeric() || "_-.".contains(c)),
        "script file {file:?}"
    );
}

#[test]
fn a_shell_command_in_name_or_description_never_becomes_a_liggghts_line() {
    let scene = hostile(
        "s46",
        "s46\nshell touch MARKER\n# &",
        "fine\nshell touch MARKER2\r\nshell touch MARKER3 &",
    );
    let placement = placement::place(&scene, 0);
    assert_liggghts_text_only_in_comments(&scene, &placement);
    let deck = liggghts::emit(&scene, &placement);
    for (file, text) in &deck.files {
        for line in text.lines() {
            assert!(!line.trim_start().starts_with("shell"), "{file}: {line:?}");
        }
    }
    let input = deck.file(liggghts::DECK_INPUT).unwrap();
    assert!(
        input.starts_with(
            "# LIGGGHTS 3.8.0 deck for scene s46?shell touch MARKER?? ?, written by bilayer\n"
        ),
        "{}",
        input.lines().next().unwrap()
    );
}

#[test]
fn python_in_name_or_description_never_becomes_a_yade_line() {
    let payload = "x\nopen('MARKER','w').close()\r__import__('os').system('touch M2')";
    let scene = hostile("s46", payload, payload);
    let placement = placement::place(&scene, 0);
    assert_yade_text_only_in_comments(&scene, &placement);
    let script = yade::emit(&scene, &placement).unwrap();
    for line in script.main_text().lines() {
        if line.contains("MARKER") || line.contains("__import__") {
            assert!(line.starts_with('#'), "{line:?}");
        }
    }
    assert!(
        !script.main_text().contains("open('MARKER'"),
        "quotes are replaced"
    );
}

#[test]
fn a_utf7_encoding_declaration_in_the_name_is_defused() {
    // Python honours `# coding: utf-7` on the first two lines, and "+AAo-" is a line break in
    // UTF-7: the script's first line holds the name, so a name could otherwise smuggle code.
    let scene = hostile(
        "s46",
        "coding: utf-7 +AAo-open('MARKER','w').close()+AAo-",
        "",
    );
    let placement = placement::place(&scene, 0);
    assert_yade_text_only_in_comments(&scene, &placement);
    let first = yade::emit(&scene, &placement)
        .unwrap()
        .main_text()
        .lines()
        .next()
        .unwrap()
        .to_string();
    assert!(first.contains("coding? utf-7"), "{first}");
}

#[test]
fn a_script_name_never_starts_with_a_dash_or_dot() {
    for (name, expected) in [
        ("-rf", "_rf.py"),
        ("..", "__.py"),
        ("", "scene.py"),
        ("s46", "s46.py"),
    ] {
        let scene = hostile("s46", name, "");
        let script = yade::emit(&scene, &placement::place(&scene, 0)).unwrap();
        assert_eq!(script.main_file(), expected, "{name:?}");
    }
}

#[test]
fn comment_safe_keeps_valid_names_and_replaces_everything_else() {
    for name in ["s46", "s46_tc1e-4", "ph", "A-9_z"] {
        assert_eq!(comment_safe(name), name);
    }
    assert_eq!(
        comment_safe("a\nb\rc&d#e\"f'g$h:i=j\u{2028}k"),
        "a?b?c?d?e?f?g?h?i?j?k"
    );
}

fn hostile_char() -> impl Strategy<Value = char> {
    prop_oneof![
        any::<char>(),
        Just('\n'),
        Just('\r'),
        Just('\u{b}'),
        Just('\u{c}'),
        Just('\u{85}'),
        Just('\u{2028}'),
        Just('&'),
        Just('#'),
        Just('"'),
        Just('\''),
        Just('\\'),
        Just('$'),
        Just(':'),
        Just('='),
    ]
}

fn hostile_text() -> impl Strategy<Value = String> {
    proptest::collection::vec(hostile_char(), 0..40).prop_map(String::from_iter)
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(48))]

    #[test]
    fn any_name_and_description_reach_the_liggghts_deck_only_inside_comments(
        name in hostile_text(),
        description in hostile_text(),
    ) {
        let scene = hostile("fz", &name, &description);
        assert_liggghts_text_only_in_comments(&scene, &placement::place(&scene, 0));
    }

    #[test]
    fn any_name_and_description_reach_the_yade_script_only_inside_comments(
        name in hostile_text(),
        description in hostile_text(),
    ) {
        let scene = hostile("fz", &name, &description);
        assert_yade_text_only_in_comments(&scene, &placement::place(&scene, 0));
    }
}

// ---- step counts LIGGGHTS can run ------------------------------------------------------------

/// The N of every `run N` line of a deck.
fn run_lengths(input: &str) -> Vec<u64> {
    input
        .lines()
        .filter_map(|l| l.strip_prefix("run "))
        .map(|n| n.trim().parse().unwrap())
        .collect()
}

#[test]
fn phases_longer_than_liggghts_accepts_are_split_into_whole_frame_runs() {
    let mut scene = presets::load("fz").unwrap();
    scene.time.settle = 2000.0; // 2.5e9 steps of 8e-7 s: beyond 2^31 - 1
    scene.time.transient = 0.0;
    scene.time.sample = 3500.0;
    scene.validate().unwrap();
    liggghts::check_supported(&scene).unwrap();
    let stride = scene.frame_stride();
    let input = liggghts::emit(&scene, &placement::place(&scene, 0));
    let input = input.file(liggghts::DECK_INPUT).unwrap();
    let runs = run_lengths(input);
    assert!(runs.len() >= 4, "{runs:?}");
    for &n in &runs {
        assert!(n <= liggghts::MAX_RUN_STEPS, "run {n}");
        assert_eq!(n % stride, 0, "run {n} is not whole frames of {stride}");
    }
    // The unrecorded runs come before the dump, the sample runs after; each sums to its phase.
    let dump_at = input.find("dump frames").unwrap();
    let before: u64 = run_lengths(&input[..dump_at]).iter().sum();
    let after: u64 = run_lengths(&input[dump_at..]).iter().sum();
    assert_eq!(before, scene.steps_for(2000.0));
    assert_eq!(after, scene.steps_for(3500.0));
    // The thermo interval is a LIGGGHTS int too.
    let thermo: u64 = input
        .lines()
        .find_map(|l| l.strip_prefix("thermo "))
        .unwrap()
        .parse()
        .unwrap();
    assert!(thermo <= liggghts::MAX_RUN_STEPS);
}

#[test]
fn the_presets_decks_keep_one_run_per_phase() {
    for name in presets::NAMES {
        let scene = presets::load(name).unwrap();
        let deck = liggghts::emit(&scene, &placement::place(&scene, 0));
        let runs = run_lengths(deck.file(liggghts::DECK_INPUT).unwrap());
        assert_eq!(runs.len(), 2, "{name}: {runs:?}");
    }
}

#[test]
fn a_frame_interval_beyond_liggghts_ints_is_refused() {
    let mut scene = presets::load("fz").unwrap();
    scene.sampling.fps = 1.0 / (3e9 * scene.dt());
    scene.time.sample = 3.0 / scene.sampling.fps;
    scene.validate().unwrap();
    let message = liggghts::check_supported(&scene).unwrap_err().to_string();
    assert!(message.contains("sampling.fps"), "{message}");
}
