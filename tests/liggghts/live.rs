//! Live runs of the LIGGGHTS binary (skipped with a reason where it is not installed).

use crate::support;
use bilayer::codes::liggghts::{
    expected_frames, plate_motion, run_impact, run_scene, LiggghtsError, RunOptions, LIGGGHTS,
};
use bilayer::codes::process::ExternalError;
use bilayer::contact::PairKind;
use bilayer::impact::setup::ImpactOutcome;
use bilayer::scene::{placement, presets, Scene};
use bilayer::trajectory::{Frame, TrajectoryHeader};
use std::time::Duration;

/// s46 with a 0.05 s settle and a 0.05 s sample.
fn short_s46() -> Scene {
    support::shortened("s46", 0.05, 0.05)
}

/// Head-on impacts of every pair of s46 at v_n = 0.1 m/s give the set restitution and
/// collision time, to within what the time step explains.
///
/// LIGGGHTS's velocity Verlet evaluates the damping force with the half-step velocity, a lag of
/// dt / 2, and a clipped contact ends between two steps: both are errors of first order in
/// dt / t_c. So the tolerance is one step's share of the contact, dt / t_c (4 % at the scene's
/// dt = t_c / 25), and to show that the remaining difference *is* the time step, the same
/// impacts at dt / 8 must come within dt / (8 t_c) = 0.5 %.
#[test]
#[ignore = "needs liggghts"]
fn liggghts_binary_collisions_match_set_restitution() {
    let Some(binary) = support::require(&LIGGGHTS) else {
        return;
    };
    let scene = presets::load("s46").unwrap();
    let t_c = scene.contact.collision_time;
    let mut rows = Vec::new();
    for refinement in [1.0, 8.0] {
        for kind in PairKind::ALL {
            let mut setup = scene.validated().unwrap().impact_setup(kind, 0.1, 0.0);
            setup.dt /= refinement;
            let out = run_impact(&binary, &setup).unwrap();
            rows.push((kind, setup.dt, setup.params.restitution, out));
        }
    }
    let table: String = rows
        .iter()
        .map(|(k, dt, e, out)| {
            format!(
                "{k:?} dt {dt:.1e} s: e set {e}, LIGGGHTS {:.5}; t_c {:.4e} s (set {t_c:e}); \
                 max overlap {:.3e} m\n",
                out.restitution, out.contact_time, out.max_overlap
            )
        })
        .collect();
    println!("{table}");
    for (kind, dt, e_set, out) in &rows {
        let tolerance = dt / t_c;
        let e_err = (out.restitution / e_set - 1.0).abs();
        let t_err = (out.contact_time / t_c - 1.0).abs();
        assert!(
            e_err < tolerance,
            "{kind:?} at dt {dt:e}: restitution off by {e_err:.4}:\n{table}"
        );
        assert!(
            t_err < tolerance,
            "{kind:?} at dt {dt:e}: contact time off by {t_err:.4}:\n{table}"
        );
    }
}

/// Tangential impulse / normal impulse and w' r / (v_t - v_t') of an oblique sphere-plate
/// impact of s46 at v_n = 0.1 m/s.
fn oblique_impact(binary: &std::path::Path, v_t: f64) -> (f64, f64, ImpactOutcome) {
    let scene = presets::load("s46").unwrap();
    let v_n = 0.1;
    let setup = scene
        .validated()
        .unwrap()
        .impact_setup(PairKind::LowerPlate, v_n, v_t);
    let out = run_impact(binary, &setup).unwrap();
    // contact-point slip after = v_t' - w' r
    let v_t_after = out.tangential_ratio * v_t + out.spin * setup.radius1;
    let friction = (v_t - v_t_after) / ((1.0 + out.restitution) * v_n);
    let spin_ratio = out.spin * setup.radius1 / (v_t - v_t_after);
    (friction, spin_ratio, out)
}

/// An oblique impact that slides from its first step (v_t = 2 m/s: k_t v_t dt > mu F_n at
/// once): LIGGGHTS caps the tangential force at mu F_n, so the tangential impulse is mu times
/// the normal one, m (v_t - v_t') = mu m (1 + e) v_n, and the torque of that force about the
/// centre spins the solid sphere to w' r = 5/2 (v_t - v_t') (lever r - delta/2: 1e-4 off).
#[test]
#[ignore = "needs liggghts"]
fn liggghts_sliding_impact_obeys_coulomb() {
    let Some(binary) = support::require(&LIGGGHTS) else {
        return;
    };
    let (friction, spin_ratio, out) = oblique_impact(&binary, 2.0);
    let mu = 0.3;
    assert!(
        (friction / mu - 1.0).abs() < 0.01,
        "impulse ratio {friction}, mu {mu}: {out:?}"
    );
    assert!(
        (spin_ratio / 2.5 - 1.0).abs() < 0.001,
        "w' r / dv_t = {spin_ratio}: {out:?}"
    );
    assert!(
        out.tangential_ratio > 0.0,
        "still sliding forwards: {out:?}"
    );
}

