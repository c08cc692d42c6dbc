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
