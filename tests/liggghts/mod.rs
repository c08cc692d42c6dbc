//! LIGGGHTS harness: deck generation (pure), dump parsing, and live runs of the binary
//! (tests with `liggghts` in their name; skipped with a reason where it is not installed).

mod decks;
pub(crate) mod dump_parser;
mod live;
