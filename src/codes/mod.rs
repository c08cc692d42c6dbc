//! External codes: each turns a [`crate::scene::Scene`] into trajectory frames by an *emit*
//! step (pure text generation), a *run* step (the Debian binary in a temp dir, time-limited,
//! log kept) and a *parse* step (its output -> [`crate::trajectory::Frame`]s).

pub mod bounds;
pub mod code;
pub mod external;
pub mod liggghts;
pub mod native;
pub mod process;
pub mod process_group;
pub mod progress;
pub mod yade;

pub use code::SimCode;

/// Scene text (a name or a description) made safe to write into a one-line comment of a
/// LIGGGHTS deck or a YADE script, whatever the scene holds (validation is not relied on).
///
/// Every character other than an ASCII letter, digit, space or one of `-_.,()/+` becomes `?`.
/// So no line break of any kind (`\n`, `\r`, form feed, U+2028, ...) can end the comment and
/// start a command (`shell ...` in LIGGGHTS, Python in YADE), no `&` can make LIGGGHTS join
/// the next line to the comment, no `coding:` or `coding=` can set a Python source encoding
/// on the script's first lines, and no quote, `$` or `#` reaches the text. Identity on every
/// valid scene name.
pub fn comment_safe(text: &str) -> String {
    text.chars()
        .map(|c| {
            if c.is_ascii_alphanumeric() || " -_.,()/+".contains(c) {
                c
            } else {
                '?'
            }
        })
        .collect()
}
