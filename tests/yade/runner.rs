//! The runner's errors, with shell scripts standing in for YADE.

use super::preset;
use bilayer::codes::yade::{self, RunOptions};
use bilayer::scene::placement;
use bilayer::trajectory::{Frame, TrajectoryHeader};
use std::path::PathBuf;
use std::time::Duration;

/// A shell script standing in for YADE, in its own directory (kept alive by the TempDir).
fn fake_yade(body: &str) -> (tempfile::TempDir, PathBuf) {
    use std::os::unix::fs::PermissionsExt;
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("yade");
    std::fs::write(&path, format!("#!/bin/sh\n{body}\n")).unwrap();
    std::fs::set_permissions(&path, std::fs::Permissions::from_mode(0o755)).unwrap();
    (dir, path)
}

fn run_with(binary: PathBuf, limit_s: u64) -> Result<yade::YadeRun, yade::YadeError> {
    let mut scene = preset("s46");
    (scene.time.settle, scene.time.transient, scene.time.sample) = (0.0, 0.0, 0.01);
    let opts = RunOptions {
        binary: Some(binary),
        time_limit: Duration::from_secs(limit_s),
        keep_dir: false,
    };
    let mut sink = |_: &TrajectoryHeader, _: &Frame| panic!("no frame may reach the sink");
    yade::run_scene(&scene, &placement::place(&scene, 0), &opts, &mut sink)
}

#[test]
fn python_traceback_is_shown() {
    let (_dir, yade) = fake_yade(
        "echo 'Traceback (most recent call last):' >&2\n\
         echo '  File \"s46.py\", line 3, in <module>' >&2\n\
         echo \"NameError: name 'Wal' is not defined\" >&2\nexit 1",
    );
    let err = run_with(yade, 30).unwrap_err();
    let text = err.to_string();
    assert!(matches!(err, yade::YadeError::Rejected { .. }), "{text}");
    assert!(
        text.contains("NameError: name 'Wal'") && text.contains("yade.log"),
        "{text}"
    );
}

#[test]
fn run_without_the_done_marker_is_incomplete() {
    let (_dir, yade) = fake_yade(
        "echo 'BILAYER_TIMING sample_wall_s=1 sample_steps=1 total_wall_s=1 total_steps=1'",
    );
    let err = run_with(yade, 30).unwrap_err();
    assert!(
        matches!(
            err,
            yade::YadeError::Incomplete {
                status: Some(0),
                ..
            }
        ),
        "{err}"
    );
    assert!(err.to_string().contains("incomplete"), "{err}");
}

#[test]
fn short_frame_file_is_refused_before_any_frame_is_used() {
    let (_dir, yade) = fake_yade(
        "printf 'step,time,id,x,y,z,vx,vy,vz\\n0,0,0,0,0,0,0,0,0\\n' > frames.csv\n\
         echo 'BILAYER_TIMING sample_wall_s=1 sample_steps=1 total_wall_s=1 total_steps=1'\n\
         echo 'BILAYER_DONE frames=1 plate_error_m=0'",
    );
    let err = run_with(yade, 30).unwrap_err();
    assert!(
        matches!(err, yade::YadeError::WrongLength { found: 1, .. }),
        "{err}"
    );
}

#[test]
fn time_limit_kills_the_run() {
    let (_dir, yade) = fake_yade("exec sleep 20");
    let err = run_with(yade, 1).unwrap_err();
    assert!(err.to_string().contains("time limit of 1 s"), "{err}");
}

#[test]
fn missing_binary_is_reported_with_its_path() {
    let err = run_with(PathBuf::from("/nonexistent/yade"), 30).unwrap_err();
    assert!(err.to_string().contains("/nonexistent/yade"), "{err}");
}
