//! Stability at the extremes: restitution 0 and 1, friction 0 and 10, dt at and past the
//! stability limit, very stiff and very soft springs, no shaking and strong shaking, spheres
//! starting overlapped or against the wall, 1e9 steps, and statistics over 1e10 samples.
//! Each test either gets the physics right or is refused with an error that says why.

use bilayer::codes::Code;
use bilayer::contact::normal::{AtStep, Clipped, OnsetResolved};
use bilayer::contact::tangential::{CoulombHistory, ElasticPart};
use bilayer::contact::{ContactTable, PairKind};
use bilayer::dem::boundary::Circular;
use bilayer::dem::{self, Engine, SimError};
use bilayer::ensemble;
use bilayer::impact::native::run_impact;
use bilayer::scene::placement::{self, Placement};
use bilayer::scene::{presets, Integrator, NormalForceSetting, Scene};
use bilayer::stats::moments::Moments;
use bilayer::stats::NeumaierSum;
use bilayer::trajectory::{Frame, TrajectoryHeader};

/// The scene as the engine takes it, its fields not checked: these tests force scenes the
/// validation may refuse through the engine, to test the engine's own guards and laws.
fn forced(scene: &Scene) -> bilayer::valid::ValidScene {
    bilayer::valid::ValidScene::unchecked(scene.clone()).unwrap()
}

/// s46 cut down to `seconds` of unrecorded running and two recorded frames.
fn short_s46(seconds: f64) -> Scene {
    let mut s = presets::load("s46").unwrap();
    s.time.settle = seconds;
    s.time.transient = 0.0;
    s.time.sample = 2.0 * s.frame_interval();
    s
}

fn set_all_pairs(scene: &mut Scene, restitution: Option<f64>, friction: Option<f64>) {
    for kind in PairKind::ALL {
        let pair = scene.contact.pair_mut(kind);
        if let Some(e) = restitution {
            pair.restitution = e;
        }
        if let Some(mu) = friction {
            pair.friction = mu;
        }
    }
}

fn run_quietly(scene: &Scene) -> Result<dem::NativeRun, SimError> {
    let mut sink = |_: &TrajectoryHeader, _: &Frame| {};
    dem::run(&forced(scene), 0, &mut sink, &mut |_| {})
}

/// Circular-cell engine of `scene` (must be clipped, velocity Verlet, with friction and the
/// default Coulomb test on the elastic part).
type S46Engine = Engine<AtStep<Clipped>, CoulombHistory<ElasticPart>, Circular>;

fn s46_engine(scene: &Scene, placement: &Placement) -> S46Engine {
    let r = scene.cell_radius().expect("circular cell");
    Engine::new(
        &forced(scene),
        placement,
        Circular {
            radius: r,
            faces: 0,
        },
        [-r, -r],
        [2.0 * r, 2.0 * r],
    )
}

// ---- restitution 0 and 1 ---------------------------------------------------------------

#[test]
fn restitution_near_zero_works_in_both_settings_and_every_scheme() {
    // Clipped below exp(-2) is an overdamped pair (Schwager & Poeschel 2008), no longer refused.
    for setting in [NormalForceSetting::Clipped, NormalForceSetting::Attractive] {
        for integrator in Integrator::ALL {
            let mut scene = presets::load("s46").unwrap();
            set_all_pairs(&mut scene, Some(1e-6), None);
            scene.contact.normal_force = setting;
            scene.time.integrator = integrator;
            if integrator == Integrator::VelocityVerlet {
                // ln(1e-6) = -13.8: beta dt = 0.55 at n = 25, so one kick of the dashpot
                // reverses the approach; refused naming the limit, accepted at twice the n.
                let err = scene.validate().unwrap_err().to_string();
                assert!(
                    err.contains("dashpot limit") && err.contains("largest allowed dt"),
                    "{setting:?}: {err}"
                );
                let (limit, _) = ContactTable::from_scene(&scene).unwrap().dashpot_limit();
                scene.time.steps_per_collision = Some(2.0 * scene.contact.collision_time / limit);
            }
            scene
                .validate()
                .unwrap_or_else(|e| panic!("{setting:?} {integrator:?} e = 1e-6: {e}"));
            for kind in [PairKind::LowerLower, PairKind::TracerPlate] {
                let setup = forced(&scene).impact_setup(kind, 0.1, 0.0);
                let out = run_impact(&forced(&scene), &setup).unwrap();
                // A near-perfectly inelastic contact: the bodies must not rebound at any speed
                // that matters (a rebound of 1e-3 v would be 1000 times the set restitution).
                assert!(
                    out.restitution.abs() < 1e-3 && out.restitution.is_finite(),
                    "{setting:?} {integrator:?} {kind:?}: e = {}",
                    out.restitution
                );
            }
        }
    }
}

