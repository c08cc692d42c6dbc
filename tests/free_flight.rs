//! Closed-form free flight (`time.free_flight`, `bilayer::dem::free_flight`) against plain
//! velocity Verlet: the checking mode finds no missed contact on the presets and at the
//! extremes, and from the same state the two schemes diverge no faster than two plain runs
//! started one ulp apart.

use bilayer::contact::normal::NormalLaw;
use bilayer::contact::tangential::TangentialLaw;
use bilayer::dem::boundary::Boundary;
use bilayer::dem::{self, Domain, Engine, EngineVisitor, NativeRun};
use bilayer::scene::{placement, presets, FreeFlight, PairKind, Scene};
use bilayer::trajectory::{Frame, TrajectoryHeader};
use bilayer::valid::ValidScene;

fn with_free_flight(scene: &Scene, mode: FreeFlight) -> ValidScene {
    let mut s = scene.clone();
    s.time.free_flight = Some(mode);
    ValidScene::unchecked(s).unwrap()
}

/// `scene` cut to `settle` s of unrecorded running and `sample` s recorded.
fn shortened(mut scene: Scene, settle: f64, sample: f64) -> Scene {
    scene.time.settle = settle;
    scene.time.transient = 0.0;
    scene.time.sample = sample.max(2.0 * scene.frame_interval());
    scene
}

fn run(scene: &ValidScene) -> Result<NativeRun, dem::SimError> {
    let mut sink = |_: &TrajectoryHeader, _: &Frame| {};
    dem::run(scene, 0, &mut sink, &mut |_| {})
}

/// Runs `scene` checked and plain: the checked run must finish (no sleeper ever within reach
/// of anything), must have let spheres sleep (else it checked nothing), and must reach a
/// largest overlap of the plain run's order.
fn assert_no_missed_contact(what: &str, scene: &Scene) {
    let checked = run(&with_free_flight(scene, FreeFlight::ClosedFormChecked))
        .unwrap_or_else(|e| panic!("{what}: {e}"));
    let plain = run(&with_free_flight(scene, FreeFlight::Stepped)).unwrap();
    let counts = checked.free_flight.expect("closed-form counts");
    let slept = 1.0 - counts.stepped_fraction();
    assert!(
        slept > 0.01,
        "{what}: only {:.1} % of the sphere-steps slept; the check judged little",
        100.0 * slept
    );
    let (a, b) = (checked.max_overlap_ratio, plain.max_overlap_ratio);
    assert!(
        a > 0.0 && a < 2.0 * b && b < 2.0 * a,
        "{what}: largest overlap {a:.3e} (closed form) against {b:.3e} (plain)"
    );
}

#[test]
fn the_checking_mode_finds_no_missed_contact_on_the_presets() {
    for name in ["s46", "s52", "ph", "fz"] {
        let scene = shortened(presets::load(name).unwrap(), 0.05, 0.02);
        assert_no_missed_contact(name, &scene);
    }
}

fn set_all_pairs(scene: &mut Scene, restitution: f64) {
    for kind in PairKind::ALL {
        scene.contact.pair_mut(kind).restitution = restitution;
    }
}

#[test]
fn the_checking_mode_finds_no_missed_contact_at_the_extremes() {
    let s46 = shortened(presets::load("s46").unwrap(), 0.04, 0.01);
    let mut cases: Vec<(String, Scene)> = Vec::new();
    for gamma in [6.0, 10.0] {
        let mut s = s46.clone();
        s.drive.gamma_rms = Some(gamma);
        cases.push((format!("Gamma = {gamma}"), s));
    }
    let mut heavy = s46.clone();
    heavy.species.tracer.density *= 100.0;
    cases.push(("tracer x100 heavier".into(), heavy));
    let mut dead = s46.clone();
    set_all_pairs(&mut dead, 0.05);
    dead.drive.gamma_rms = Some(6.0);
    cases.push(("e = 0.05, Gamma = 6".into(), dead));
    let mut stiff = shortened(presets::load("s46").unwrap(), 0.003, 0.0);
    stiff.contact.collision_time = 1e-7;
    cases.push(("t_c = 1e-7 s".into(), stiff));
    let mut soft = s46.clone();
    soft.contact.collision_time = 1e-3;
    soft.contact.max_overlap_ratio = Some(0.45);
    cases.push(("t_c = 1e-3 s".into(), soft));
    for (what, scene) in cases {
        assert_no_missed_contact(&what, &scene);
    }
}

