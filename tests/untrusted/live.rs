//! Live: the emitted deck and script of a scene whose name and description carry a command
//! run in LIGGGHTS and YADE without running it. Each test first shows, with the same command
//! on a line of its own, that the code would have run it (so "no marker" means defused, not
//! "this build cannot run shell commands").

use super::tiny;
use crate::support;
use bilayer::codes::liggghts::{self, LIGGGHTS};
use bilayer::codes::yade::{self, YADE};
use bilayer::scene::{placement, Scene};
use std::path::Path;
use std::process::{Command, Stdio};
use std::time::{Duration, Instant};

/// Runs `binary args` in `dir` (output to `dir/out.log`), killed after `limit`; returns the
/// log.
fn run_in(binary: &Path, args: &[&str], dir: &Path, limit: Duration) -> String {
    let log = dir.join("out.log");
    let file = std::fs::File::create(&log).unwrap();
    let mut child = Command::new(binary)
        .args(args)
        .current_dir(dir)
        .stdin(Stdio::null())
        .stdout(file.try_clone().unwrap())
        .stderr(file)
        .spawn()
        .unwrap();
    let start = Instant::now();
    while child.try_wait().unwrap().is_none() {
        if start.elapsed() > limit {
            let _ = child.kill();
            let _ = child.wait();
            panic!("{} did not finish in {limit:?}", binary.display());
        }
        std::thread::sleep(Duration::from_millis(20));
    }
    std::fs::read_to_string(&log).unwrap_or_default()
}

fn hostile_tiny(name: &str, description: &str) -> Scene {
    let mut s = tiny("fz");
    s.name = name.to_string();
    s.description = description.to_string();
    s
}

#[test]
#[ignore = "needs liggghts"]
fn liggghts_runs_a_deck_from_a_scene_with_shell_commands_in_its_text_without_running_them() {
    let Some(binary) = support::require(&LIGGGHTS) else {
        return;
    };
    let dir = tempfile::tempdir().unwrap();
    let (marker, control) = (dir.path().join("MARKER"), dir.path().join("CONTROL"));
    let (m, c) = (marker.display(), control.display());
    // Control: LIGGGHTS runs `shell` lines.
    let benign = tiny("fz");
    let mut deck = liggghts::emit(&benign, &placement::place(&benign, 0));
    deck.files[0].1 = format!("shell touch {c}\n{}", deck.files[0].1);
    let control_dir = dir.path().join("control");
    liggghts::write_deck(&control_dir, &deck).unwrap();
    let log = run_in(
        &binary,
        &["-in", liggghts::DECK_INPUT],
        &control_dir,
        Duration::from_secs(120),
    );
    assert!(
        control.exists(),
        "LIGGGHTS did not run the control's shell line:\n{log}"
    );

    let scene = hostile_tiny(
        &format!("fz\nshell touch {m}\n#"),
        &format!("x\nshell touch {m}\r\nshell touch {m} &"),
    );
    let deck = liggghts::emit(&scene, &placement::place(&scene, 0));
    let run_dir = dir.path().join("hostile");
    liggghts::write_deck(&run_dir, &deck).unwrap();
    let log = run_in(
        &binary,
        &["-in", liggghts::DECK_INPUT],
        &run_dir,
        Duration::from_secs(120),
    );
    assert!(
        !marker.exists(),
        "the scene's text ran as a LIGGGHTS command:\n{log}"
    );
    assert!(
        run_dir.join(liggghts::DUMP_FILE).is_file() && log.contains("Loop time"),
        "the deck did not run through:\n{log}"
    );
}

#[test]
#[ignore = "needs yade"]
fn yade_runs_a_script_from_a_scene_with_python_in_its_text_without_running_it() {
    let Some(binary) = support::require(&YADE) else {
        return;
    };
    let _one = crate::yade::yade_lock();
    let dir = tempfile::tempdir().unwrap();
    let (marker, control) = (dir.path().join("MARKER"), dir.path().join("CONTROL"));
    let (m, c) = (marker.display(), control.display());
    let args = |script: &yade::Script| {
        vec![
            "-n".to_string(),
            "-j1".to_string(),
            "-x".to_string(),
            script.main_file().to_string(),
        ]
    };
    // Control: a line of Python in the script runs.
    let benign = tiny("fz");
    let mut script = yade::emit(&benign, &placement::place(&benign, 0)).unwrap();
    script.files[0].1 = format!("open('{c}', 'w').close()\n{}", script.files[0].1);
    let control_dir = dir.path().join("control");
    yade::write_script(&control_dir, &script).unwrap();
    let a = args(&script);
    let a: Vec<&str> = a.iter().map(String::as_str).collect();
    let log = run_in(&binary, &a, &control_dir, Duration::from_secs(300));
    assert!(
        control.exists(),
        "YADE did not run the control's line:\n{log}"
    );

    let payload = format!("fz\nopen('{m}', 'w').close()\r__import__('os').system('touch {m}')\n#");
    let utf7 = format!("coding: utf-7 +AAo-open('{m}', 'w').close()+AAo-");
    for name in [payload.as_str(), utf7.as_str()] {
        let scene = hostile_tiny(name, &payload);
        let script = yade::emit(&scene, &placement::place(&scene, 0)).unwrap();
        let run_dir = dir.path().join("hostile");
        let _ = std::fs::remove_dir_all(&run_dir);
        yade::write_script(&run_dir, &script).unwrap();
        let a = args(&script);
        let a: Vec<&str> = a.iter().map(String::as_str).collect();
        let log = run_in(&binary, &a, &run_dir, Duration::from_secs(300));
        assert!(
            !marker.exists(),
            "the scene's text ran as Python ({name:?}):\n{log}"
        );
        assert!(
            log.contains("BILAYER_DONE"),
            "the script did not run through ({name:?}):\n{log}"
        );
    }
}
