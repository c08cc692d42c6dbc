//! Short live runs of whole scenes.

use super::{preset, yade_lock};
use crate::support;
use bilayer::codes::yade::{self, RunOptions, YADE};
use bilayer::scene::placement;
use bilayer::trajectory::{Frame, TrajectoryHeader};
use std::time::Duration;

/// The installed YADE, under a limit of `limit_s` wall seconds, its directory removed.
fn options(limit_s: u64) -> RunOptions {
    RunOptions {
        binary: None,
        time_limit: Duration::from_secs(limit_s),
        keep_dir: false,
    }
}

#[test]
#[ignore = "needs yade"]
fn yade_short_s46_run_gives_frames() {
    let Some(_) = support::require(&YADE) else {
        return;
    };
    let _one = yade_lock();
    let mut scene = preset("s46");
    (scene.time.settle, scene.time.transient, scene.time.sample) = (0.05, 0.0, 0.05);
    let placement = placement::place(&scene, 0);
    let opts = options(300);
    let (r_cell, r_low) = (scene.cell_radius().unwrap(), scene.species.lower.radius());
    let mut frames = Vec::new();
    let mut sink = |_: &TrajectoryHeader, f: &Frame| frames.push(f.clone());
    let run = yade::run_scene(&scene, &placement, &opts, &mut sink).unwrap();
    let expected = scene.steps_for(0.05) / scene.frame_stride() + 1;
    eprintln!(
        "YADE {:?}: {} frames, sample {:.3} s for {} steps = {:.2e} s/step; total {:.3} s, {} steps; process {:.2} s",
        run.version,
        run.frames,
        run.sample_wall_seconds,
        run.sample_steps,
        run.seconds_per_step(),
        run.total_wall_seconds,
        run.total_steps,
        run.process_wall_seconds
    );
    assert_eq!((run.frames, frames.len() as u64), (expected, expected));
    assert_eq!(run.sample_steps, scene.steps_for(0.05));
    assert!(
        run.plate_error.abs() < 1e-9,
        "plate off its sine by {} m",
        run.plate_error
    );
    assert!(
        run.log_path.is_none() && run.run_dir.is_none(),
        "the run dir was removed"
    );
    let stride = scene.frame_stride();
    for (k, f) in frames.iter().enumerate() {
        assert_eq!(f.step, scene.steps_for(0.05) + k as u64 * stride);
        assert!(
            (f.time - f.step as f64 * scene.dt()).abs() < 1e-12,
            "time {}",
            f.time
        );
        for (i, (p, v)) in f.positions.iter().zip(&f.velocities).enumerate() {
            let r = (p[0] * p[0] + p[1] * p[1]).sqrt();
            let radius = if i < placement.n_lower {
                r_low
            } else {
                scene.species.tracer.radius()
            };
            assert!(
                r <= r_cell - radius + 1e-5,
                "frame {k} particle {i} outside the cell: r = {r}"
            );
            assert!(
                p[2] > radius * 0.9 - 2e-4 && p[2] < 0.03,
                "frame {k} particle {i}: z = {}",
                p[2]
            );
            assert!(
                v.iter().all(|c| c.abs() < 1.0),
                "frame {k} particle {i}: v = {v:?}"
            );
        }
    }
    let tracer_z = frames.last().unwrap().positions[placement.n_lower][2];
    assert!(
        tracer_z > scene.floor_offset() + scene.species.tracer.radius() - 1e-5,
        "tracer below the virtual floor: z = {tracer_z}"
    );
}