#[test]
fn restitution_near_zero_keeps_a_dense_shaken_layer_still_in_every_scheme() {
    // The dense ph layer (64 spheres hexagonally packed, every sphere touching six) with every
    // contact overdamped: velocity Verlet in both normal-force settings, the other schemes
    // clipped.
    use Integrator::{OnsetResolved, VelocityVerlet, VelocityVerletMatched};
    use NormalForceSetting::{Attractive, Clipped};
    for (setting, integrator) in [
        (Clipped, VelocityVerlet),
        (Attractive, VelocityVerlet),
        (Clipped, OnsetResolved),
        (Clipped, VelocityVerletMatched),
    ] {
        let mut scene = presets::load("ph").unwrap();
        set_all_pairs(&mut scene, Some(0.01), None);
        scene.contact.normal_force = setting;
        scene.time.integrator = integrator;
        let what = format!("{setting:?} {integrator:?}");
        shaken_statistics(scene)
            .unwrap_or_else(|e| panic!("{what}: {e}"))
            .assert_lower_layer_still(&what);
    }
}

#[test]
fn restitution_one_conserves_the_energy_of_an_impact() {
    for integrator in Integrator::ALL {
        let mut scene = presets::load("s46").unwrap();
        set_all_pairs(&mut scene, Some(1.0), Some(0.0));
        scene.time.integrator = integrator;
        scene.validate().unwrap();
        for kind in PairKind::ALL {
            let setup = forced(&scene).impact_setup(kind, 0.1, 0.0);
            let e = run_impact(&forced(&scene), &setup).unwrap().restitution;
            // An undamped linear spring is integrated symplectically: the energy of the
            // relative motion after separation equals that before to the step's truncation.
            assert!(
                (1.0 - e * e).abs() < 2e-2,
                "{integrator:?} {kind:?}: e = {e}, energy change {}",
                1.0 - e * e
            );
        }
    }
}

// ---- friction 0 and 10 -----------------------------------------------------------------

#[test]
fn friction_zero_leaves_the_tangential_velocity_and_spin_untouched() {
    let mut scene = presets::load("s46").unwrap();
    set_all_pairs(&mut scene, None, Some(0.0));
    scene.validate().unwrap();
    let setup = forced(&scene).impact_setup(PairKind::TracerPlate, 0.1, 0.05);
    let out = run_impact(&forced(&scene), &setup).unwrap();
    assert_eq!(out.tangential_ratio, 1.0, "{out:?}");
    assert_eq!(out.spin, 0.0, "{out:?}");
}

#[test]
fn friction_ten_sticks_without_blowing_up() {
    let mut scene = presets::load("s46").unwrap();
    set_all_pairs(&mut scene, None, Some(10.0));
    scene.validate().unwrap();
    let setup = forced(&scene).impact_setup(PairKind::TracerPlate, 0.1, 0.05);
    let out = run_impact(&forced(&scene), &setup).unwrap();
    // Sticking: the contact point's slip is reversed or stopped, never amplified, and the
    // sphere leaves spinning; the normal restitution is that of the setting.
    assert!(out.tangential_ratio.abs() <= 1.0, "{out:?}");
    assert!(out.spin.abs() > 0.0 && out.spin.is_finite(), "{out:?}");
    assert!((out.restitution - 0.5).abs() < 0.05, "{out:?}");
    let mut run = short_s46(0.1);
    set_all_pairs(&mut run, None, Some(10.0));
    let r = run_quietly(&run).expect("mu = 10 runs");
    assert!(r.max_overlap_ratio < 0.1, "overlap {}", r.max_overlap_ratio);
}