/// A LIGGGHTS quirk the native engine must reproduce: at v_t = 0.5 m/s the first contact step
/// sticks (k_t v_t dt < mu F_n), and LIGGGHTS then adds the damping -gamma_t v_t *after* the
/// Coulomb test: for that one step |F_t| is about gamma_t v_t, five times mu F_n. The
/// tangential impulse then exceeds the Coulomb one, mu m (1 + e) v_n, by about gamma_t v_t dt
/// (17 % here); the rest of the contact slides at |F_t| = mu F_n.
#[test]
#[ignore = "needs liggghts"]
fn liggghts_sticking_step_damping_exceeds_coulomb() {
    let Some(binary) = support::require(&LIGGGHTS) else {
        return;
    };
    let v_t = 0.5;
    let (friction, _, out) = oblique_impact(&binary, v_t);
    let setup = presets::load("s46")
        .unwrap()
        .validated()
        .unwrap()
        .impact_setup(PairKind::LowerPlate, 0.1, v_t);
    let p = setup.params;
    let coulomb_impulse = p.mu * setup.mass1 * (1.0 + out.restitution) * 0.1;
    let predicted = p.mu * (1.0 + p.gamma_t * v_t * setup.dt / coulomb_impulse);
    assert!(
        friction > 1.1 * p.mu,
        "no excess over Coulomb: {friction}, mu {}: {out:?}",
        p.mu
    );
    assert!(
        (friction / predicted - 1.0).abs() < 0.01,
        "impulse ratio {friction}, predicted {predicted} (mu {}): {out:?}",
        p.mu
    );
}

/// A tracer hitting a frozen lower sphere (fz): the lower sphere is infinitely heavy and not
/// integrated, and the restitution is still the set one (tolerance dt / t_c, as above).
#[test]
#[ignore = "needs liggghts"]
fn liggghts_impact_on_frozen_sphere_matches_set_restitution() {
    let Some(binary) = support::require(&LIGGGHTS) else {
        return;
    };
    let scene = presets::load("fz").unwrap();
    let setup = scene
        .validated()
        .unwrap()
        .impact_setup(PairKind::LowerTracer, 0.1, 0.0);
    assert!(setup.mass2.is_infinite());
    let out = run_impact(&binary, &setup).unwrap();
    let (e, t_c) = (setup.params.restitution, scene.contact.collision_time);
    let tolerance = setup.dt / t_c;
    assert!(
        (out.restitution / e - 1.0).abs() < tolerance,
        "e {} set {e}: {out:?}",
        out.restitution
    );
    assert!(
        (out.contact_time / t_c - 1.0).abs() < tolerance,
        "t_c {}: {out:?}",
        out.contact_time
    );
}

#[test]
#[ignore = "needs liggghts"]
fn liggghts_short_s46_run_gives_frames() {
    if support::require(&LIGGGHTS).is_none() {
        return;
    }
    let scene = short_s46();
    let placed = placement::place(&scene, 0);
    let mut frames: Vec<Frame> = Vec::new();
    let mut sink = |h: &TrajectoryHeader, f: &Frame| {
        assert_eq!(h.n_lower, 46);
        frames.push(f.clone());
    };
    let opts = RunOptions {
        time_limit: Duration::from_secs(300),
        ..RunOptions::default()
    };
    let run = run_scene(&scene, &placed, &opts, &mut sink).unwrap();
    println!(
        "LIGGGHTS {:?}: {} steps in {:.3} s loop time, {:.3e} s/step, {} frames",
        run.version,
        run.steps(),
        run.loop_seconds(),
        run.seconds_per_step(),
        run.frames
    );
    assert_eq!(run.frames, expected_frames(&scene));
    assert_eq!(frames.len() as u64, run.frames);
    let expected_steps = scene.steps_for(0.05) * 2;
    assert_eq!(run.steps(), expected_steps);
    let r_cell = scene.cell_radius().unwrap();
    // Heights are lab-frame: above the moving plate z_p(t) by a radius less at most a few
    // micrometres of overlap (the plate moves by 0.14 mm, so a missing or wrong frame
    // conversion puts resting spheres deep in it), and some sphere touches it.
    let mut lowest_over_plate = f64::INFINITY;
    for (
        k,
        Frame {
            time: t,
            positions: pos,
            velocities: vel,
            ..
        },
    ) in frames.iter().enumerate()
    {
        let (z_p, _) = plate_motion(&scene, *t);
        let t_expected =
            (scene.steps_for(0.05) + k as u64 * scene.frame_stride()) as f64 * scene.dt();
        assert!((t - t_expected).abs() < 1e-12, "frame {k} at {t} s");
        for (i, (p, v)) in pos.iter().zip(vel).enumerate() {
            let r = if i < 46 { 0.0016 } else { 0.00238 };
            let rho = (p[0] * p[0] + p[1] * p[1]).sqrt();
            assert!(
                rho < r_cell - 0.9 * r,
                "frame {k} sphere {i} outside the cell: {p:?}"
            );
            let over_plate = p[2] - z_p - r;
            lowest_over_plate = lowest_over_plate.min(over_plate);
            assert!(
                over_plate > -5e-6,
                "frame {k} sphere {i} in the plate: {p:?}, z_p {z_p}"
            );
            assert!(p[2] < 0.05, "frame {k} sphere {i} flew off: {p:?}");
            assert!(
                v.iter().all(|c| c.abs() < 1.0),
                "frame {k} sphere {i} too fast: {v:?}"
            );
        }
        // The tracer rides on the layer or on the virtual floor.
        let floor = z_p + scene.floor_offset() + 0.00238;
        assert!(
            pos[46][2] > floor - 5e-6,
            "frame {k}: tracer under the floor"
        );
    }
    assert!(
        lowest_over_plate < 5e-6,
        "no sphere ever touched the plate: {lowest_over_plate}"
    );
}