/// Largest difference of position (m) and velocity (m/s) between two frames.
fn divergence(a: &Frame, b: &Frame) -> (f64, f64) {
    let worst = |x: &[[f64; 3]], y: &[[f64; 3]]| {
        x.iter()
            .zip(y)
            .flat_map(|(p, q)| (0..3).map(move |k| (p[k] - q[k]).abs()))
            .fold(0.0, f64::max)
    };
    (
        worst(&a.positions, &b.positions),
        worst(&a.velocities, &b.velocities),
    )
}

/// The scene stepped (plain Verlet) and in closed-form free flight.
fn both_modes(scene: &Scene) -> (ValidScene, ValidScene) {
    (
        with_free_flight(scene, FreeFlight::Stepped),
        with_free_flight(scene, FreeFlight::ClosedForm),
    )
}

/// The engine of `scene` from `placed`.
fn engine<N: NormalLaw, T: TangentialLaw, B: Boundary>(
    scene: &ValidScene,
    placed: &placement::Placement,
    boundary: B,
    domain: &Domain,
) -> Engine<N, T, B> {
    Engine::new(scene, placed, boundary, domain.lo, domain.extent)
}

/// Three engines from one placement: plain Verlet, plain Verlet with every coordinate of
/// every mobile sphere one ulp up, closed-form free flight; after each of `times` (s), the divergence of closed form
/// from plain and of the nudged plain run from plain.
struct Divergences<'a> {
    scene: &'a Scene,
    times: &'a [f64],
}

impl EngineVisitor for Divergences<'_> {
    type Output = Vec<((f64, f64), (f64, f64))>;
    fn visit<N: NormalLaw, T: TangentialLaw, B: Boundary>(
        self,
        boundary: B,
        domain: Domain,
        _name: String,
    ) -> Self::Output {
        let (plain_scene, free_scene) = both_modes(self.scene);
        let placed = placement::place(&plain_scene, 0);
        let make = |scene| engine::<N, T, B>(scene, &placed, boundary, &domain);
        let (mut plain, mut nudged, mut free) =
            (make(&plain_scene), make(&plain_scene), make(&free_scene));
        // Every coordinate of every mobile sphere one ulp up: the closed form rounds every
        // sleeper's position and velocity differently from the steps, so the yardstick
        // perturbs them all too.
        for i in nudged.particles.mobile() {
            let p = &mut nudged.particles;
            for k in 0..3 {
                p.pos[i][k] = p.pos[i][k].next_up();
                p.vel[i][k] = p.vel[i][k].next_up();
            }
        }
        let mut out = Vec::new();
        let mut frames = [Frame::empty(), Frame::empty(), Frame::empty()];
        for &t in self.times {
            let steps = plain_scene.steps_for(t) - plain.step;
            for e in [&mut plain, &mut nudged] {
                e.advance_steps(steps).unwrap();
            }
            free.advance_steps(steps).unwrap();
            plain.fill_frame(&mut frames[0]);
            nudged.fill_frame(&mut frames[1]);
            free.fill_frame(&mut frames[2]);
            out.push((
                divergence(&frames[0], &frames[2]),
                divergence(&frames[0], &frames[1]),
            ));
        }
        out
    }
}

