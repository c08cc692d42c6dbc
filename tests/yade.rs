//! YADE: emitted scripts (snapshot, committed copies, refusals), the frame parser (round trip
//! and every error), and live runs (tests with `yade` in the name need the binary).

use crate::support;
use bilayer::codes::yade::parse::Problem;
use bilayer::codes::yade::{self, emit, parse_frames, ParseError, RunOptions, YADE};
use bilayer::contact::impact::ImpactSetup;
use bilayer::contact::PairKind;
use bilayer::scene::{placement, presets, Geometry, NormalForceSetting, Scene};
use bilayer::trajectory::{Frame, TrajectoryHeader};
use proptest::prelude::*;
use std::path::PathBuf;
use std::sync::{Mutex, MutexGuard};
use std::time::Duration;

/// Held by every test that starts YADE: the machine is shared, one YADE at a time.
static ONE_YADE_AT_A_TIME: Mutex<()> = Mutex::new(());

fn yade_lock() -> MutexGuard<'static, ()> {
    ONE_YADE_AT_A_TIME
        .lock()
        .unwrap_or_else(|poisoned| poisoned.into_inner())
}

/// Set to regenerate `yade_scripts/` from the generator.
const REGENERATE: &str = "BILAYER_REGENERATE_YADE_SCRIPTS";

fn preset(name: &str) -> Scene {
    presets::load(name).unwrap()
}

fn script_of(scene: &Scene) -> yade::Script {
    emit(scene, &placement::place(scene, 0)).unwrap()
}

#[test]
fn committed_yade_scripts_match_the_generator() {
    let dir = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("yade_scripts");
    for name in presets::NAMES {
        let script = script_of(&preset(name));
        if std::env::var_os(REGENERATE).is_some() {
            yade::write_script(&dir, &script).unwrap();
        }
        let path = dir.join(script.main_file());
        let committed = std::fs::read_to_string(&path).unwrap_or_default();
        assert!(
            committed == script.main_text(),
            "{} differs from what the generator emits for preset {name}; regenerate with \
             `{REGENERATE}=1 cargo test committed_yade_scripts`",
            path.display()
        );
    }
}

#[test]
fn s46_script_snapshot() {
    insta::assert_snapshot!(script_of(&preset("s46")).main_text());
}

#[test]
fn attractive_normal_force_is_refused() {
    let mut scene = preset("s46");
    scene.contact.normal_force = NormalForceSetting::Attractive;
    let err = emit(&scene, &placement::place(&scene, 0))
        .unwrap_err()
        .to_string();
    assert!(
        err.contains("always clips") && err.contains("clipped"),
        "{err}"
    );
}

#[test]
fn placement_of_another_scene_is_refused() {
    let (s46, s52) = (preset("s46"), preset("s52"));
    let err = emit(&s46, &placement::place(&s52, 0))
        .unwrap_err()
        .to_string();
    assert!(err.contains("52 lower spheres"), "{err}");
}

#[test]
fn sphere_starting_above_the_side_wall_is_refused() {
    let scene = preset("s46");
    let mut p = placement::place(&scene, 0);
    p.positions[0][2] = 0.05;
    let err = emit(&scene, &p).unwrap_err().to_string();
    assert!(err.contains("above the side wall"), "{err}");
}

#[test]
fn periodic_script_uses_a_facet_plate_and_shifts_z_into_the_cell() {
    let text = script_of(&preset("ph")).main_text().to_string();
    assert!(
        text.contains("PERIODIC = (0.0256, 0.02217025033688163)"),
        "periods"
    );
    assert!(text.contains("Z_OFFSET = 0.1"), "z offset");
    assert!(text.contains("CELL_RADIUS = None"), "no side wall");
    let fz = script_of(&preset("fz")).main_text().to_string();
    assert!(fz.contains("FROZEN = True"), "frozen layer");
}

#[test]
fn plate_frame_scene_records_plate_relative_z_and_starts_at_rest_on_the_plate() {
    let mut scene = preset("s46");
    scene.drive.frame = bilayer::scene::Frame::Plate;
    let text = script_of(&scene).main_text().to_string();
    let v0 = scene.drive.amplitude(scene.gravity) * scene.drive.omega();
    assert!(text.contains("PLATE_FRAME = True"), "plate frame flag");
    assert!(
        text.contains(&format!("INITIAL_VZ = {v0:?}")),
        "initial vz {v0:?}"
    );
}

/// Onset phases tried per pair: the contact begins this fraction of a step after a step.
const ONSET_PHASES: [f64; 4] = [0.0, 0.25, 0.5, 0.75];

