//! Helpers shared by the integration tests.

use bilayer::codes::process::ExternalCode;
use std::path::PathBuf;

/// The binary of an external code for a live test. On a developer machine without it the test
/// is skipped with a printed reason (returns None); when `CI` is set a missing binary fails.
pub fn require(code: &ExternalCode) -> Option<PathBuf> {
    match code.locate() {
        Ok(path) => Some(path),
        Err(e) if std::env::var_os("CI").is_some() => {
            panic!("CI is set, so live {} tests must run: {e}", code.name)
        }
        Err(e) => {
            eprintln!("SKIPPED (no {}): {e}", code.name);
            None
        }
    }
}

/// The preset `name` with a settle of `settle` s, no transient and a sample of `sample` s
/// (simulated), for short live runs.
pub fn shortened(name: &str, settle: f64, sample: f64) -> bilayer::scene::Scene {
    let mut scene = bilayer::scene::presets::load(name).unwrap();
    scene.time.settle = settle;
    scene.time.transient = 0.0;
    scene.time.sample = sample;
    scene
}
