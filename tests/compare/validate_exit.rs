//! `bilayer validate`'s exit status: 0 only when everything requested was judged and agrees,
//! 1 on a disagreement, 2 when nothing disagrees but something could not be judged. A tiny
//! s46 (short settle) keeps each call to seconds; the statistics compare the native engine
//! with itself (bit-identical, so z = 0 wherever an error exists).

use std::process::{Command, Output};

/// s46 with a short settle; `outer_cuts_only` keeps the radial cuts the tracer visits in
/// every 0.5 s run (a run without samples in a cut leaves that cut fewer runs).
fn tiny_scene(dir: &std::path::Path, outer_cuts_only: bool) -> String {
    let mut s = bilayer::scene::presets::load("s46").unwrap();
    s.time.settle = 0.05;
    s.time.transient = 0.02;
    if outer_cuts_only {
        s.sampling.radial_cuts.retain(|&r| r > 0.55);
    }
    let path = dir.join("tiny.toml");
    std::fs::write(&path, s.to_toml_string()).unwrap();
    path.to_str().unwrap().to_string()
}

fn validate(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_bilayer"))
        .arg("validate")
        .args(args)
        .output()
        .expect("bilayer binary")
}

fn text(o: &Output) -> String {
    format!(
        "{}\n{}",
        String::from_utf8_lossy(&o.stdout),
        String::from_utf8_lossy(&o.stderr)
    )
}

/// The presets' dt = t_c / 25 misses the 1 % restitution target: information on the scene
/// dt's discretisation, not a failure; at the resolving t_c/400 the native law passes: exit 0.
#[test]
fn a_coarse_step_is_information_and_the_resolving_ladder_decides() {
    let tmp = tempfile::tempdir().unwrap();
    let scene = tiny_scene(tmp.path(), false);
    let o = validate(&[&scene, "--codes", "native", "--impacts-only"]);
    let t = text(&o);
    assert_eq!(o.status.code(), Some(0), "{t}");
    assert!(
        t.contains("(b) implementation") && t.contains("t_c/400"),
        "{t}"
    );
    assert!(
        t.contains("(c) discretisation") && t.contains("beyond"),
        "{t}"
    );
    assert!(t.contains("bilayer converge"), "{t}");
    assert!(!t.lines().any(|l| l.ends_with("FAIL")), "{t}");
    assert!(!t.contains("DISAGREE"), "{t}");
}

/// Four runs of 0.5 s on each side: the runs' scatter (3 dof) judges every group; identical
/// codes agree everywhere: exit 0. The ladder passes at a 20 % target.
#[test]
fn every_group_judged_and_agreeing_exits_zero() {
    let tmp = tempfile::tempdir().unwrap();
    let scene = tiny_scene(tmp.path(), true);
    let o = validate(&[
        &scene,
        "--codes",
        "native,native",
        "--duration",
        "0.5",
        "--runs",
        "4",
        "--tolerance",
        "0.2",
    ]);
    let t = text(&o);
    assert_eq!(o.status.code(), Some(0), "{t}");
    assert!(t.contains(" agree, 0 disagree, 0 not judged"), "{t}");
    assert!(
        t.contains("every requested comparison was judged and agrees"),
        "{t}"
    );
}

/// Two runs (1 dof a side) cannot judge anything: exit 2, naming the groups and what to run.
#[test]
fn groups_that_cannot_be_judged_exit_two_and_say_how_to_run() {
    let tmp = tempfile::tempdir().unwrap();
    let scene = tiny_scene(tmp.path(), false);
    let o = validate(&[
        &scene,
        "--codes",
        "native,native",
        "--duration",
        "0.3",
        "--runs",
        "2",
        "--tolerance",
        "0.2",
    ]);
    let t = text(&o);
    assert_eq!(o.status.code(), Some(2), "{t}");
    assert!(
        t.contains("NOT JUDGED native vs native: tracer full_cell <v^2>"),
        "{t}"
    );
    assert!(t.contains("--runs 4"), "{t}");
    assert!(!t.contains("DISAGREE"), "{t}");
}

/// One code asked for statistics compares nothing: not a pass.
#[test]
fn statistics_of_a_single_code_are_not_a_pass() {
    let tmp = tempfile::tempdir().unwrap();
    let scene = tiny_scene(tmp.path(), false);
    let o = validate(&[
        &scene,
        "--codes",
        "native",
        "--duration",
        "0.1",
        "--runs",
        "1",
        "--tolerance",
        "0.2",
    ]);
    assert_eq!(o.status.code(), Some(2), "{}", text(&o));
}