// ---- the stability limit -----------------------------------------------------------------

/// The largest dt the scene accepts, read from its own refusal message.
fn largest_allowed_dt(scene: &Scene) -> f64 {
    let mut s = scene.clone();
    s.time.steps_per_collision = None;
    s.time.dt = Some(1.0); // surely beyond
    let msg = s.validate().unwrap_err().to_string();
    let tail = msg
        .split("the largest allowed dt is ")
        .nth(1)
        .unwrap_or_else(|| panic!("no largest dt in: {msg}"));
    tail.split_whitespace().next().unwrap().parse().unwrap()
}

#[test]
fn dt_beyond_the_stability_limit_is_refused_with_the_largest_stable_dt() {
    let scene = presets::load("s46").unwrap();
    let limit = largest_allowed_dt(&scene);
    let mut s = scene.clone();
    s.time.steps_per_collision = None;
    s.time.dt = Some(limit * 0.999);
    s.validate().expect("just below the limit is accepted");
    s.time.dt = Some(limit * 1.01);
    let msg = s.validate().unwrap_err().to_string();
    // At s46's restitutions the at-step dashpot's limit m/gamma binds before stability.
    assert!(
        msg.contains("stability limit") || msg.contains("dashpot limit"),
        "{msg}"
    );
    assert!(msg.contains("time.dt"), "the field is named: {msg}");
}

#[test]
fn a_forced_blow_up_is_reported_with_step_and_particle_never_as_nan_statistics() {
    let mut scene = short_s46(0.2);
    scene.time.steps_per_collision = None;
    scene.time.dt = Some(3.0 * largest_allowed_dt(&scene)); // not validated: forced through
    let err = run_quietly(&scene).expect_err("3x the stability limit must blow up");
    let n = scene.lower_count() + 1;
    match &err {
        SimError::Runaway { step, particle, .. } | SimError::Overlap { step, particle, .. } => {
            assert!(*step > 0 && *particle < n, "{err}")
        }
        SimError::Refused(e) => panic!("expected a blow-up, the sink refused a frame: {e}"),
        SimError::MissedContact { .. } => panic!("expected a blow-up, not a missed contact: {err}"),
    }
    assert!(err.to_string().contains("blow-up at step"), "{err}");
    let ensemble = ensemble::run(&forced(&scene), Code::Native, 1, &|_| {}, None);
    assert!(
        ensemble.is_err(),
        "an ensemble of a blown-up run has no statistics"
    );
}

// ---- very stiff and very soft springs -----------------------------------------------------

#[test]
fn very_stiff_springs_run_with_tiny_overlaps() {
    let mut scene = short_s46(0.005);
    scene.contact.collision_time = 1e-7;
    scene.validate().unwrap();
    let r = run_quietly(&scene).expect("t_c = 1e-7 s runs");
    assert!(
        r.max_overlap_ratio < 1e-3,
        "overlap {}",
        r.max_overlap_ratio
    );
}

/// `bilayer run` of a scene file, with its stderr.
fn bilayer_run(scene: &Scene) -> (bool, String) {
    let dir = tempfile::tempdir().unwrap();
    let file = dir.path().join("soft.toml");
    std::fs::write(&file, scene.to_toml_string()).unwrap();
    let out = std::process::Command::new(env!("CARGO_BIN_EXE_bilayer"))
        .args(["run", file.to_str().unwrap(), "--out"])
        .arg(dir.path().join("out"))
        .output()
        .unwrap();
    (
        out.status.success(),
        String::from_utf8_lossy(&out.stderr).to_string(),
    )
}

