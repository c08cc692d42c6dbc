//! Ladder level 2: short trajectories. Four lower spheres and the tracer start from the same
//! placement in the three codes and fall onto the vibrating plate; their positions are
//! compared frame by frame. The codes differ in rounding and in details the contact model
//! leaves open (LIGGGHTS integrates in the plate frame, YADE's side wall is a polygon), so the
//! trajectories separate, and chaos amplifies the separation with every collision: the test
//! measures how fast, and checks that the first frames agree far better than a sphere size.

use crate::support;
use bilayer::codes::{liggghts, yade};
use bilayer::scene::{placement, presets, Arrangement, Scene};
use bilayer::trajectory::{Frame, TrajectoryHeader};

/// s46 reduced to four lower spheres and the tracer, recorded at 10 kHz from t = 0 for 40 ms.
fn few_spheres() -> Scene {
    let mut scene = presets::load("s46").unwrap();
    scene.lower_layer.arrangement = Arrangement::Random { count: 4 };
    scene.time.settle = 0.0;
    scene.time.transient = 0.0;
    scene.time.sample = 0.04;
    scene.sampling.fps = 10_000.0;
    scene.validate().unwrap();
    scene
}

fn native_frames(scene: &Scene) -> Vec<Frame> {
    let mut frames = Vec::new();
    let mut sink = |_: &TrajectoryHeader, f: &Frame| frames.push(f.clone());
    bilayer::dem::run(&scene.validated().unwrap(), 0, &mut sink, &mut |_| {}).unwrap();
    frames
}

/// Largest distance between the two codes' particle centres in each frame (m).
fn separation(a: &[Frame], b: &[Frame]) -> Vec<f64> {
    assert_eq!(a.len(), b.len(), "frame counts differ");
    a.iter()
        .zip(b)
        .map(|(fa, fb)| {
            fa.positions
                .iter()
                .zip(&fb.positions)
                .map(|(p, q)| {
                    ((p[0] - q[0]).powi(2) + (p[1] - q[1]).powi(2) + (p[2] - q[2]).powi(2)).sqrt()
                })
                .fold(0.0, f64::max)
        })
        .collect()
}

/// Prints the separation every 5 ms and checks the first 5 ms (the fall and the first plate
/// contacts) agree to 1e-3 of a lower radius (measured: LIGGGHTS 2e-8 m, YADE 6e-7 m), while
/// by the end the codes have parted by more than they agreed at first (the growth chaos
/// predicts; measured ~5e-5 m at 40 ms for both; equality would mean a test that compares a
/// code with itself).
fn check(code: &str, sep: &[f64], frame_interval: f64) {
    for (k, s) in sep.iter().enumerate().step_by(50) {
        println!(
            "{code} vs native: t = {:.4} s, max separation {s:.3e} m",
            k as f64 * frame_interval
        );
    }
    let early = (0.005 / frame_interval) as usize;
    let early_max = sep[..early].iter().cloned().fold(0.0, f64::max);
    let late_max = sep.iter().cloned().fold(0.0, f64::max);
    assert!(
        early_max < 1e-3 * 1.6e-3,
        "{code}: first 5 ms part by {early_max:.3e} m"
    );
    assert!(
        late_max > 10.0 * early_max,
        "{code}: separation hardly grows ({late_max:.3e} m)"
    );
}

#[test]
#[ignore = "needs liggghts"]
fn liggghts_short_trajectories_follow_native_then_part() {
    let Some(_) = support::require(&liggghts::LIGGGHTS) else {
        return;
    };
    let scene = few_spheres();
    let native = native_frames(&scene);
    let mut frames = Vec::new();
    let mut sink = |_: &TrajectoryHeader, f: &Frame| frames.push(f.clone());
    let start = placement::place(&scene, 0);
    liggghts::run_scene(&scene, &start, &liggghts::RunOptions::default(), &mut sink).unwrap();
    check(
        "LIGGGHTS",
        &separation(&native, &frames),
        scene.frame_interval(),
    );
}

#[test]
#[ignore = "needs yade"]
fn yade_short_trajectories_follow_native_then_part() {
    let Some(_) = support::require(&yade::YADE) else {
        return;
    };
    let scene = few_spheres();
    let native = native_frames(&scene);
    let mut frames = Vec::new();
    let mut sink = |_: &TrajectoryHeader, f: &Frame| frames.push(f.clone());
    let start = placement::place(&scene, 0);
    let opts = yade::RunOptions {
        binary: None,
        time_limit: std::time::Duration::from_secs(600),
        keep_dir: false,
    };
    yade::run_scene(&scene, &start, &opts, &mut sink).unwrap();
    check(
        "YADE",
        &separation(&native, &frames),
        scene.frame_interval(),
    );
}
