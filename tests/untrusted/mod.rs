//! Untrusted inputs: scene files are shared between researchers, and LIGGGHTS decks and YADE
//! scripts execute what is written in them. Validation refuses what cannot be a scene (names,
//! descriptions, every number), the emitters write scene text so that it can never become a
//! command whatever the scene holds, the command line bounds runs and durations, and a
//! closed stdout ends a command quietly. Live tests (`liggghts` / `yade` in their names) run
//! the emitted inputs of hostile scenes.

mod cli;
mod emitters;
mod ensemble;
mod external_output;
mod live;
mod planted_links;
mod scene_and_report;
mod stored_files;
mod validation;

use bilayer::scene::{presets, Scene};

/// A preset cut down to two recorded frames and no unrecorded time: cheap to run anywhere.
pub(crate) fn tiny(name: &str) -> Scene {
    let mut s = presets::load(name).unwrap();
    s.time.settle = 0.0;
    s.time.transient = 0.0;
    s.time.sample = 2.0 * s.frame_interval();
    s.validate().unwrap();
    s
}

/// The message of a scene that must be refused.
pub(crate) fn refusal(scene: &Scene) -> String {
    match scene.validate() {
        Ok(()) => panic!("scene was accepted: {scene:?}"),
        Err(e) => e.to_string(),
    }
}