/// t_c = 1e-3 s, fifty times the preset's: overlaps of ~6 % of a radius, three times the
/// default limit of 2 %. Without the scene's opt-in that is an error naming the measured
/// overlap and the field; with `contact.max_overlap_ratio` raised the run goes through and
/// still warns with the measured overlap.
#[test]
fn very_soft_springs_are_refused_with_the_measured_overlap_unless_the_scene_opts_in() {
    let mut scene = presets::load("s46").unwrap();
    scene.contact.collision_time = 1e-3;
    scene.time.settle = 0.3;
    scene.time.transient = 0.0;
    scene.time.sample = 0.05;
    scene.validate().unwrap();
    let measured = run_quietly(&scene).unwrap().max_overlap_ratio;
    assert!(
        measured > 2.0 * bilayer::scene::DEFAULT_MAX_OVERLAP_RATIO,
        "t_c = 1e-3 s overlaps {measured}"
    );
    let shown = format!("{:.1} %", 100.0 * measured);

    let (ok, stderr) = bilayer_run(&scene);
    assert!(
        !ok,
        "an overlap of {measured} ran without the opt-in:\n{stderr}"
    );
    let error = stderr
        .lines()
        .find(|l| l.starts_with("error:"))
        .unwrap_or_else(|| panic!("no error in:\n{stderr}"));
    assert!(
        error.contains(&shown) && error.contains("contact.max_overlap_ratio"),
        "{error} (measured {measured})"
    );

    scene.contact.max_overlap_ratio = Some(0.1);
    scene.validate().unwrap();
    let (ok, stderr) = bilayer_run(&scene);
    assert!(ok, "{stderr}");
    let warning = stderr
        .lines()
        .find(|l| l.starts_with("warning: largest overlap"))
        .unwrap_or_else(|| panic!("no overlap warning in:\n{stderr}"));
    assert!(
        warning.contains(&format!("{:.1}%", 100.0 * measured))
            && warning.contains("contact.max_overlap_ratio = 0.1"),
        "{warning} (measured {measured})"
    );
}

// ---- no shaking, strong shaking -----------------------------------------------------------

fn kinetic_plus_potential(e: &S46Engine, gravity: f64) -> f64 {
    let p = &e.particles;
    p.mobile()
        .map(|i| {
            let m = 1.0 / p.inv_mass[i];
            let v2: f64 = p.vel[i].iter().map(|v| v * v).sum();
            let w2: f64 = p.omega[i].iter().map(|w| w * w).sum();
            0.5 * m * v2 + 0.5 * w2 / p.inv_inertia[i] + m * gravity * p.pos[i][2]
        })
        .sum()
}

/// Lower spheres on a square grid with gaps of a fifth of a diameter, each just touching the
/// plate, and the tracer resting on the virtual floor in the free strip beside them: a layer at
/// rest with no contact between spheres.
fn resting_layer(scene: &Scene) -> Placement {
    let (r, rt) = (scene.species.lower.radius(), scene.species.tracer.radius());
    let cell = scene.cell_radius().unwrap();
    let pitch = 2.4 * r;
    let mut positions = Vec::new();
    for i in -4..=4 {
        for j in -4..=4 {
            let (x, y) = (i as f64 * pitch, j as f64 * pitch);
            if (x * x + y * y).sqrt() + r < cell - 0.5 * r && x < 2.0 * pitch {
                positions.push([x, y, r]);
            }
        }
    }
    let n_lower = positions.len();
    positions.push([cell - rt - 0.5 * r, 0.0, scene.floor_offset() + rt]);
    Placement { positions, n_lower }
}