#[test]
#[ignore = "needs yade"]
fn yade_short_fz_run_moves_the_frozen_layer_with_the_plate() {
    let Some(_) = support::require(&YADE) else {
        return;
    };
    let _one = yade_lock();
    let mut scene = preset("fz");
    (scene.time.settle, scene.time.transient, scene.time.sample) = (0.01, 0.0, 0.02);
    let placement = placement::place(&scene, 0);
    let opts = options(300);
    let (lx, ly) = scene.periods().unwrap();
    let (a, w) = (scene.drive.amplitude(scene.gravity), scene.drive.omega());
    let mut frames = 0;
    let mut sink = |_: &TrajectoryHeader, f: &Frame| {
        frames += 1;
        let z_plate = a * (w * f.time).sin();
        for (i, p) in f.positions.iter().enumerate() {
            assert!(
                (0.0..lx).contains(&p[0]) && (0.0..ly).contains(&p[1]),
                "{i}: {p:?} not wrapped"
            );
            if i < placement.n_lower {
                let dz = p[2] - placement.positions[i][2] - z_plate;
                assert!(
                    dz.abs() < 1e-9,
                    "frozen sphere {i} off the plate's motion by {dz} m"
                );
                assert_eq!(
                    (p[0], p[1]),
                    (placement.positions[i][0], placement.positions[i][1])
                );
            }
        }
        let tracer = f.positions[placement.n_lower];
        assert!(
            tracer[2] > 0.003 && tracer[2] < 0.03,
            "tracer z = {}",
            tracer[2]
        );
    };
    let run = yade::run_scene(&scene, &placement, &opts, &mut sink).unwrap();
    let expected = scene.steps_for(0.02) / scene.frame_stride() + 1;
    assert_eq!((run.frames, frames), (expected, expected as usize));
    eprintln!("fz: {:.2e} s/step", run.seconds_per_step());
}

#[test]
#[ignore = "needs yade"]
fn yade_plate_frame_run_is_the_lab_run_seen_from_the_plate() {
    let Some(_) = support::require(&YADE) else {
        return;
    };
    let _one = yade_lock();
    let mut lab = preset("s46");
    (lab.time.settle, lab.time.transient, lab.time.sample) = (0.0, 0.0, 0.005);
    // Phase pi/2: the plate is at rest at t = 0, so both frames start from the same lab state.
    lab.drive.phase = std::f64::consts::FRAC_PI_2;
    let mut plate = lab.clone();
    plate.drive.frame = bilayer::scene::Frame::Plate;
    let placement = placement::place(&lab, 0);
    let opts = options(120);
    let mut runs = [Vec::new(), Vec::new()];
    for (scene, frames) in [&lab, &plate].into_iter().zip(runs.iter_mut()) {
        let mut sink = |_: &TrajectoryHeader, f: &Frame| frames.push(f.clone());
        yade::run_scene(scene, &placement, &opts, &mut sink).unwrap();
    }
    let (a, w, phase) = (
        lab.drive.amplitude(lab.gravity),
        lab.drive.omega(),
        lab.drive.phase,
    );
    for (l, p) in runs[0].iter().zip(&runs[1]) {
        let z_plate = a * (w * l.time + phase).sin();
        // The plate's velocity is YADE's mid-step value, like the spheres'.
        let v_plate = a * w * (w * (l.time - 0.5 * lab.dt()) + phase).cos();
        for (i, ((pl, vl), (pp, vp))) in l
            .positions
            .iter()
            .zip(&l.velocities)
            .zip(p.positions.iter().zip(&p.velocities))
            .enumerate()
        {
            assert!(
                (pp[2] - (pl[2] - z_plate)).abs() < 1e-9,
                "t {} particle {i}: z {} vs {}",
                l.time,
                pp[2],
                pl[2]
            );
            assert!(
                (vp[2] - (vl[2] - v_plate)).abs() < 1e-6,
                "t {} particle {i}: vz {} vs {}",
                l.time,
                vp[2],
                vl[2]
            );
            assert!(
                (pp[0] - pl[0]).abs() < 1e-9 && (vp[0] - vl[0]).abs() < 1e-6,
                "particle {i}: x differs"
            );
        }
    }
}

/// While YADE runs, the progress callback hears the step it has reached, from the rows of its
/// frame file: more than once before the end, never beyond the run's steps, never backwards.
#[test]
#[ignore = "needs yade"]
fn yade_run_reports_its_progress_while_it_runs() {
    let Some(_) = support::require(&YADE) else {
        return;
    };
    let _one = yade_lock();
    let mut scene = preset("s46");
    (scene.time.settle, scene.time.transient, scene.time.sample) = (0.0, 0.0, 0.1);
    let total = bilayer::dem::total_steps(&scene);
    let opts = options(300);
    let mut steps = Vec::new();
    let run = yade::run_scene_with_progress(
        &scene,
        &placement::place(&scene, 0),
        &opts,
        &mut |_: &TrajectoryHeader, _: &Frame| {},
        &mut |step| steps.push(step),
    )
    .unwrap();
    assert_eq!(run.total_steps, total);
    support::assert_progress_heard(&steps, total);
}
