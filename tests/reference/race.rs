//! Two `bilayer reference regenerate` of the same reference at once: the second refuses, naming
//! the first one's process id, and the reference left is complete and consistent.

use crate::outputs::names;
use bilayer::ensemble::Code;
use bilayer::reference::{load, reference_dir, scene_for};
use std::process::{Command, Stdio};

/// Recorded seconds per run: the whole regeneration (2 s settle, 1 s transient of s46 first)
/// takes seconds, far longer than the two processes take to start.
const DURATION: &str = "0.2";

#[test]
fn a_second_regeneration_of_the_same_reference_refuses_naming_the_first() {
    let root = tempfile::tempdir().unwrap();
    let spawn = || {
        Command::new(env!("CARGO_BIN_EXE_bilayer"))
            .args([
                "reference",
                "regenerate",
                "--scene",
                "s46",
                "--code",
                "native",
            ])
            .args(["--duration", DURATION, "--runs", "1", "--root"])
            .arg(root.path())
            .stdout(Stdio::piped())
            .stderr(Stdio::piped())
            .spawn()
            .unwrap()
    };
    let (a, b) = (spawn(), spawn());
    let pids = [a.id(), b.id()];
    let outputs = [a.wait_with_output().unwrap(), b.wait_with_output().unwrap()];
    let stderr: Vec<String> = outputs
        .iter()
        .map(|o| String::from_utf8_lossy(&o.stderr).into_owned())
        .collect();
    let ok: Vec<bool> = outputs.iter().map(|o| o.status.success()).collect();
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
    let dir = reference_dir(root.path(), "s46", Code::Native).unwrap();
    assert_eq!(
        names(&dir),
        ["pdf.csv", "provenance.json", "stats.csv", "summary.json"]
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