#[test]
fn gamma_zero_a_layer_at_rest_stays_at_rest() {
    let mut scene = presets::load("s46").unwrap();
    scene.drive.gamma_rms = Some(0.0);
    scene.validate().unwrap();
    let mut engine = s46_engine(&scene, &resting_layer(&scene));
    let mut energy = kinetic_plus_potential(&engine, scene.gravity);
    let mut late_speed = 0.0f64;
    for k in 0..100 {
        engine.advance_steps(scene.steps_for(0.002)).unwrap();
        let now = kinetic_plus_potential(&engine, scene.gravity);
        // Contacts only dissipate: the energy never rises beyond round-off of its size.
        assert!(
            now <= energy + 1e-12 * energy.abs(),
            "energy rose {energy} -> {now}"
        );
        energy = now;
        let p = &engine.particles;
        if k >= 25 {
            for i in p.mobile() {
                late_speed = late_speed.max(p.vel[i].iter().map(|v| v * v).sum::<f64>().sqrt());
            }
        }
    }
    // Sinking into the equilibrium overlap m g / k_n starts at most at g t_c ~ 2e-4 m/s and
    // is damped within a few collision times; 0.05 s later nothing may still move.
    assert!(
        late_speed < 1e-7,
        "a resting layer jitters at {late_speed} m/s"
    );
}

#[test]
fn gamma_ten_keeps_every_sphere_in_the_cylinder_and_reports_the_height() {
    let mut scene = presets::load("s46").unwrap();
    scene.drive.gamma_rms = Some(10.0);
    scene.time.settle = 0.0;
    scene.time.transient = 0.0;
    scene.time.sample = 0.5;
    scene.validate().unwrap();
    let cell = scene.cell_radius().unwrap();
    let radii: Vec<f64> = (0..=scene.lower_count())
        .map(|i| {
            if i < scene.lower_count() {
                scene.species.lower.radius()
            } else {
                scene.species.tracer.radius()
            }
        })
        .collect();
    let (mut max_height, mut worst_excess) = (f64::NEG_INFINITY, f64::NEG_INFINITY);
    let mut sink = |_: &TrajectoryHeader, f: &Frame| {
        for (x, r) in f.positions.iter().zip(&radii) {
            max_height = max_height.max(x[2]);
            worst_excess = worst_excess.max((x[0] * x[0] + x[1] * x[1]).sqrt() + r - cell);
        }
    };
    dem::run(&forced(&scene), 0, &mut sink, &mut |_| {}).expect("Gamma = 10 runs");
    println!("Gamma = 10: highest centre {max_height:.4e} m above the plate's mean height");
    assert!(max_height.is_finite());
    // A sphere may press into the side wall by its contact overlap, never pass through it.
    assert!(
        worst_excess < 0.05 * radii[0],
        "a sphere left the cylinder by {worst_excess} m"
    );
}

// ---- awkward starts -----------------------------------------------------------------------

fn two_lower_and_tracer(scene: &Scene, overlap: f64) -> Placement {
    let r = scene.species.lower.radius();
    let cell = scene.cell_radius().unwrap();
    let z = r * 1.001;
    Placement {
        positions: vec![
            [0.0, 0.0, z],
            [2.0 * r - overlap, 0.0, z],
            [cell - r, 0.0, z], // touching the side wall
            [-cell * 0.5, 0.0, z + 2.0 * r],
        ],
        n_lower: 3,
    }
}

#[test]
fn spheres_starting_overlapped_or_on_the_wall_are_pushed_apart_without_blowing_up() {
    let mut scene = presets::load("s46").unwrap();
    scene.drive.gamma_rms = Some(0.0);
    let r = scene.species.lower.radius();
    let mut engine = s46_engine(&scene, &two_lower_and_tracer(&scene, 0.2 * r));
    engine.advance_steps(scene.steps_for(0.02)).unwrap();
    let p = &engine.particles;
    let d = (0..3)
        .map(|k| (p.pos[1][k] - p.pos[0][k]).powi(2))
        .sum::<f64>()
        .sqrt();
    assert!(d > 2.0 * r * 0.99, "still overlapping: distance {d}");
    assert!(p.vel.iter().flatten().all(|v| v.is_finite()));
}

