//! YADE: emitted scripts (snapshot, committed copies, refusals), the frame parser (round trip
//! and every error), the runner's errors, and live runs (tests with `yade` in the name need the
//! binary and hold [`yade_lock`]).

mod emit;
mod impacts;
mod live;
pub(crate) mod parse;
mod runner;

use bilayer::codes::yade;
use bilayer::scene::{placement, presets, Scene};
use std::sync::{Mutex, MutexGuard};

/// Held by every test that starts YADE: the machine is shared, one YADE at a time.
static ONE_YADE_AT_A_TIME: Mutex<()> = Mutex::new(());

pub(crate) fn yade_lock() -> MutexGuard<'static, ()> {
    ONE_YADE_AT_A_TIME
        .lock()
        .unwrap_or_else(|poisoned| poisoned.into_inner())
}

fn preset(name: &str) -> Scene {
    presets::load(name).unwrap()
}

fn script_of(scene: &Scene) -> yade::Script {
    yade::emit(scene, &placement::place(scene, 0)).unwrap()
}
