//! YADE: emitted scripts (snapshot, committed copies, refusals), the frame parser (round trip
//! and every error), and live runs (tests with `yade` in the name need the binary).

use crate::support;
use bilayer::codes::yade::{self, emit, parse_frames, ParseError, YADE};
use bilayer::scene::{placement, presets, NormalForceSetting, Scene};
use std::path::PathBuf;

/// Set to regenerate `yade_scripts/` from the generator.
const REGENERATE: &str = "BILAYER_REGENERATE_YADE_SCRIPTS";

fn preset(name: &str) -> Scene {
    presets::load(name).unwrap()
}

fn script_of(scene: &Scene) -> yade::Script {
    emit(scene, &placement::place(scene, 0)).unwrap()
}

#[test]
fn committed_yade_scripts_match_the_generator() {
    let dir = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("yade_scripts");
    for name in presets::NAMES {
        let script = script_of(&preset(name));
        if std::env::var_os(REGENERATE).is_some() {
            yade::write_script(&dir, &script).unwrap();
        }
        let path = dir.join(script.main_file());
        let committed = std::fs::read_to_string(&path).unwrap_or_default();
        assert!(
            committed == script.main_text(),
            "{} differs from what the generator emits for preset {name}; regenerate with \
             `{REGENERATE}=1 cargo test committed_yade_scripts`",
            path.display()
        );
    }
}

#[test]
fn s46_script_snapshot() {
    insta::assert_snapshot!(script_of(&preset("s46")).main_text());
}
