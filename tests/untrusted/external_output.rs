//! What an external code prints is untrusted: a stand-in LIGGGHTS that prints a gigabyte is
//! stopped with a clear error under a memory limit and leaves nothing large behind; terminal
//! escapes in its `ERROR:` lines, in a dump and in a plan's `failed.json` are
//! shown as visible escapes, never sent raw to the terminal.

use crate::liggghts::dump_parser::parse_all;
use bilayer::codes::liggghts;
use bilayer::scene::placement;
use std::os::unix::process::CommandExt;
use std::path::{Path, PathBuf};
use std::process::{Command, Output, Stdio};

const BIN: &str = env!("CARGO_BIN_EXE_bilayer");

/// Escapes a hostile program could print: an OSC title change ended by BEL, a colour (CSI).
const ESCAPES: &str = "\u{1b}]0;owned\u{7}\u{1b}[31m";

/// An executable shell script `liggghts` with `body`, in `dir`.
fn stand_in(dir: &Path, body: &str) -> PathBuf {
    use std::os::unix::fs::PermissionsExt;
    let script = dir.join("liggghts");
    std::fs::write(&script, format!("#!/bin/sh\n{body}\n")).unwrap();
    std::fs::set_permissions(&script, std::fs::Permissions::from_mode(0o755)).unwrap();
    script
}

fn assert_printable(text: &str) {
    assert!(
        !text.contains(['\u{1b}', '\u{7}']),
        "raw escapes reach the terminal: {text:?}"
    );
    assert!(text.contains("\\x1b"), "the escape is not shown: {text}");
}

/// Bytes under `path` (recursively; links not followed).
fn size_of(path: &Path) -> u64 {
    let meta = std::fs::symlink_metadata(path).unwrap();
    if !meta.is_dir() {
        return meta.len();
    }
    std::fs::read_dir(path)
        .unwrap()
        .map(|e| size_of(&e.unwrap().path()))
        .sum()
}

/// `bilayer run s46 --code liggghts` with `liggghts` as LIGGGHTS and its temporary
/// directories in `tmp`, its address space limited to `memory` bytes.
fn run_under_limit(liggghts: &Path, tmp: &Path, out: &Path, memory: u64) -> Output {
    let mut command = Command::new(BIN);
    command
        .args(["run", "s46", "--code", "liggghts", "--duration", "0.01"])
        .arg("--out")
        .arg(out)
        .env("TMPDIR", tmp)
        .env("BILAYER_LIGGGHTS", liggghts)
        .stdin(Stdio::null());
    // SAFETY: setrlimit is async-signal-safe and touches no memory of the parent.
    unsafe {
        command.pre_exec(move || {
            let limit = libc::rlimit {
                rlim_cur: memory,
                rlim_max: memory,
            };
            if libc::setrlimit(libc::RLIMIT_AS, &limit) != 0 {
                return Err(std::io::Error::last_os_error());
            }
            Ok(())
        });
    }
    command.output().unwrap()
}

#[test]
fn a_stand_in_liggghts_printing_a_gigabyte_is_stopped_with_a_clear_error_and_nothing_large_left() {
    let dir = tempfile::tempdir().unwrap();
    let liggghts = stand_in(dir.path(), "head -c 1000000000 /dev/zero | tr '\\0' x");
    let tmp = dir.path().join("tmp");
    std::fs::create_dir(&tmp).unwrap();
    // 1.5 GB: the gigabyte read whole, then copied, exceeds it (an abort, status 134).
    let out = run_under_limit(&liggghts, &tmp, &dir.path().join("out"), 1_500_000_000);
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(1), "{stderr}");
    let cause = "bytes a run of this scene can write: it was stopped";
    assert_eq!(
        stderr.matches(cause).count(),
        1,
        "the cause must be printed once: {stderr}"
    );
    assert!(
        stderr.contains("the head and tail of its output are in"),
        "{stderr}"
    );
    for entry in std::fs::read_dir(&tmp).unwrap() {
        let path = entry.unwrap().path();
        let size = size_of(&path);
        assert!(size < 4 << 20, "{} holds {size} bytes", path.display());
    }
}

#[test]
fn an_error_line_with_escapes_is_made_printable_and_not_given_a_made_up_deck_line() {
    let dir = tempfile::tempdir().unwrap();
    let body = format!("printf 'ERROR: evil{ESCAPES} (x.cpp:1)\\n'\nexit 1");
    let script = stand_in(dir.path(), &body);
    let scene = crate::untrusted::tiny("s46");
    let opts = liggghts::RunOptions {
        binary: Some(script),
        ..liggghts::RunOptions::default()
    };
    let mut sink = |_: &_, _: &_| {};
    let err = liggghts::run_scene(&scene, &placement::place(&scene, 0), &opts, &mut sink)
        .unwrap_err()
        .to_string();
    assert_printable(&err);
    assert!(err.contains("evil\\x1b]0;owned\\x07"), "{err}");
    assert!(err.contains("(not traced to a deck line)"), "{err}");
    assert!(!err.contains(":0:"), "{err}");
}

#[test]
fn a_dump_field_with_escapes_is_quoted_printable() {
    let dump = format!("ITEM: TIMESTEP\n{ESCAPES}\n");
    assert_printable(&parse_all(&dump, 2).unwrap_err().to_string());
}

#[test]
fn a_failed_json_with_escapes_is_shown_printable_by_jobs_status() {
    let dir = tempfile::tempdir().unwrap();
    let toml = dir.path().join("s.toml");
    std::fs::write(&toml, crate::untrusted::tiny("s46").to_toml_string()).unwrap();
    let plan_dir = dir.path().join("plan");
    let made = Command::new(BIN)
        .args(["jobs", "plan"])
        .arg(&toml)
        .arg("--out")
        .arg(&plan_dir)
        .args(["--chunks", "1"])
        .output()
        .unwrap();
    assert!(made.status.success(), "{made:?}");
    let plan = bilayer::jobs::Plan::open(&plan_dir).unwrap();
    let failed = plan.state_file(&plan.chunks()[0], "failed.json");
    let record = serde_json::json!({
        "attempts": 1,
        "error": format!("boom{ESCAPES}"),
        "log": format!("/tmp/x{ESCAPES}.log"),
    });
    std::fs::create_dir_all(failed.parent().unwrap()).unwrap();
    std::fs::write(&failed, record.to_string()).unwrap();
    let status = Command::new(BIN)
        .args(["jobs", "status"])
        .arg(&plan_dir)
        .output()
        .unwrap();
    let shown = String::from_utf8_lossy(&status.stdout);
    assert!(shown.contains("failed 1 time(s)"), "{shown}");
    assert_printable(&shown);
}
