//! Two `bilayer reference regenerate` of the same reference at once: the second refuses, naming
//! the first one's process id (or, with --wait, waits for it), and the reference left is
//! complete and consistent.

use crate::outputs::names;
use bilayer::codes::Code;
use bilayer::reference::{load, reference_dir, scene_for};
use std::path::Path;
use std::process::Output;

/// Recorded seconds per run: the whole regeneration (2 s settle, 1 s transient of s46 first)
/// takes seconds, far longer than the two processes take to start.
const DURATION: &str = "0.2";

/// Starts two regenerations of s46 native under `root` at once (with `extra` arguments);
/// returns their process ids, exit statuses (success) and standard errors.
fn race(root: &Path, extra: &[&str]) -> ([u32; 2], [bool; 2], [String; 2]) {
    let duration: f64 = DURATION.parse().unwrap();
    let spawn = || {
        super::plans::command(root, 1, duration, extra)
            .spawn()
            .unwrap()
    };
    let (a, b) = (spawn(), spawn());
    let pids = [a.id(), b.id()];
    let outputs: [Output; 2] = [a.wait_with_output().unwrap(), b.wait_with_output().unwrap()];
    let ok = outputs.each_ref().map(|o| o.status.success());
    let stderr = outputs
        .each_ref()
        .map(|o| String::from_utf8_lossy(&o.stderr).into_owned());
    (pids, ok, stderr)
}

/// The reference under `root` holds every file, nothing is left beside it, and its provenance
/// is that of the regenerated scene.
fn assert_complete(root: &Path) {
    let dir = reference_dir(root, "s46", Code::Native).unwrap();
    assert_eq!(
        names(&dir),
        [
            "pdf.csv",
            "provenance.json",
            "recorder.json",
            "stats.csv",
            "summary.json"
        ]
    );
    assert_eq!(
        names(dir.parent().unwrap()),
        ["native"],
        "temporaries or lock left"
    );
    let stored = load(&dir).unwrap();
    let scene = scene_for("s46", DURATION.parse().unwrap()).unwrap();
    let p = &stored.provenance;
    assert_eq!(
        (p.scene_sha256.as_str(), p.code.as_str(), p.runs),
        (scene.hash_hex().as_str(), "native", 1)
    );
    assert!(p.frames > 0 && !stored.estimates.is_empty());
}

#[test]
fn a_second_regeneration_of_the_same_reference_refuses_naming_the_first() {
    let root = tempfile::tempdir().unwrap();
    let (pids, ok, stderr) = race(root.path(), &[]);
    assert_eq!(
        ok.iter().filter(|&&s| s).count(),
        1,
        "exactly one regeneration must succeed: {ok:?}\n{stderr:#?}"
    );
    let (winner, loser) = if ok[0] { (0, 1) } else { (1, 0) };
    assert!(
        stderr[loser].contains(&format!("pid {}", pids[winner]))
            && stderr[loser].contains("another bilayer process"),
        "the refusal must name the running regeneration (pid {}): {}",
        pids[winner],
        stderr[loser]
    );
    assert_complete(root.path());
}

#[test]
fn with_wait_the_second_regeneration_waits_for_the_first_and_both_succeed() {
    let root = tempfile::tempdir().unwrap();
    let (pids, ok, stderr) = race(root.path(), &["--wait"]);
    assert_eq!(ok, [true, true], "{stderr:#?}");
    let waited: Vec<usize> = (0..2).filter(|&k| stderr[k].contains("waiting")).collect();
    assert_eq!(waited.len(), 1, "exactly one waits: {stderr:#?}");
    let (second, first) = (waited[0], 1 - waited[0]);
    assert!(
        stderr[second].contains(&format!("pid {}", pids[first])),
        "{}",
        stderr[second]
    );
    assert_complete(root.path());
}
