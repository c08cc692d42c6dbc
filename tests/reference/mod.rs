//! The stored references in `reference/`: their provenance against the current scenes and
//! generators, a short native run against them, the atomic store and the lock against
//! concurrent regeneration.

mod native_vs_stored;
mod plans;
mod provenance;
mod race;
mod scheme_equivalence;
mod store;
mod stored_pairs;

use bilayer::codes::Code;
use std::path::PathBuf;

/// The committed `reference/` directory.
pub fn root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("reference")
}

/// Every code with stored references.
pub const CODES: [Code; 3] = [Code::Native, Code::Liggghts, Code::Yade];