#[test]
fn spheres_starting_deeply_overlapped_are_refused_with_the_particle_named() {
    let mut scene = presets::load("s46").unwrap();
    scene.drive.gamma_rms = Some(0.0);
    let r = scene.species.lower.radius();
    let mut engine = s46_engine(&scene, &two_lower_and_tracer(&scene, 1.2 * r));
    let err = engine
        .advance()
        .expect_err("60% overlap is beyond the physical bound");
    match &err {
        SimError::Overlap { particle, .. } => assert!(*particle < 2, "{err}"),
        other => panic!("expected an overlap error, got {other}"),
    }
}

// ---- long runs and large samples ------------------------------------------------------------

#[test]
fn after_1e9_steps_the_time_is_n_dt_and_the_plate_phase_is_exact() {
    let mut scene = presets::load("fz").unwrap();
    scene.time.integrator = Integrator::OnsetResolved;
    let p = placement::place(&scene, 0);
    let (lx, ly) = scene.periods().unwrap();
    let mut engine: Engine<
        OnsetResolved<Clipped>,
        CoulombHistory<ElasticPart>,
        dem::boundary::Periodic,
    > = Engine::new(
        &forced(&scene),
        &p,
        dem::boundary::Periodic { lx, ly },
        [0.0; 2],
        [lx, ly],
    );
    let dt = scene.dt();
    let n: u64 = 1_000_000_000;
    engine.step = n - 1;
    engine.advance().unwrap();
    assert_eq!(
        engine.time(),
        n as f64 * dt,
        "time must be n dt, not a sum of dt"
    );
    let mut frame = Frame::empty();
    engine.fill_frame(&mut frame);
    let drive = &scene.drive;
    let a = drive.amplitude(scene.gravity);
    let expected = p.positions[0][2] - a * drive.phase.sin()
        + a * (drive.omega() * n as f64 * dt + drive.phase).sin();
    assert!(
        (frame.positions[0][2] - expected).abs() < 1e-12,
        "frozen sphere at {} m, plate says {expected} m",
        frame.positions[0][2]
    );
}

#[test]
fn neumaier_sum_of_1e10_samples_keeps_full_precision() {
    // 1e10 samples of 0.1: the first 1e10 - 1e6 are represented by their exact partial sum
    // (the state a sum reaches when nothing was lost), the last 1e6 are added one by one at
    // the scale where each term is below one ulp's worth of significance of a naive sum.
    let x = 0.1f64;
    let (n, tail) = (10_000_000_000u64, 1_000_000u64);
    let head = (n - tail) as f64 * x; // exact to one rounding
    let mut sum = NeumaierSum::default();
    let mut naive = head;
    sum.add(head);
    for _ in 0..tail {
        sum.add(x);
        naive += x;
    }
    let exact = n as f64 * x;
    let ulp = exact * f64::EPSILON;
    assert!(
        (sum.value() - exact).abs() <= 2.0 * ulp,
        "compensated {} vs {exact} (naive {naive})",
        sum.value()
    );
    assert!(
        (naive - exact).abs() > 1e3 * ulp,
        "the naive sum should lose precision here: {naive}"
    );
    let mut moments = Moments {
        count: n,
        sum_v: sum,
        sum_v2: sum,
        sum_v4: sum,
    };
    assert!((moments.mean_v() - x).abs() <= 4.0 * x * f64::EPSILON);
    let other = moments.clone();
    moments.merge(&other).unwrap();
    assert_eq!(moments.count, 2 * n);
    assert!((moments.mean_v() - x).abs() <= 4.0 * x * f64::EPSILON);
}

// ---- many-body extremes in both schemes (issue 13) ----------------------------------------

/// What a short shaken run measured: the camera groups of the species that move, the largest
/// overlap of any contact (over the radius), the plate's peak speed A w, the collision time,
/// the smaller radius and the tracer's mass over a lower sphere's (at least 1).
struct Shaken {
    groups: Vec<bilayer::stats::GroupSummary>,
    max_overlap_ratio: f64,
    plate_speed: f64,
    collision_time: f64,
    smaller_radius: f64,
    heavy_tracer_ratio: f64,
}