/// The s46 impacts, head-on at about 0.1 m/s, per pair kind and onset phase: the normal speed
/// is raised slightly so that the 0.02 r1 approach lasts a fractional number of steps.
fn s46_impacts() -> (Scene, Vec<ImpactSetup>) {
    let scene = preset("s46");
    let mut setups = Vec::new();
    for kind in PairKind::ALL {
        let base = ImpactSetup::from_scene(&scene, kind, 0.1, 0.0);
        let approach_steps = 0.02 * base.radius1 / (base.normal_speed * base.dt);
        for phase in ONSET_PHASES {
            let normal_speed = base.normal_speed * approach_steps / (approach_steps - phase);
            setups.push(ImpactSetup {
                normal_speed,
                ..base
            });
        }
    }
    (scene, setups)
}

/// Restitution error a step dt explains for a pair: the leapfrog samples the spring force at
/// step starts, so the impulse of the partial step at the onset and at the release of the
/// contact is wrong by up to k_n v dt^2 each, i.e. |e - e_set| <= 2 k_n dt^2 / m_eff.
fn restitution_tolerance(setup: &ImpactSetup) -> f64 {
    2.0 * setup.params.kn * setup.dt * setup.dt / setup.params.m_eff
}

#[test]
fn yade_binary_collisions_match_set_restitution() {
    let Some(binary) = support::require(&YADE) else {
        return;
    };
    let _one = yade_lock();
    let (scene, setups) = s46_impacts();
    let impacts = yade::run_impacts(&binary, &setups).unwrap();
    let (t_c, dt) = (scene.contact.collision_time, scene.dt());
    let mut table = String::new();
    for (setup, impact) in setups.iter().zip(&impacts) {
        let o = impact.outcome;
        table += &format!(
            "{:?} v_n {:.6}: e set {:.4} YADE {:.4} (tol {:.4}); t_c YADE {:.4e} s; max overlap {:.3e} m\n",
            setup.kind,
            setup.normal_speed,
            setup.params.restitution,
            o.restitution,
            restitution_tolerance(setup),
            o.contact_time,
            o.max_overlap
        );
    }
    eprintln!("{table}");
    for (setup, impact) in setups.iter().zip(&impacts) {
        let phys = impact.phys.expect("every impact makes contact");
        let p = &setup.params;
        for (what, ours, theirs) in [
            ("kn", p.kn, phys.kn),
            ("gamma_n", p.gamma_n, phys.cn),
            ("kt", p.kt, phys.ks),
            ("gamma_t", p.gamma_t, phys.cs),
            ("mu", p.mu, phys.tan_friction),
        ] {
            assert!(
                ((theirs - ours) / ours).abs() < 1e-9,
                "{:?}: YADE's {what} = {theirs:e}, ours {ours:e}",
                setup.kind
            );
        }
        let o = impact.outcome;
        let (e, tol) = (p.restitution, restitution_tolerance(setup));
        assert!(
            (o.restitution - e).abs() <= tol,
            "{:?}: YADE e = {:.5}, set {e} (tolerance {tol:.4})\n{table}",
            setup.kind,
            o.restitution
        );
        assert!(
            (o.contact_time - t_c).abs() <= dt,
            "{:?}: YADE t_c = {:.4e} s, set {t_c:e} s (tolerance dt = {dt:e} s)\n{table}",
            setup.kind,
            o.contact_time
        );
    }
}

// ---- The frame parser ----

/// A frame file in the script's format.
fn frames_csv(frames: &[Frame]) -> String {
    let mut s = String::from("step,time,id,x,y,z,vx,vy,vz\n");
    for f in frames {
        for (id, (p, v)) in f.positions.iter().zip(&f.velocities).enumerate() {
            s += &format!(
                "{},{:?},{id},{:?},{:?},{:?},{:?},{:?},{:?}\n",
                f.step, f.time, p[0], p[1], p[2], v[0], v[1], v[2]
            );
        }
    }
    s
}

fn header(n_lower: usize, geometry: Geometry) -> TrajectoryHeader {
    TrajectoryHeader {
        n_lower,
        frame_interval: 1e-3,
        geometry,
    }
}

fn parse(text: &str, header: &TrajectoryHeader) -> Result<Vec<Frame>, ParseError> {
    let mut frames = Vec::new();
    let mut sink = |_: &TrajectoryHeader, f: &Frame| frames.push(f.clone());
    parse_frames(text.as_bytes(), "frames.csv", header, &mut sink)?;
    Ok(frames)
}

