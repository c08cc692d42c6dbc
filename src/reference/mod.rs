//! Stored reference statistics: `reference/<scene>/<code>/` holds `stats.csv`,
//! `summary.json` and `provenance.json` of one ensemble run, made by
//! `bilayer reference regenerate`, so that `cargo test` can compare a short native run with
//! LIGGGHTS and YADE without running them.
//!
//! A reference is tied to the scene it was made from (sha256 of the scene TOML, durations
//! included) and to the generator's output (sha256 of the emitted deck or script); [`check`]
//! reports any drift with the command that regenerates it.

mod check;
mod error;
mod extend;
mod generate;
mod job_plan;
mod plans_file;
mod provenance;
mod rederive;
mod sizes;
mod store;

pub use check::{check, Drift};
pub use error::ReferenceError;
pub use extend::{earlier_runs, Earlier};
pub use generate::{generate, scene_for, Generated};
pub use job_plan::{generated_from_plan, plan_dir, prepare_plan, remove_plan, PlanStart};
pub use plans_file::{plans, PlanEntry, PlansFile, PlansFileError, DEFAULT_TABLE, PLANS_FILE};
pub use provenance::{inputs_sha256, Extension, Provenance, MAX_PROVENANCE_BYTES};
pub use rederive::rederive;
pub use sizes::{default_size, ReferenceSize, PRESETS};
pub use store::{
    ensure_replaceable, load, reference_dir, store, verified_summary, Regeneration, Stored,
    RECORDER_FILE, REFERENCE_FILES,
};
