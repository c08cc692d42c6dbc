//! How far a running external code is, read from the files it already writes (nothing is
//! added to the deck or the script): the step of LIGGGHTS's last thermo line (`screen.log`,
//! block-buffered, so it arrives in bursts) and of its last dump frame (`ITEM: TIMESTEP`,
//! flushed every frame of the sample phase); the step column of YADE's last complete frame
//! row (`frames.csv`). Neither code writes anything these files show during the unrecorded
//! settle and transient phases, apart from LIGGGHTS's thermo lines when its buffer fills.
//!
//! Only the tail of each file is read ([`TAIL_BYTES`]), so a poll costs the same whatever the
//! file's length. A value read here only drives a progress display: the run's result is
//! parsed and checked by the code's own parser after the run.

use std::io::{Read, Seek, SeekFrom};
use std::path::Path;

/// Bytes read from the end of a file per poll: more than one dump frame of the presets'
/// 47 to 900 atoms (about 150 bytes per atom) and many thermo lines.
pub const TAIL_BYTES: u64 = 256 * 1024;

/// The last `TAIL_BYTES` of `path` as text (invalid UTF-8 replaced); None if it cannot be read.
fn tail(path: &Path) -> Option<String> {
    let mut file = std::fs::File::open(path).ok()?;
    let len = file.metadata().ok()?.len();
    file.seek(SeekFrom::Start(len.saturating_sub(TAIL_BYTES)))
        .ok()?;
    let mut bytes = Vec::new();
    file.take(TAIL_BYTES).read_to_end(&mut bytes).ok()?;
    Some(String::from_utf8_lossy(&bytes).into_owned())
}

/// The complete lines of `text` (the last one, if not ended by a line break, is still being
/// written and is left out).
fn complete_lines(text: &str) -> impl DoubleEndedIterator<Item = &str> {
    let end = text.rfind('\n').map_or(0, |at| at + 1);
    text[..end].lines()
}

/// The step of the last thermo row in LIGGGHTS's screen output `text`: a row follows a header
/// whose first word is `Step`, and every word of it is a number.
pub fn last_thermo_step(text: &str) -> Option<u64> {
    let mut in_table = false;
    let mut last = None;
    for line in complete_lines(text) {
        let mut words = line.split_whitespace();
        match words.next() {
            Some("Step") => in_table = true,
            Some(first) if in_table => match first.parse::<u64>() {
                Ok(step) if words.all(|w| w.parse::<f64>().is_ok()) => last = Some(step),
                _ => in_table = false,
            },
            _ => in_table = false,
        }
    }
    last
}

/// The step of the last complete `ITEM: TIMESTEP` record of a LIGGGHTS dump tail `text`.
pub fn last_dump_step(text: &str) -> Option<u64> {
    let lines: Vec<&str> = complete_lines(text).collect();
    lines
        .windows(2)
        .rev()
        .find(|pair| pair[0].trim() == "ITEM: TIMESTEP")
        .and_then(|pair| pair[1].trim().parse().ok())
}

/// The step (first column) of the last complete row of a YADE frame file tail `text`.
pub fn last_frame_row_step(text: &str) -> Option<u64> {
    complete_lines(text)
        .rev()
        .find_map(|line| line.split(',').next()?.trim().parse().ok())
}

/// The step a LIGGGHTS run in `dir` has reached, from its screen log `screen` and its dump
/// `dump` (file names in `dir`), if either shows one yet.
pub fn liggghts_step(dir: &Path, screen: &str, dump: &str) -> Option<u64> {
    let thermo = tail(&dir.join(screen)).and_then(|t| last_thermo_step(&t));
    let frame = tail(&dir.join(dump)).and_then(|t| last_dump_step(&t));
    thermo.max(frame)
}

/// The step a YADE run in `dir` has reached, from its frame file `frames` (a file name in
/// `dir`), if it has written a row yet.
pub fn yade_step(dir: &Path, frames: &str) -> Option<u64> {
    tail(&dir.join(frames)).and_then(|t| last_frame_row_step(&t))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_last_thermo_row_gives_the_step() {
        let screen = "run 3750285\nSetting up run\n    Step    Atoms         KinEng \n\
                      \x20      0       47  3.0e-05 \n  130900       47  6.4e-06 \n\
                      Loop time of 1.1 on 1 procs for 250019 steps with 47 atoms\n\
                      Step Atoms KinEng\n  261800 47 1.0e-05\n  392700 47 2.";
        // The last row is cut off mid-write: the one before it counts.
        assert_eq!(last_thermo_step(screen), Some(261800));
        assert_eq!(last_thermo_step("run 5\n12 x y\n"), None, "no thermo table");
        assert_eq!(
            last_thermo_step("Step A\n100 47\nLoop time of 1 on 1\n7 8\n"),
            Some(100),
            "a numeric line after the table ended is no row"
        );
    }

    #[test]
    fn the_last_complete_dump_timestep_gives_the_step() {
        let dump = "ITEM: TIMESTEP\n1309\nITEM: NUMBER OF ATOMS\n2\nITEM: TIMESTEP\n2618\nITEM: \
                    NUMBER OF ATOMS\n2\nITEM: TIMESTEP\n39";
        assert_eq!(last_dump_step(dump), Some(2618));
        assert_eq!(last_dump_step("1 2 0.1 0.2\n"), None);
    }

    #[test]
    fn the_last_complete_frame_row_gives_the_step() {
        let frames = "step,time,id,x\n100,0.1,0,1.5\n200,0.2,0,1.5\n300,0.3,0,1.";
        assert_eq!(last_frame_row_step(frames), Some(200));
        assert_eq!(last_frame_row_step("step,time,id,x\n"), None, "header only");
    }

    #[test]
    fn steps_are_read_from_the_files_in_the_run_directory() {
        let dir = tempfile::tempdir().unwrap();
        assert_eq!(liggghts_step(dir.path(), "screen.log", "dump"), None);
        std::fs::write(dir.path().join("screen.log"), "Step Atoms\n 500 47\n").unwrap();
        assert_eq!(liggghts_step(dir.path(), "screen.log", "dump"), Some(500));
        std::fs::write(dir.path().join("dump"), "ITEM: TIMESTEP\n700\nITEM: x\n").unwrap();
        assert_eq!(liggghts_step(dir.path(), "screen.log", "dump"), Some(700));
        let big: String = (0..100_000).map(|k| format!("{k},0.1,0,1.5\n")).collect();
        std::fs::write(dir.path().join("frames.csv"), big).unwrap();
        assert_eq!(yade_step(dir.path(), "frames.csv"), Some(99_999));
    }
}