/// Over the first 10 ms and 0.1 s, closed-form free flight stays as close to plain Verlet as
/// a plain run started one ulp apart does (within a factor that rounding's chaotic growth
/// allows: the two differences start at the rounding of different summation orders and of the
/// closed form, a few ulp, against one ulp).
#[test]
fn closed_form_free_flight_diverges_from_plain_verlet_as_rounding_does() {
    let mut dense = presets::load("s52").unwrap();
    dense.drive.gamma_rms = Some(6.0);
    set_all_pairs(&mut dense, 0.05);
    let cases = [
        ("s46", presets::load("s46").unwrap()),
        ("s52", presets::load("s52").unwrap()),
        ("ph", presets::load("ph").unwrap()),
        ("dense, Gamma = 6, e = 0.05", dense),
    ];
    for (what, scene) in cases {
        let times = [0.01, 0.1];
        let got = dem::dispatch(
            &scene,
            Divergences {
                scene: &scene,
                times: &times,
            },
        );
        for (&t, ((dx, dv), (ux, uv))) in times.iter().zip(got) {
            eprintln!(
                "{what} at {t} s: closed form - plain {dx:.3e} m, {dv:.3e} m/s; \
                 one ulp - plain {ux:.3e} m, {uv:.3e} m/s"
            );
            let allowed = |ulp: f64, floor: f64| 1e3 * ulp.max(floor);
            assert!(
                dx <= allowed(ux, 1e-15) && dv <= allowed(uv, 1e-13),
                "{what} at {t} s: closed form departs by {dx:.3e} m, {dv:.3e} m/s; \
                 one ulp gives {ux:.3e} m, {uv:.3e} m/s"
            );
        }
    }
}

/// In the plate frame gravity follows the drive, so a free sphere's path is no parabola: the
/// closed form is refused there, naming the field.
#[test]
fn closed_form_free_flight_is_refused_in_the_plate_frame() {
    let mut scene = presets::load("s46").unwrap();
    scene.drive.frame = bilayer::scene::Frame::Plate;
    scene.time.free_flight = Some(FreeFlight::ClosedForm);
    let err = scene
        .validate()
        .expect_err("the plate frame has no parabolas");
    assert!(err.to_string().contains("time.free_flight"), "{err}");
    scene.time.free_flight = Some(FreeFlight::Stepped);
    scene.validate().unwrap();
}

/// The tracer of s46 placed 15 mm higher falls freely for about 50 ms. Over the first 30 ms
/// (37 500 steps) the closed-form arc and plain Verlet's steps, exact for constant gravity
/// both, differ only by the steps' accumulated rounding: at most a few ulp of the height and
/// of the speed per step.
struct FreeFall<'a>(&'a Scene);

impl EngineVisitor for FreeFall<'_> {
    type Output = ([f64; 3], [f64; 3], u64);
    fn visit<N: NormalLaw, T: TangentialLaw, B: Boundary>(
        self,
        boundary: B,
        domain: Domain,
        _name: String,
    ) -> Self::Output {
        let (plain_scene, free_scene) = both_modes(self.0);
        let mut placed = placement::place(&plain_scene, 0);
        let tracer = placed.positions.len() - 1;
        placed.positions[tracer][2] += 0.015;
        let make = |scene| engine::<N, T, B>(scene, &placed, boundary, &domain);
        let (mut plain, mut free) = (make(&plain_scene), make(&free_scene));
        let steps = plain_scene.steps_for(0.03);
        plain.advance_steps(steps).unwrap();
        free.advance_steps(steps).unwrap();
        let (mut a, mut b) = (Frame::empty(), Frame::empty());
        plain.fill_frame(&mut a);
        free.fill_frame(&mut b);
        let diff = |x: [f64; 3], y: [f64; 3]| [0, 1, 2].map(|k| (x[k] - y[k]).abs());
        (
            diff(a.positions[tracer], b.positions[tracer]),
            diff(a.velocities[tracer], b.velocities[tracer]),
            steps,
        )
    }
}

#[test]
fn a_free_fall_on_the_arc_is_the_plain_steps_to_their_rounding() {
    let scene = presets::load("s46").unwrap();
    let (dx, dv, steps) = dem::dispatch(&scene, FreeFall(&scene));
    // One ulp of a 2 cm height and of a 0.3 m/s speed, per step, four times over.
    let (ulp_x, ulp_v) = (f64::EPSILON * 0.02, f64::EPSILON * 0.3);
    let n = steps as f64;
    eprintln!("free fall over {steps} steps: position {dx:?} m, velocity {dv:?} m/s");
    assert!(
        dx.iter().all(|&d| d <= 4.0 * n * ulp_x) && dv.iter().all(|&d| d <= 4.0 * n * ulp_v),
        "closed form and steps differ by {dx:?} m, {dv:?} m/s over {steps} steps"
    );
    assert!(
        dx[2] > 0.0 || dv[2] > 0.0,
        "bit for bit alike: the tracer was stepped, not left on its arc"
    );
}