impl Shaken {
    /// The full-cell camera <v^2> of `species` (m^2/s^2).
    fn v2(&self, species: bilayer::stats::Species) -> f64 {
        self.groups
            .iter()
            .find(|g| g.species == species && g.cut == bilayer::stats::Cut::All)
            .unwrap_or_else(|| panic!("no full-cell group of {species:?}"))
            .mean_v2
    }

    /// A linear spring of its pair's m_eff hit at speed v overlaps by at most v t_c / pi (the
    /// dashpot only shortens it): spheres no faster than ten times the plate's peak speed A w
    /// keep every overlap within 10 A w t_c / (pi r) of the smaller radius r. A tracer M
    /// times heavier than a lower sphere is stopped through the lower sphere's contact with
    /// the plate, whose spring is the lower sphere's: that overlap is sqrt(M) times longer.
    fn assert_overlaps_within_the_impact_bound(&self, what: &str) {
        let bound = 10.0 * self.plate_speed * self.collision_time * self.heavy_tracer_ratio.sqrt()
            / (std::f64::consts::PI * self.smaller_radius);
        assert!(
            self.max_overlap_ratio < bound,
            "{what}: overlap {:.3e} of a radius, beyond 10 A w t_c sqrt(max(1, M)) / (pi r) = \
             {bound:.3e}",
            self.max_overlap_ratio
        );
    }

    /// A close-packed layer barely moves horizontally in its first 0.05 s of shaking (ph at the
    /// preset's restitutions: 1.4e-4 of the plate's mean square speed (A w)^2 / 2); with every
    /// contact overdamped it must not move more, as a dashpot that reverses the approach speed
    /// would make it: its <v^2> stays below 1e-3 (A w)^2 / 2 (2.6e-4 at most here), and its
    /// overlaps within the impact bound.
    fn assert_lower_layer_still(&self, what: &str) {
        let still = 1e-3 * 0.5 * self.plate_speed * self.plate_speed;
        let v2 = self.v2(bilayer::stats::Species::Lower);
        assert!(
            v2 < still,
            "{what}: lower-layer <v^2> {v2:.3e} m^2/s^2, above 1e-3 (A w)^2/2 = {still:.3e}"
        );
        self.assert_overlaps_within_the_impact_bound(what);
    }
}

/// A short shaken run of `scene` (0.05 s settling, 20 frames) through the ensemble, validated
/// first: its camera statistics, every group's finite, or the error (validation or engine) as
/// text.
fn shaken_statistics(scene: Scene) -> Result<Shaken, String> {
    shaken_statistics_over(scene, 0.05, 20.0)
}

/// [`shaken_statistics`] with `settle` seconds of settling and `frames` recorded intervals.
fn shaken_statistics_over(mut scene: Scene, settle: f64, frames: f64) -> Result<Shaken, String> {
    scene.time.settle = settle;
    scene.time.transient = 0.0;
    scene.time.sample = frames * scene.frame_interval();
    let valid = scene.validated().map_err(|e| e.to_string())?;
    let ens = ensemble::run(&valid, Code::Native, 1, &|_| {}, None).map_err(|e| e.to_string())?;
    // A frozen layer never moves: its <v^2> is 0 and its F 0/0, not a statistic to judge.
    let moving = |g: &bilayer::stats::GroupSummary| {
        g.kind == bilayer::stats::VelocityKind::Camera
            && !(valid.lower_layer.frozen && g.species == bilayer::stats::Species::Lower)
    };
    let groups: Vec<_> = ens.summary.groups.into_iter().filter(moving).collect();
    for g in &groups {
        if !(g.samples > 0 && g.non_finite == 0 && g.mean_v2.is_finite() && g.flatness.is_finite())
        {
            return Err(format!(
                "non-finite statistics: {:?} {:?}: <v^2> {} F {}",
                g.species, g.cut, g.mean_v2, g.flatness
            ));
        }
    }
    let drive = &valid.drive;
    Ok(Shaken {
        groups,
        max_overlap_ratio: ens.runs[0]
            .max_overlap_ratio
            .expect("a native run's overlap"),
        plate_speed: drive.amplitude(valid.gravity) * drive.omega(),
        collision_time: valid.contact.collision_time,
        smaller_radius: valid
            .species
            .lower
            .radius()
            .min(valid.species.tracer.radius()),
        heavy_tracer_ratio: (valid.species.tracer.mass() / valid.species.lower.mass()).max(1.0),
    })
}

