//! The command line: a closed stdout ends a command quietly, run counts and durations are
//! bounded before anything runs.

use super::tiny;
use std::process::{Command, Output, Stdio};

fn bilayer() -> Command {
    Command::new(env!("CARGO_BIN_EXE_bilayer"))
}

/// Runs `bilayer args` with stdout a pipe whose reader is already gone, as after
/// `bilayer ... | head -1` once head has exited.
fn with_closed_stdout(args: &[&str]) -> Output {
    let (reader, writer) = std::io::pipe().unwrap();
    drop(reader);
    bilayer()
        .args(args)
        .stdout(writer)
        .stderr(Stdio::piped())
        .output()
        .unwrap()
}

/// The status the binary exits with when stdout's reader went away (128 + SIGPIPE).
const STDOUT_CLOSED: i32 = 141;

fn assert_quiet_exit(args: &[&str], out: &Output) {
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(
        !stderr.contains("panicked") && !stderr.contains("error"),
        "bilayer {args:?} with a closed stdout said:\n{stderr}"
    );
    assert_eq!(
        out.status.code(),
        Some(STDOUT_CLOSED),
        "bilayer {args:?}: {stderr}"
    );
}

#[test]
fn every_printing_scene_command_exits_quietly_on_a_closed_stdout() {
    for args in [
        &["scene", "list"][..],
        &["scene", "show", "s46"],
        &["scene", "check", "s46"],
    ] {
        let out = with_closed_stdout(args);
        assert_quiet_exit(args, &out);
    }
}

#[test]
fn a_run_with_a_closed_stdout_still_writes_its_files_and_exits_quietly() {
    let dir = tempfile::tempdir().unwrap();
    let file = dir.path().join("tiny.toml");
    std::fs::write(&file, tiny("fz").to_toml_string()).unwrap();
    let out_dir = dir.path().join("out");
    let args = [
        "run",
        file.to_str().unwrap(),
        "--out",
        out_dir.to_str().unwrap(),
    ];
    let out = with_closed_stdout(&args);
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(!stderr.contains("panicked"), "{stderr}");
    assert_eq!(out.status.code(), Some(STDOUT_CLOSED), "{stderr}");
    for f in ["stats.csv", "summary.json", "run.json", "scene.toml"] {
        assert!(out_dir.join(f).is_file(), "{f} missing: {stderr}");
    }
}

#[test]
fn validate_with_a_closed_stdout_does_not_claim_success() {
    let args = ["validate", "s46", "--codes", "native", "--impacts-only"];
    let out = with_closed_stdout(&args);
    assert_quiet_exit(&args, &out);
}

#[test]
fn help_with_a_closed_stdout_does_not_panic() {
    let out = with_closed_stdout(&["--help"]);
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(!stderr.contains("panicked"), "{stderr}");
}

/// clap's refusal of `args`: exit status 2, the argument named, no panic.
fn refused(args: &[&str]) -> String {
    let out = bilayer().args(args).output().unwrap();
    let stderr = String::from_utf8_lossy(&out.stderr).to_string();
    assert!(!stderr.contains("panicked"), "{args:?}: {stderr}");
    assert!(!out.status.success(), "{args:?} was accepted");
    stderr
}

#[test]
fn run_counts_outside_one_to_ten_thousand_are_refused_by_every_command() {
    for args in [
        &["run", "--runs", "0"][..],
        &["run", "--runs", "100000"],
        &["validate", "--runs", "0"],
        &[
            "reference",
            "regenerate",
            "--runs",
            "0",
            "--scene",
            "s46",
            "--code",
            "native",
        ],
        &["tradeoff", "--ensemble-runs", "100000"],
        &["bench", "--throughput-runs", "100000"],
        &["bench", "--repeats", "0"],
    ] {
        let stderr = refused(args);
        assert!(
            stderr.contains("invalid value")
                && (stderr.contains("1..=") || stderr.contains("0..=")),
            "{args:?}: {stderr}"
        );
    }
}

#[test]
fn durations_that_are_not_finite_positive_or_overflow_the_steps_are_refused() {
    for args in [
        &["run", "--duration", "nan"][..],
        &["run", "--duration=-1"],
        &["run", "--duration", "inf"],
        &["validate", "--duration", "0"],
        &["reference", "regenerate", "--duration", "nan"],
        &["bench", "--seconds", "1e13"],
        &["tradeoff", "--cost-seconds", "nan"],
    ] {
        let stderr = refused(args);
        assert!(stderr.contains("seconds"), "{args:?}: {stderr}");
    }
    let stderr = refused(&["run", "--duration", "1.5e13"]);
    assert!(
        stderr.contains("1e11 steps") && stderr.contains("scene field `time`"),
        "{stderr}"
    );
}

#[test]
fn a_scene_file_with_a_hostile_name_is_refused_before_anything_is_written() {
    let dir = tempfile::tempdir().unwrap();
    let file = dir.path().join("evil.toml");
    let text = tiny("fz")
        .to_toml_string()
        .replacen("name = \"fz\"", "name = \"../../evil\"", 1);
    std::fs::write(&file, text).unwrap();
    for args in [
        vec!["run", file.to_str().unwrap()],
        vec!["liggghts", "emit", file.to_str().unwrap(), "--out"],
        vec!["yade", "emit", file.to_str().unwrap(), "--out"],
    ] {
        let mut cmd = bilayer();
        cmd.args(&args).current_dir(dir.path());
        if args.last() == Some(&"--out") {
            cmd.arg(dir.path().join("emitted"));
        }
        let out = cmd.output().unwrap();
        let stderr = String::from_utf8_lossy(&out.stderr);
        assert!(!out.status.success(), "{args:?}");
        assert!(stderr.contains("scene field `name`"), "{stderr}");
        assert!(!dir.path().join("emitted").exists() && !dir.path().join("out").exists());
    }
}