#[test]
#[ignore = "needs liggghts"]
fn liggghts_time_limit_is_an_error_not_a_result() {
    if support::require(&LIGGGHTS).is_none() {
        return;
    }
    let scene = short_s46();
    let opts = RunOptions {
        time_limit: Duration::from_millis(1),
        ..RunOptions::default()
    };
    let mut count = 0;
    let err = run_scene(
        &scene,
        &placement::place(&scene, 0),
        &opts,
        &mut |_: &TrajectoryHeader, _: &Frame| count += 1,
    )
    .unwrap_err();
    assert!(
        matches!(err, LiggghtsError::External(ExternalError::TimedOut { .. })),
        "{err}"
    );
    assert_eq!(count, 0);
    assert!(err.to_string().contains("time limit"), "{err}");
}

/// Through `mpirun -np 2`, with no unrecorded phase: the first frame is the placement itself,
/// at rest in the lab (the deck's plate-frame start converted back), in particle order.
#[test]
#[ignore = "needs liggghts"]
fn liggghts_two_processes_first_frame_is_the_placement() {
    if support::require(&LIGGGHTS).is_none() {
        return;
    }
    let mut scene = presets::load("s46").unwrap();
    scene.drive.phase = 0.7;
    scene.time.settle = 0.0;
    scene.time.transient = 0.0;
    scene.time.sample = 0.005;
    let placed = placement::place(&scene, 0);
    let mut first: Option<Frame> = None;
    let mut sink = |_: &TrajectoryHeader, f: &Frame| {
        first.get_or_insert_with(|| f.clone());
    };
    let opts = RunOptions {
        np: 2,
        time_limit: Duration::from_secs(120),
        ..RunOptions::default()
    };
    let run = run_scene(&scene, &placed, &opts, &mut sink).unwrap();
    assert_eq!(run.frames, expected_frames(&scene));
    assert!(
        run.loop_times.iter().all(|t| t.procs == 2),
        "{:?}",
        run.loop_times
    );
    let first = first.unwrap();
    assert_eq!(first.step, 0);
    for (i, (p, q)) in first.positions.iter().zip(&placed.positions).enumerate() {
        let d = (0..3).map(|a| (p[a] - q[a]).abs()).fold(0.0, f64::max);
        assert!(d < 1e-15, "particle {i}: frame {p:?}, placement {q:?}");
    }
    for (i, v) in first.velocities.iter().enumerate() {
        assert!(
            v.iter().all(|c| c.abs() < 1e-15),
            "particle {i} not at rest: {v:?}"
        );
    }
}

/// While LIGGGHTS runs, the progress callback hears the step it has reached, from its thermo
/// lines and dump frames: more than once before the end, never beyond the run's steps, never
/// backwards.
#[test]
#[ignore = "needs liggghts"]
fn liggghts_run_reports_its_progress_while_it_runs() {
    if support::require(&LIGGGHTS).is_none() {
        return;
    }
    let scene = support::shortened("s46", 0.05, 0.8);
    let total = bilayer::dem::total_steps(&scene);
    let mut steps = Vec::new();
    let run = bilayer::codes::liggghts::run_scene_with_progress(
        &scene,
        &placement::place(&scene, 0),
        &RunOptions::default(),
        &mut |_: &TrajectoryHeader, _: &Frame| {},
        &mut |step| steps.push(step),
    )
    .unwrap();
    assert_eq!(run.steps(), total);
    support::assert_progress_heard(&steps, total);
}
