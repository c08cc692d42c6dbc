//! Ladder level 2: short trajectories. Four lower spheres (or four rigid dimers) and the
//! tracer start from the same placement in the three codes and fall onto the vibrating plate;
//! their positions are compared frame by frame. The codes differ in rounding and in details
//! the contact model leaves open (LIGGGHTS integrates in the plate frame, YADE's side wall is a
//! polygon, each code turns a rigid body its own way), so the trajectories separate, and chaos
//! amplifies the separation with every collision: the test measures how fast, and checks that
//! the first frames agree far better than a sphere size.

use crate::support;
use bilayer::codes::{liggghts, yade};
use bilayer::scene::{placement, presets, Arrangement, LowerBody, Scene};
use bilayer::trajectory::{Frame, TrajectoryHeader};

/// s46 reduced to four lower spheres and the tracer, recorded at 10 kHz from t = 0 for 40 ms.
fn few_spheres() -> Scene {
    few(4, None)
}

/// s46's cell with four rigid dimers (s = 4.0 mm, eight lower spheres), no virtual floor, and
/// the tracer, recorded at 10 kHz from t = 0 for 40 ms.
fn few_dimers() -> Scene {
    few(8, Some(LowerBody::RigidDimer { separation: 4.0e-3 }))
}

fn few(count: usize, body: Option<LowerBody>) -> Scene {
    let mut scene = presets::load("s46").unwrap();
    scene.lower_layer.arrangement = Arrangement::Random { count };
    scene.lower_layer.body = body;
    scene.virtual_floor.enabled = body.is_none();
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
    let early_max = parting(code, sep, frame_interval);
    assert!(
        early_max < 1e-3 * 1.6e-3,
        "{code}: first 5 ms part by {early_max:.3e} m"
    );
}

/// Prints the separation every 5 ms, checks that by the end the codes have parted by more
/// than ten times their largest separation over the first 5 ms, and returns that (m).
fn parting(code: &str, sep: &[f64], frame_interval: f64) -> f64 {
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
        late_max > 10.0 * early_max,
        "{code}: separation hardly grows ({late_max:.3e} m)"
    );
    early_max
}

/// The LIGGGHTS run of `scene` from its run-0 placement, checked against the native run.
fn liggghts_against_native(scene: &Scene) {
    let Some(_) = support::require(&liggghts::LIGGGHTS) else {
        return;
    };
    let native = native_frames(scene);
    let mut frames = Vec::new();
    let mut sink = |_: &TrajectoryHeader, f: &Frame| frames.push(f.clone());
    let start = placement::place(scene, 0);
    liggghts::run_scene(scene, &start, &liggghts::RunOptions::default(), &mut sink).unwrap();
    check(
        "LIGGGHTS",
        &separation(&native, &frames),
        scene.frame_interval(),
    );
}

/// The YADE run of `scene` from its run-0 placement, checked against the native run.
fn yade_against_native(scene: &Scene) {
    if let Some(sep) = yade_separation(scene) {
        check("YADE", &sep, scene.frame_interval());
    }
}

/// The largest separation of YADE's particles from the native run's in each frame (m), both
/// from the run-0 placement of `scene`; None where YADE is missing outside CI.
fn yade_separation(scene: &Scene) -> Option<Vec<f64>> {
    support::require(&yade::YADE)?;
    let native = native_frames(scene);
    let mut frames = Vec::new();
    let mut sink = |_: &TrajectoryHeader, f: &Frame| frames.push(f.clone());
    let start = placement::place(scene, 0);
    let opts = yade::RunOptions {
        binary: None,
        time_limit: std::time::Duration::from_secs(600),
        keep_dir: false,
    };
    yade::run_scene(scene, &start, &opts, &mut sink).unwrap();
    Some(separation(&native, &frames))
}

#[test]
#[ignore = "needs liggghts"]
fn liggghts_short_trajectories_follow_native_then_part() {
    liggghts_against_native(&few_spheres());
}

#[test]
#[ignore = "needs yade"]
fn yade_short_trajectories_follow_native_then_part() {
    yade_against_native(&few_spheres());
}

/// Rigid dimers: LIGGGHTS `fix rigid molecule` bodies against the native kick-rotate-kick.
#[test]
#[ignore = "needs liggghts"]
fn liggghts_rigid_dimer_trajectories_follow_native_then_part() {
    liggghts_against_native(&few_dimers());
}

/// Rigid dimers: YADE clumps against the native kick-rotate-kick. YADE turns an aspherical
/// body by Fincham's leapfrog of the angular momentum, whose orientation error is first order
/// in dt (docs/dimers.md 1.2: a free rotor's axis is 5.1e-5 rad off after 0.016 s at
/// dt = t_c/25 and 4.8e-6 rad at t_c/250). On a dimer tipped by the plate that makes the
/// trajectories part by 6.7e-6 m within 5 ms at the presets' dt (measured; LIGGGHTS, whose
/// fix rigid is second order, 1.9e-7 m). So the test checks what a first-order difference
/// implies: at dt = t_c/250 the first 5 ms agree to 1e-3 of a lower radius (measured
/// 5.1e-7 m), and the early separation falls at least 5-fold from t_c/25 to t_c/250 (measured
/// 13-fold; a second-order difference would fall 100-fold, a dt-independent one not at all).
#[test]
#[ignore = "needs yade"]
fn yade_rigid_dimer_trajectories_converge_on_native_as_dt_falls_then_part() {
    let (coarse, fine) = (few_dimers(), with_steps_per_collision(few_dimers(), 250.0));
    let Some(coarse_sep) = yade_separation(&coarse) else {
        return;
    };
    let coarse_early = parting("YADE t_c/25", &coarse_sep, coarse.frame_interval());
    let fine_sep = yade_separation(&fine).unwrap();
    let fine_early = parting("YADE t_c/250", &fine_sep, fine.frame_interval());
    println!("YADE rigid dimers, first 5 ms: {coarse_early:.3e} m at t_c/25, {fine_early:.3e} m at t_c/250");
    assert!(
        fine_early < 1e-3 * 1.6e-3,
        "YADE at t_c/250: first 5 ms part by {fine_early:.3e} m"
    );
    assert!(
        coarse_early > 5.0 * fine_early,
        "YADE: the early separation hardly falls with dt ({coarse_early:.3e} m at t_c/25, \
         {fine_early:.3e} m at t_c/250)"
    );
}

/// `scene` at dt = t_c / `steps`.
fn with_steps_per_collision(mut scene: Scene, steps: f64) -> Scene {
    scene.time.steps_per_collision = Some(steps);
    scene.time.dt = None;
    scene.validate().unwrap();
    scene
}
