//! External codes: each turns a [`crate::scene::Scene`] into trajectory frames by an *emit*
//! step (pure text generation), a *run* step (the Debian binary in a temp dir, time-limited,
//! log kept) and a *parse* step (its output -> [`crate::trajectory::Frame`]s); the native
//! engine runs in process. All three are reached through [`SimCode`].
//!
//! The files form layers, each importing only those before it: `process`, `bounds`, `process_group`
//! and `progress` (running and bounding a binary) -> `error` (every error of a code) ->
//! `code` (the [`Code`] selector and the [`SimCode`] interface) -> `shared` (what LIGGGHTS
//! and YADE share) -> `liggghts/` and `yade/` (emit, run, parse) -> `external` and `native`
//! (the implementations of [`SimCode`]) -> `select` (which implementation each code is).

pub mod bounds;
pub mod code;
pub mod error;
pub mod external;
pub mod liggghts;
pub mod native;
pub mod process;
pub mod process_group;
pub mod progress;
mod select;
pub mod shared;
pub mod yade;

pub use code::{Capabilities, Code, NotExpressible, RunRecord, SimCode};
pub use error::{CodeError, EnsembleError, ImpactError, MAX_RUNS};
pub use shared::comment_safe;
