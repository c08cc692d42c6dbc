//! External codes: each turns a [`crate::scene::Scene`] into trajectory frames by an *emit*
//! step (pure text generation), a *run* step (the Debian binary in a temp dir, time-limited,
//! log kept) and a *parse* step (its output -> [`crate::trajectory::Frame`]s).

pub mod bounds;
pub mod group;
pub mod liggghts;
pub mod process;
pub mod yade;