fn frame_strategy(particles: usize, lx: f64, ly: f64) -> impl Strategy<Value = Frame> {
    let point = (0.0..lx, 0.0..ly, -0.1..0.1f64);
    let velocity = (-10.0..10.0f64, -10.0..10.0f64, -10.0..10.0f64);
    (
        0u64..1 << 40,
        0.0..1e3f64,
        prop::collection::vec((point, velocity), particles),
    )
        .prop_map(|(step, time, rows)| Frame {
            step,
            time,
            positions: rows.iter().map(|((x, y, z), _)| [*x, *y, *z]).collect(),
            velocities: rows.iter().map(|(_, (a, b, c))| [*a, *b, *c]).collect(),
        })
}

fn trajectory_strategy() -> impl Strategy<Value = (TrajectoryHeader, Vec<Frame>)> {
    (0usize..6, any::<bool>(), 1e-3..1.0f64, 1e-3..1.0f64).prop_flat_map(
        |(n_lower, periodic, lx, ly)| {
            let geometry = if periodic {
                Geometry::Periodic { lx, ly }
            } else {
                Geometry::Circular { radius: lx }
            };
            let frames = prop::collection::vec(frame_strategy(n_lower + 1, lx, ly), 0..5)
                // Consecutive frames have distinct steps, as the script writes them.
                .prop_map(|mut frames| {
                    for (k, f) in frames.iter_mut().enumerate() {
                        f.step = k as u64 * 1309;
                    }
                    frames
                });
            (Just(header(n_lower, geometry)), frames)
        },
    )
}

proptest! {
    #[test]
    fn parsed_frames_equal_written_frames((header, frames) in trajectory_strategy()) {
        let parsed = parse(&frames_csv(&frames), &header).unwrap();
        prop_assert_eq!(parsed, frames);
    }
}

fn two_particle_frames() -> Vec<Frame> {
    (0..2)
        .map(|k| Frame {
            step: 10 * k,
            time: 1e-5 * k as f64,
            positions: vec![[0.001, 0.002, 0.003], [0.004, 0.005, 0.006]],
            velocities: vec![[0.1, 0.2, 0.3], [0.4, 0.5, 0.6]],
        })
        .collect()
}

fn parse_error(text: &str) -> ParseError {
    parse(text, &header(1, Geometry::Circular { radius: 0.01 })).unwrap_err()
}

#[test]
fn periodic_positions_are_wrapped_into_the_cell() {
    let mut frames = two_particle_frames();
    frames[1].positions[0] = [0.013, -0.001, 0.003];
    let geometry = Geometry::Periodic { lx: 0.01, ly: 0.01 };
    let parsed = parse(&frames_csv(&frames), &header(1, geometry)).unwrap();
    let [x, y, z] = parsed[1].positions[0];
    assert!(
        (x - 0.003).abs() < 1e-15 && (y - 0.009).abs() < 1e-15 && z == 0.003,
        "{x} {y} {z}"
    );
}

#[test]
fn truncated_last_frame_is_an_error_naming_the_line() {
    let text = frames_csv(&two_particle_frames());
    let cut: Vec<&str> = text.lines().take(4).collect();
    let err = parse_error(&cut.join("\n"));
    assert_eq!((err.line, err.file.as_str()), (4, "frames.csv"), "{err}");
    assert!(
        matches!(
            err.problem,
            Problem::Truncated {
                step: 10,
                found: 1,
                expected: 2
            }
        ),
        "{err}"
    );
    assert!(err.to_string().contains("truncated"), "{err}");
}

#[test]
fn missing_column_is_an_error() {
    let text = frames_csv(&two_particle_frames()).replacen("vy,", "", 1);
    let err = parse_error(&text);
    assert_eq!(err.line, 1);
    assert_eq!(err.problem, Problem::MissingColumn("vy"), "{err}");
}

#[test]
fn non_numeric_value_is_an_error_naming_the_column() {
    let text = frames_csv(&two_particle_frames()).replacen("0.005", "nan?", 1);
    let err = parse_error(&text);
    assert_eq!(err.line, 3, "{err}");
    assert!(
        matches!(&err.problem, Problem::NotNumeric { column: "y", value } if value == "nan?"),
        "{err}"
    );
}

#[test]
fn frame_with_a_missing_particle_is_an_error() {
    let text = frames_csv(&two_particle_frames());
    let mut lines: Vec<&str> = text.lines().collect();
    lines.remove(2); // frame 0 loses the tracer
    let err = parse_error(&lines.join("\n"));
    assert_eq!(err.line, 3, "{err}");
    assert!(
        matches!(
            err.problem,
            Problem::WrongCount {
                step: 0,
                found: 1,
                expected: 2
            }
        ),
        "{err}"
    );
}