#[test]
fn a_tracer_sixty_times_heavier_or_a_hundred_times_lighter_keeps_its_overlaps_to_t_c() {
    // s46's tracer is 0.59 times a lower sphere's mass; density x100 makes it 59 times, /100
    // 0.0059 times. The contact table derives k_n and gamma_n from each pair's m_eff, so both
    // run at the preset's t_c and n, and the light tracer's contacts overlap no more than any
    // other; the heavy one presses a lower sphere into the plate by sqrt(59) times more (a
    // k_n of the wrong mass would let it sink in by up to 10 times that again).
    for factor in [100.0, 0.01] {
        for integrator in Integrator::ALL {
            let mut scene = presets::load("s46").unwrap();
            scene.species.tracer.density *= factor;
            scene.time.integrator = integrator;
            let what = format!("density x{factor} {integrator:?}");
            shaken_statistics(scene)
                .unwrap_or_else(|e| panic!("{what}: {e}"))
                .assert_overlaps_within_the_impact_bound(&what);
        }
    }
}

#[test]
fn collision_times_from_1e_7_to_1e_3_keep_overlaps_to_t_c_or_name_the_overlap_limit() {
    for integrator in Integrator::ALL {
        // t_c = 1e-7 s (dt = 4e-9 s) in fz: the tracer on the frozen shaken lattice moves at
        // once, so 15 ms of settling and 3 frames (4.5e6 steps of one mobile sphere) give
        // statistics; in s46 the tracer would still be at rest (<v^2> = 0, F = 0/0) that soon.
        // Overlaps shrink with t_c: 1e-6 of a radius at 1e-7 s, 6e-3 at 1e-4 s.
        for (preset, tc, settle, frames) in [("fz", 1e-7, 0.015, 3.0), ("s46", 1e-4, 0.05, 20.0)] {
            let mut scene = presets::load(preset).unwrap();
            scene.contact.collision_time = tc;
            scene.time.integrator = integrator;
            let what = format!("{preset} t_c = {tc} {integrator:?}");
            shaken_statistics_over(scene, settle, frames)
                .unwrap_or_else(|e| panic!("{what}: {e}"))
                .assert_overlaps_within_the_impact_bound(&what);
        }
        let mut soft = presets::load("s46").unwrap();
        soft.contact.collision_time = 1e-3;
        soft.time.integrator = integrator;
        let Err(err) = shaken_statistics(soft) else {
            panic!("{integrator:?}: t_c = 1e-3 s overlaps beyond 2 % without an error")
        };
        assert!(err.contains("max_overlap_ratio"), "{integrator:?}: {err}");
    }
}

#[test]
fn gamma_ten_shakes_the_lower_layer_harder_than_gamma_two_in_every_scheme() {
    // The plate's peak speed is five times higher. The lower layer's 46 spheres give its
    // <v^2> from 20 frames (about 3 times Gamma = 2's here); the one tracer's 20 frames hold
    // too few collisions to order two drives.
    for integrator in Integrator::ALL {
        let lower_v2 = |gamma: f64| {
            let mut scene = presets::load("s46").unwrap();
            scene.drive.gamma_rms = Some(gamma);
            scene.time.integrator = integrator;
            shaken_statistics(scene)
                .unwrap_or_else(|e| panic!("Gamma = {gamma} {integrator:?}: {e}"))
                .v2(bilayer::stats::Species::Lower)
        };
        let (weak, strong) = (lower_v2(2.0), lower_v2(10.0));
        assert!(
            strong > weak,
            "{integrator:?}: lower-layer <v^2> {strong:.3e} at Gamma = 10, {weak:.3e} at 2 m^2/s^2"
        );
    }
}