#[test]
fn out_of_order_particle_is_an_error() {
    let text = frames_csv(&two_particle_frames());
    let mut lines: Vec<&str> = text.lines().collect();
    lines.swap(1, 2);
    let err = parse_error(&lines.join("\n"));
    assert_eq!(err.line, 2, "{err}");
    assert!(
        matches!(
            err.problem,
            Problem::UnexpectedId {
                found: 1,
                expected: 0,
                ..
            }
        ),
        "{err}"
    );
}

#[test]
fn row_with_too_few_fields_and_empty_file_are_errors() {
    let text = frames_csv(&two_particle_frames()).replacen(",0.6\n", "\n", 1);
    let err = parse_error(&text);
    assert!(
        matches!(
            err.problem,
            Problem::FieldCount {
                found: 8,
                expected: 9
            }
        ),
        "{err}"
    );
    assert_eq!(parse_error("").problem, Problem::Empty);
}

// ---- A live run ----

#[test]
fn yade_short_s46_run_gives_frames() {
    let Some(_) = support::require(&YADE) else {
        return;
    };
    let _one = yade_lock();
    let mut scene = preset("s46");
    (scene.time.settle, scene.time.transient, scene.time.sample) = (0.05, 0.0, 0.05);
    let placement = placement::place(&scene, 0);
    let opts = RunOptions {
        binary: None,
        time_limit: Duration::from_secs(300),
        keep_dir: false,
    };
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

// ---- The runner's errors, with stand-in executables ----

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
    assert!(matches!(err, yade::YadeError::Python { .. }), "{text}");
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

#[test]
fn yade_sliding_impact_obeys_coulomb() {
    let Some(binary) = support::require(&YADE) else {
        return;
    };
    let _one = yade_lock();
    let scene = preset("s46");
    // Tangential 1 m/s against normal 0.1 m/s: the contact slides throughout, so the
    // tangential impulse is mu times the normal one, m v_n (1 + e). For a solid sphere on an
    // immovable plane the contact point then slows by 7/2 of the centre's change.
    let kinds = [
        PairKind::LowerPlate,
        PairKind::TracerFloor,
        PairKind::LowerWall,
    ];
    let setups: Vec<_> = kinds
        .iter()
        .map(|&k| ImpactSetup::from_scene(&scene, k, 0.1, 1.0))
        .collect();
    let impacts = yade::run_impacts(&binary, &setups).unwrap();
    for (setup, impact) in setups.iter().zip(&impacts) {
        let o = impact.outcome;
        let (mu, vn, vt) = (setup.params.mu, setup.normal_speed, setup.tangential_speed);
        let normal_impulse = vn * (1.0 + o.restitution); // per unit mass
        let ratio = 1.0 - 3.5 * mu * normal_impulse / vt;
        let spin = 2.5 * mu * normal_impulse / setup.radius1;
        eprintln!(
            "{:?}: tangential ratio YADE {:.5} Coulomb {ratio:.5}; spin YADE {:.3} Coulomb {spin:.3} rad/s",
            setup.kind, o.tangential_ratio, o.spin
        );
        assert!(
            (o.tangential_ratio - ratio).abs() < 1e-3,
            "{:?}: tangential ratio {} vs {ratio}",
            setup.kind,
            o.tangential_ratio
        );
        assert!(
            (o.spin / spin - 1.0).abs() < 1e-3,
            "{:?}: spin {} vs {spin}",
            setup.kind,
            o.spin
        );
    }
}

#[test]
fn yade_short_fz_run_moves_the_frozen_layer_with_the_plate() {
    let Some(_) = support::require(&YADE) else {
        return;
    };
    let _one = yade_lock();
    let mut scene = preset("fz");
    (scene.time.settle, scene.time.transient, scene.time.sample) = (0.01, 0.0, 0.02);
    let placement = placement::place(&scene, 0);
    let opts = RunOptions {
        binary: None,
        time_limit: Duration::from_secs(300),
        keep_dir: false,
    };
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
fn impact_without_normal_speed_is_refused_before_yade_starts() {
    let scene = preset("s46");
    let setup = ImpactSetup::from_scene(&scene, PairKind::LowerPlate, 0.0, 0.0);
    let err = yade::run_impact(std::path::Path::new("/nonexistent/yade"), &setup).unwrap_err();
    assert!(err.to_string().contains("normal speed > 0"), "{err}");
}

#[test]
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
    let opts = RunOptions {
        binary: None,
        time_limit: Duration::from_secs(120),
        keep_dir: false,
    };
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
