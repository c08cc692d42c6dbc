//! Statistics on synthetic frames from known processes: moments and flatness, error bars and
//! their coverage, camera velocities, radial cuts, exact merges and the output files.

use bilayer::scene::Geometry;
use bilayer::stats::{
    output, table, Cut, ErrorStatus, GroupSummary, NeumaierSum, Recorder, Species, StatsConfig,
    Summary, VelocityKind,
};
use bilayer::trajectory::{Frame, FrameSink, TrajectoryHeader};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

/// Camera interval (s).
const DT: f64 = 1.0 / 955.0;
/// Period of the synthetic periodic box (m).
const BOX: f64 = 0.05;

fn periodic_config() -> StatsConfig {
    StatsConfig {
        geometry: Geometry::Periodic { lx: BOX, ly: BOX },
        radial_cuts: vec![0.5],
        pdf_bin_width: 1e-3,
    }
}

fn header(config: &StatsConfig, n_lower: usize) -> TrajectoryHeader {
    TrajectoryHeader {
        n_lower,
        frame_interval: DT,
        geometry: config.geometry.clone(),
    }
}

/// A standard normal deviate (Box-Muller).
fn gaussian(rng: &mut ChaCha8Rng) -> f64 {
    let u1: f64 = 1.0 - rng.gen::<f64>();
    let u2: f64 = rng.gen();
    (-2.0 * u1.ln()).sqrt() * (2.0 * std::f64::consts::PI * u2).cos()
}

/// Feeds frames whose velocities come from `next_velocity(particle, component)` (m/s) and whose
/// positions are integrated with them and wrapped into the periodic box, so that the camera
/// velocity of frame k equals the instantaneous velocity of frame k.
fn run_periodic(
    n_particles: usize,
    frames: usize,
    mut next_velocity: impl FnMut(usize, usize) -> f64,
) -> Recorder {
    let config = periodic_config();
    let header = header(&config, n_particles - 1);
    let mut recorder = Recorder::from_config(config);
    let mut positions = vec![[0.5 * BOX, 0.5 * BOX, 0.0]; n_particles];
    for k in 0..frames {
        let velocities: Vec<[f64; 3]> = (0..n_particles)
            .map(|i| [next_velocity(i, 0), next_velocity(i, 1), 0.0])
            .collect();
        if k > 0 {
            // A non-finite velocity sample does not move the particle: a frame with a
            // non-finite position is refused by the recorder.
            let finite = |x: f64| if x.is_finite() { x } else { 0.0 };
            for (p, v) in positions.iter_mut().zip(&velocities) {
                p[0] = (p[0] + finite(v[0]) * DT).rem_euclid(BOX);
                p[1] = (p[1] + finite(v[1]) * DT).rem_euclid(BOX);
            }
        }
        let frame = Frame {
            step: k as u64,
            time: k as f64 * DT,
            positions: positions.clone(),
            velocities,
        };
        recorder.frame(&header, &frame).unwrap();
    }
    recorder
}

/// Independent AR(1) velocities v_t = phi v_(t-1) + sqrt(1 - phi^2) sigma xi, started from the
/// stationary distribution, for every particle and component.
fn ar1_run(seed: u64, phi: f64, sigma: f64, n_particles: usize, frames: usize) -> Recorder {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let mut state: Vec<f64> = (0..2 * n_particles)
        .map(|_| sigma * gaussian(&mut rng))
        .collect();
    let mut started = vec![false; 2 * n_particles];
    let kick = (1.0 - phi * phi).sqrt() * sigma;
    run_periodic(n_particles, frames, |i, c| {
        let s = 2 * i + c;
        if started[s] {
            state[s] = phi * state[s] + kick * gaussian(&mut rng);
        }
        started[s] = true;
        state[s]
    })
}

fn group(summary: &Summary, kind: VelocityKind, species: Species) -> &GroupSummary {
    summary.group(kind, species, Cut::All).unwrap()
}

fn assert_within_reported_error(g: &GroupSummary, flatness: f64, mean_v2: f64) {
    assert_eq!(g.errors.status, ErrorStatus::Reliable, "{:?}", g.errors);
    let f_err = g.errors.flatness_err.unwrap();
    let v2_err = g.errors.mean_v2_err.unwrap();
    assert!(
        (g.flatness - flatness).abs() < 3.0 * f_err,
        "{:?} {:?}: F = {} +- {f_err}, expected {flatness}",
        g.kind,
        g.species,
        g.flatness
    );
    assert!(
        (g.mean_v2 - mean_v2).abs() < 3.0 * v2_err,
        "{:?} {:?}: <v^2> = {} +- {v2_err}, expected {mean_v2}",
        g.kind,
        g.species,
        g.mean_v2
    );
}

#[test]
fn iid_gaussian_velocities_have_flatness_three_within_the_reported_error() {
    let sigma = 0.1;
    let mut rng = ChaCha8Rng::seed_from_u64(1);
    let summary = run_periodic(5, 20_000, |_, _| sigma * gaussian(&mut rng)).finish();
    for kind in VelocityKind::ALL {
        for species in Species::ALL {
            let g = group(&summary, kind, species);
            assert_within_reported_error(g, 3.0, sigma * sigma);
            let tau = g.errors.tau_int_frames.unwrap();
            assert!(
                tau < 1.0,
                "{kind:?} {species:?}: uncorrelated tau_int = {tau}"
            );
        }
    }
}

#[test]
fn uniform_velocities_have_flatness_nine_fifths_within_the_reported_error() {
    let a = 0.2;
    let mut rng = ChaCha8Rng::seed_from_u64(2);
    let summary = run_periodic(5, 20_000, |_, _| rng.gen_range(-a..a)).finish();
    for species in Species::ALL {
        let g = group(&summary, VelocityKind::Instantaneous, species);
        assert_within_reported_error(g, 9.0 / 5.0, a * a / 3.0);
    }
}

#[test]
fn ar1_velocities_give_the_known_correlation_time() {
    let phi: f64 = 0.9;
    let frames = 200_000;
    let summary = ar1_run(3, phi, 0.1, 5, frames).finish();
    // The errors are of <v^2> and F, so tau_int is read off their blocking curve: v^2 of a
    // Gaussian AR(1) is correlated as phi^(2l), tau_int = (1 + phi^2) / (2 (1 - phi^2)) = 4.76
    // frames (that of v itself, 9.5, does not enter). tau = (err(L)/err(1))^2 / 2 at the
    // plateau, with err(L) known to 1/sqrt(2 (B - 1)) ~ 1.3 % at B ~ 3000 blocks (2.5 % in tau),
    // and F's own tau (the larger is quoted) a little above: 12 %.
    let expected = (1.0 + phi * phi) / (2.0 * (1.0 - phi * phi));
    for kind in VelocityKind::ALL {
        let e = &group(&summary, kind, Species::Lower).errors;
        let tau = e.tau_int_frames.unwrap();
        assert!(
            (tau / expected - 1.0).abs() < 0.12,
            "{kind:?}: tau_int = {tau} frames, expected {expected}"
        );
        assert!((e.tau_int_s.unwrap() - tau * DT).abs() < 1e-15);
        assert!(e.block_frames.unwrap() as f64 >= 10.0 * tau);
    }
}

/// Variance over seeds and mean reported variance of one estimator.
struct Coverage {
    truth: f64,
    values: Vec<f64>,
    errors: Vec<f64>,
    naive_errors: Vec<f64>,
}

impl Coverage {
    fn scatter_variance(&self) -> f64 {
        let k = self.values.len() as f64;
        let mean = self.values.iter().sum::<f64>() / k;
        self.values.iter().map(|x| (x - mean).powi(2)).sum::<f64>() / (k - 1.0)
    }

    fn mean_square(errors: &[f64]) -> f64 {
        errors.iter().map(|e| e * e).sum::<f64>() / errors.len() as f64
    }

    fn fraction_covered(&self) -> f64 {
        let hits = self
            .values
            .iter()
            .zip(&self.errors)
            .filter(|(x, e)| (*x - self.truth).abs() <= **e)
            .count();
        hits as f64 / self.values.len() as f64
    }
}

#[test]
fn ar1_error_bars_match_the_scatter_over_seeds() {
    const SEEDS: usize = 64;
    let (phi, sigma) = (0.9, 0.1);
    let runs: Vec<Recorder> = (0..SEEDS as u64)
        .map(|seed| ar1_run(100 + seed, phi, sigma, 4, 32768))
        .collect();
    let mut flatness = Coverage {
        truth: 3.0,
        values: vec![],
        errors: vec![],
        naive_errors: vec![],
    };
    let mut mean_v2 = Coverage {
        truth: sigma * sigma,
        values: vec![],
        errors: vec![],
        naive_errors: vec![],
    };
    // The one-sided 1-sigma plateau test refuses a true plateau now and then (each level
    // passes ~84 % of the time): such a seed says so and is left out; at most one in ten may.
    let mut refused = 0;
    for run in &runs {
        let summary = run.finish();
        let g = group(&summary, VelocityKind::Instantaneous, Species::Lower);
        if g.errors.status != ErrorStatus::Reliable {
            assert_eq!(g.errors.status, ErrorStatus::NoPlateau, "{:?}", g.errors);
            assert!(g.errors.mean_v2_err.is_none());
            refused += 1;
            continue;
        }
        flatness.values.push(g.flatness);
        flatness.errors.push(g.errors.flatness_err.unwrap());
        flatness
            .naive_errors
            .push(g.levels[0].flatness_err.unwrap());
        mean_v2.values.push(g.mean_v2);
        mean_v2.errors.push(g.errors.mean_v2_err.unwrap());
        mean_v2.naive_errors.push(g.levels[0].mean_v2_err.unwrap());
    }
    assert!(
        refused <= SEEDS / 10,
        "{refused} of {SEEDS} seeds found no plateau"
    );
    // With K = 64 seeds the scatter variance is known to sqrt(2 / 63) = 18 %, and the fraction
    // inside +-1 error to sqrt(0.68 * 0.32 / 64) = 0.058: the bounds are three of each.
    for (name, c) in [("F", &flatness), ("<v^2>", &mean_v2)] {
        let ratio = c.scatter_variance() / Coverage::mean_square(&c.errors);
        assert!(
            (0.47..1.53).contains(&ratio),
            "{name}: scatter variance / reported variance = {ratio}"
        );
        let naive = c.scatter_variance() / Coverage::mean_square(&c.naive_errors);
        assert!(
            naive > 2.5,
            "{name}: the uncorrelated error should be too small, ratio {naive}"
        );
        let covered = c.fraction_covered();
        assert!(
            (0.51..0.86).contains(&covered),
            "{name}: {covered} of seeds within 1 error"
        );
    }
    let ensemble = Summary::of_runs(&runs).unwrap();
    let g = group(&ensemble, VelocityKind::Instantaneous, Species::Lower);
    let (blocking, seeds) = (g.errors.flatness_err.unwrap(), g.seeds.flatness.unwrap());
    // The standard error of a standard deviation over 64 seeds is 1/sqrt(2 * 63) = 9 %.
    assert!(
        (blocking / seeds - 1.0).abs() < 0.27,
        "ensemble F error {blocking} vs seed scatter {seeds}"
    );
    assert_eq!(g.seeds.per_run.len(), SEEDS);
    assert_eq!(g.quoted.source, bilayer::stats::ErrorSource::Runs);
    assert_eq!(g.quoted.dof, Some((SEEDS - 1) as f64));
    assert_eq!(g.quoted.flatness_err, g.seeds.flatness);
    assert!(g.quoted.consistency.unwrap().consistent(), "{:?}", g.quoted);
}

/// A frame as (time in s, positions in m, velocities in m/s).
type FrameData = (f64, Vec<[f64; 3]>, Vec<[f64; 3]>);

/// Feeds explicit frames into a recorder.
fn feed(config: StatsConfig, n_lower: usize, frames: &[FrameData]) -> Recorder {
    let header = header(&config, n_lower);
    let mut recorder = Recorder::from_config(config);
    for (k, (time, positions, velocities)) in frames.iter().enumerate() {
        let frame = Frame {
            step: k as u64,
            time: *time,
            positions: positions.clone(),
            velocities: velocities.clone(),
        };
        recorder.frame(&header, &frame).unwrap();
    }
    recorder
}

#[test]
fn camera_velocity_of_uniform_motion_is_that_velocity_across_the_periodic_boundary() {
    let u = [0.9, -0.4]; // m/s: crosses the 0.05 m box every ~50 ms
    let mut t = 0.0;
    let frames: Vec<_> = (0..200)
        .map(|k| {
            t += DT * (1.0 + 0.3 * (k as f64).sin().powi(2)); // uneven intervals
            let p = |x0: f64, c: usize| (x0 + u[c] * t).rem_euclid(BOX);
            let positions = vec![
                [p(0.01, 0), p(0.02, 1), 0.0],
                [p(0.04, 0), p(0.001, 1), 0.0],
            ];
            (t, positions, vec![[0.0; 3]; 2])
        })
        .collect();
    let summary = feed(periodic_config(), 1, &frames).finish();
    for species in Species::ALL {
        let g = group(&summary, VelocityKind::Camera, species);
        assert_eq!(g.samples, 2 * 199);
        let (m1, m2) = ((u[0] + u[1]) / 2.0, (u[0] * u[0] + u[1] * u[1]) / 2.0);
        let m4 = (u[0].powi(4) + u[1].powi(4)) / 2.0;
        for (got, want) in [(g.mean_v, m1), (g.mean_v2, m2), (g.mean_v4, m4)] {
            assert!(
                (got / want - 1.0).abs() < 1e-9,
                "{species:?}: {got} vs {want}"
            );
        }
        let still = group(&summary, VelocityKind::Instantaneous, species);
        assert_eq!((still.samples, still.mean_v2), (2 * 200, 0.0));
    }
}

#[test]
fn radial_cuts_count_particle_centres_within_r_and_camera_samples_at_midpoints() {
    let config = StatsConfig {
        geometry: Geometry::Circular {
            radius: 2.0,
            side_faces: None,
        },
        radial_cuts: vec![0.25, 0.4],
        pdf_bin_width: 0.01,
    };
    // Lower spheres at r = 0.3, 0.5 (on the r/R = 0.25 boundary), 0.7 and 1.9 m, at rest.
    let lower = [
        [0.3, 0.0, 0.0],
        [0.0, -0.5, 0.0],
        [-0.7, 0.0, 0.0],
        [0.0, 1.9, 0.0],
    ];
    // The tracer jumps along a chord between (-0.6, 0.3) and (0.6, 0.3), r = 0.67 m, so its
    // camera samples sit at the midpoint (0, 0.3) m, inside every cut.
    let frames: Vec<_> = (0..10)
        .map(|k| {
            let x = if k % 2 == 0 { -0.6 } else { 0.6 };
            let mut positions = lower.to_vec();
            positions.push([x, 0.3, 0.0]);
            (k as f64 * DT, positions, vec![[0.1, -0.1, 0.0]; 5])
        })
        .collect();
    let summary = feed(config, 4, &frames).finish();
    let cuts: Vec<Cut> = summary.groups.iter().map(|g| g.cut).take(3).collect();
    let count = |kind, species, cut| summary.group(kind, species, cut).unwrap().samples;
    let per_frame = |kind, species| -> Vec<u64> {
        let frames = if kind == VelocityKind::Camera { 9 } else { 10 };
        cuts.iter()
            .map(|&c| count(kind, species, c) / (2 * frames))
            .collect()
    };
    assert_eq!(
        per_frame(VelocityKind::Instantaneous, Species::Lower),
        [4, 2, 3]
    );
    assert_eq!(per_frame(VelocityKind::Camera, Species::Lower), [4, 2, 3]);
    assert_eq!(
        per_frame(VelocityKind::Instantaneous, Species::Tracer),
        [1, 0, 1]
    );
    assert_eq!(per_frame(VelocityKind::Camera, Species::Tracer), [1, 1, 1]);
    assert_eq!(
        cuts[1],
        Cut::Within {
            r_over_radius: 0.25,
            r: 0.5
        }
    );
}

#[test]
fn a_periodic_box_has_only_the_full_cell() {
    let summary = Recorder::from_config(periodic_config()).finish();
    assert_eq!(summary.groups.len(), 4);
    assert!(summary.groups.iter().all(|g| g.cut == Cut::All));
}

/// Velocities that are multiples of 1/8 m/s, so every sum of v, v^2 and v^4 is exact.
fn dyadic_run(seed: u64, frames: usize) -> Recorder {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    run_periodic(3, frames, |_, _| rng.gen_range(-40i32..=40) as f64 / 8.0)
}

#[test]
fn merging_two_halves_equals_one_run_on_the_whole() {
    let whole = dyadic_run(7, 4096).finish();
    let mut rng = ChaCha8Rng::seed_from_u64(7);
    let mut draw = || rng.gen_range(-40i32..=40) as f64 / 8.0;
    // The same sequence of draws, split after 2048 frames.
    let velocities: Vec<f64> = (0..4096 * 6).map(|_| draw()).collect();
    let mut it = velocities.iter();
    let mut first = run_periodic(3, 2048, |_, _| *it.next().unwrap());
    let second = run_periodic(3, 2048, |_, _| *it.next().unwrap());
    first.merge(&second).unwrap();
    let merged = first.finish();
    assert_eq!((merged.frames, merged.runs), (4096, 2));
    for (w, m) in whole.groups.iter().zip(&merged.groups) {
        if w.kind == VelocityKind::Camera {
            // No camera pair spans the two runs: 4094 pairs instead of 4095.
            assert_eq!(m.samples, w.samples / 4095 * 4094, "{:?}", w.species);
            continue;
        }
        assert_eq!(m.samples, w.samples);
        assert_eq!(
            (m.mean_v, m.mean_v2, m.mean_v4),
            (w.mean_v, w.mean_v2, w.mean_v4)
        );
        assert_eq!(m.pdf, w.pdf);
        // Blocks of up to 2048 frames are the same blocks; the one 4096-frame block is lost.
        assert_eq!(m.levels.len() + 1, w.levels.len());
        for (lm, lw) in m.levels.iter().zip(&w.levels) {
            assert_eq!((lm.block_frames, lm.blocks), (lw.block_frames, lw.blocks));
            let (em, ew) = (lm.flatness_err.unwrap(), lw.flatness_err.unwrap());
            assert!((em / ew - 1.0).abs() < 1e-12, "{em} vs {ew}");
        }
        let runs: Vec<u64> = m.seeds.per_run.iter().map(|r| r.samples).collect();
        assert_eq!(runs, [w.samples / 2, w.samples / 2]);
    }
}

#[test]
fn compensated_sum_keeps_1e8_tiny_terms_next_to_a_large_one() {
    let mut sum = NeumaierSum::default();
    let mut naive = 0.0;
    sum.add(1.0);
    naive += 1.0;
    for _ in 0..100_000_000 {
        sum.add(1e-16);
        naive += 1e-16;
    }
    let exact = 1.0 + 1e-8;
    assert!(
        (sum.value() - exact).abs() < 1e-15,
        "compensated {} vs {exact}",
        sum.value()
    );
    assert_eq!(naive, 1.0, "the naive sum should lose every tiny term");
}

#[test]
fn a_short_run_says_its_error_is_unknown_rather_than_quoting_one() {
    let summary = ar1_run(9, 0.9, 0.1, 3, 1000).finish();
    let g = group(&summary, VelocityKind::Instantaneous, Species::Lower);
    let e = g.errors;
    assert!(
        matches!(e.status, ErrorStatus::TooFewBlocks | ErrorStatus::NoPlateau),
        "{e:?}"
    );
    assert_eq!(
        (e.flatness_err, e.mean_v2_err, e.blocks),
        (None, None, None)
    );
    assert_eq!(g.quoted.source, bilayer::stats::ErrorSource::None);
    assert_eq!((g.quoted.mean_v2_err, g.quoted.flatness_err), (None, None));
    assert!(g.quoted.frames_needed.unwrap() > 1000.0, "{:?}", g.quoted);
}

#[test]
fn non_finite_samples_are_counted_and_kept_out_of_the_moments() {
    let mut k = 0;
    let summary = run_periodic(2, 100, |_, _| {
        k += 1;
        if k == 10 {
            f64::NAN
        } else {
            0.5
        }
    })
    .finish();
    let g = group(&summary, VelocityKind::Instantaneous, Species::Lower);
    assert_eq!((g.samples, g.non_finite, g.mean_v2), (199, 1, 0.25));
}

#[test]
fn gaussian_pdf_matches_the_gaussian_within_counting_error() {
    let mut rng = ChaCha8Rng::seed_from_u64(4);
    let summary = run_periodic(5, 20_000, |_, _| 0.1 * gaussian(&mut rng)).finish();
    let g = group(&summary, VelocityKind::Instantaneous, Species::Lower);
    let mass: f64 = g.pdf.iter().map(|p| p.pdf * 0.2).sum();
    assert!((mass - 1.0).abs() < 1e-12, "pdf mass {mass}");
    for p in g.pdf.iter().filter(|p| p.v_over_sigma.abs() < 3.0) {
        // Counting error of a bin of width 0.2 sigma; rebinning 0.01-sigma bins adds < 1e-4.
        let sd = (p.gaussian / (g.samples as f64 * 0.2)).sqrt();
        assert!(
            (p.pdf - p.gaussian).abs() < 4.0 * sd,
            "at {}: {} vs {}",
            p.v_over_sigma,
            p.pdf,
            p.gaussian
        );
    }
}

/// 600 frames of two lower spheres and the tracer at uniform random places in a 1 cm cell with
/// uniform random velocities (m/s): short, but long enough for quoted errors.
fn small_fixed_summary() -> Summary {
    let config = StatsConfig {
        geometry: Geometry::Circular {
            radius: 0.01,
            side_faces: None,
        },
        radial_cuts: vec![0.5],
        pdf_bin_width: 0.01,
    };
    let mut rng = ChaCha8Rng::seed_from_u64(5);
    let frames: Vec<_> = (0..600)
        .map(|k| {
            let mut place = || {
                [
                    rng.gen_range(-0.007..0.007),
                    rng.gen_range(-0.007..0.007),
                    0.0,
                ]
            };
            let positions = vec![place(), place(), place()];
            let mut velocity = || [rng.gen_range(-0.1..0.1), rng.gen_range(-0.1..0.1), 0.0];
            let velocities = vec![velocity(), velocity(), velocity()];
            (k as f64 * DT, positions, velocities)
        })
        .collect();
    feed(config, 2, &frames).finish()
}

#[test]
fn stats_csv_and_table_of_a_small_fixed_input() {
    let summary = small_fixed_summary();
    // Named without the module path, so the snapshot is the same from any test binary.
    insta::with_settings!({ prepend_module_to_snapshot => false }, {
        insta::assert_snapshot!("stats_csv", output::stats_csv(&summary));
        insta::assert_snapshot!("stats_table", table(&summary));
    });
}

#[test]
fn output_files_are_written_and_readable() {
    let summary = small_fixed_summary();
    let dir = tempfile::tempdir().unwrap();
    bilayer::output::write_statistics(&summary, dir.path()).unwrap();
    let json: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(dir.path().join("summary.json")).unwrap())
            .unwrap();
    assert_eq!(
        json["groups"].as_array().unwrap().len(),
        summary.groups.len()
    );
    let stats = std::fs::read_to_string(dir.path().join("stats.csv")).unwrap();
    assert_eq!(stats.lines().count(), summary.groups.len() + 1);
    let pdf = std::fs::read_to_string(dir.path().join("pdf.csv")).unwrap();
    assert_eq!(pdf.lines().next(), Some(output::PDF_HEADER));
    let columns = output::PDF_HEADER.split(',').count();
    assert!(pdf.lines().all(|l| l.split(',').count() == columns));
    let leftovers = std::fs::read_dir(dir.path()).unwrap().count();
    assert_eq!(leftovers, 3, "temporary files left behind");
}

#[test]
fn a_recorder_from_a_preset_has_its_radial_cuts() {
    let scene = bilayer::scene::presets::load("s46").unwrap();
    let summary = Recorder::new(&scene).finish();
    let radius = scene.cell_radius().unwrap();
    let cuts: Vec<Cut> = summary.groups.iter().map(|g| g.cut).take(7).collect();
    assert_eq!(
        summary.groups.len(),
        2 * 2 * (1 + scene.sampling.radial_cuts.len())
    );
    assert_eq!(cuts[0], Cut::All);
    for (cut, &f) in cuts[1..].iter().zip(&scene.sampling.radial_cuts) {
        assert_eq!(
            *cut,
            Cut::Within {
                r_over_radius: f,
                r: f * radius
            }
        );
    }
}

mod properties {
    use super::*;
    use proptest::prelude::{prop_assert, prop_assert_eq, proptest, ProptestConfig};

    proptest! {
        #![proptest_config(ProptestConfig::with_cases(32))]

        #[test]
        fn merge_at_any_split_keeps_every_instantaneous_sample(seed in 0u64..1000, split in 1usize..199) {
            let mut rng = ChaCha8Rng::seed_from_u64(seed);
            let velocities: Vec<f64> = (0..200 * 4).map(|_| rng.gen_range(-40i32..=40) as f64 / 8.0).collect();
            let mut all = velocities.iter();
            let whole = run_periodic(2, 200, |_, _| *all.next().unwrap()).finish();
            let mut it = velocities.iter();
            let mut first = run_periodic(2, split, |_, _| *it.next().unwrap());
            first.merge(&run_periodic(2, 200 - split, |_, _| *it.next().unwrap()))
                .unwrap();
            let merged = first.finish();
            for species in Species::ALL {
                let (w, m) = (group(&whole, VelocityKind::Instantaneous, species), group(&merged, VelocityKind::Instantaneous, species));
                prop_assert_eq!(m.samples, w.samples);
                prop_assert_eq!((m.mean_v, m.mean_v2, m.mean_v4), (w.mean_v, w.mean_v2, w.mean_v4));
                prop_assert_eq!(&m.pdf, &w.pdf);
            }
        }

        #[test]
        fn camera_velocity_recovers_any_uniform_motion(
            ux in -20.0f64..20.0, uy in -20.0f64..20.0, x0 in 0.0f64..BOX, y0 in 0.0f64..BOX,
        ) {
            // |u| dt stays under half the period, so the minimum image is the true displacement.
            let frames: Vec<FrameData> = (0..20)
                .map(|k| {
                    let t = k as f64 * DT;
                    let p = [(x0 + ux * t).rem_euclid(BOX), (y0 + uy * t).rem_euclid(BOX), 0.0];
                    (t, vec![p, p], vec![[0.0; 3]; 2])
                })
                .collect();
            let summary = feed(periodic_config(), 1, &frames).finish();
            let g = group(&summary, VelocityKind::Camera, Species::Tracer);
            let want = (ux * ux + uy * uy) / 2.0;
            prop_assert!((g.mean_v2 - want).abs() <= 1e-9 * want.max(1.0), "{} vs {}", g.mean_v2, want);
            prop_assert!((g.mean_v - (ux + uy) / 2.0).abs() < 1e-9);
        }
    }
}

/// A real short native ensemble (s46, 4 runs of 1 s): the merged group is consistent with its
/// runs (samples add, <v^2> is their sample-weighted mean), its quoted error is the runs'
/// scatter with 3 degrees of freedom (std / sqrt 4 for the lower layer's full-cell <v^2>, whose
/// runs have equal samples), the chi^2 check of the runs against their own errors is there,
/// and a group whose runs do not all have samples says how many did.
#[test]
fn merged_and_per_run_statistics_of_a_real_short_ensemble_agree() {
    let mut scene = bilayer::scene::presets::load("s46").unwrap();
    scene.time.settle = 0.2;
    scene.time.transient = 0.05;
    scene.time.sample = 1.0;
    let e = bilayer::ensemble::run(
        &scene.validated().unwrap(),
        bilayer::codes::Code::Native,
        4,
        &|_| {},
        None,
    )
    .unwrap();
    for g in e
        .summary
        .groups
        .iter()
        .filter(|g| g.kind == VelocityKind::Camera)
    {
        let runs = &g.seeds.per_run;
        assert_eq!(runs.len(), 4);
        let samples: u64 = runs.iter().map(|r| r.samples).sum();
        assert_eq!(samples, g.samples, "{:?} {:?}", g.species, g.cut);
        let with: Vec<_> = runs.iter().filter(|r| r.samples > 0).collect();
        let weighted = with
            .iter()
            .map(|r| r.samples as f64 * r.mean_v2)
            .sum::<f64>()
            / samples as f64;
        assert!((weighted / g.mean_v2 - 1.0).abs() < 1e-12);
        if with.len() == 4 {
            assert_eq!(
                g.quoted.source,
                bilayer::stats::ErrorSource::Runs,
                "{:?}",
                g.quoted
            );
            assert_eq!(g.quoted.dof, Some(3.0));
            assert_eq!(g.quoted.mean_v2_err, g.seeds.mean_v2);
            if g.species == Species::Lower && g.cut == Cut::All {
                let m = with.iter().map(|r| r.mean_v2).sum::<f64>() / 4.0;
                let sd = (with.iter().map(|r| (r.mean_v2 - m).powi(2)).sum::<f64>() / 3.0).sqrt();
                let err = g.quoted.mean_v2_err.unwrap();
                assert!(
                    (err / (sd / 2.0) - 1.0).abs() < 1e-9,
                    "{err} vs {}",
                    sd / 2.0
                );
            }
            assert!(
                g.quoted.reason.contains("4 independent runs"),
                "{}",
                g.quoted.reason
            );
            assert!(g.quoted.n_eff.unwrap() > 0.0);
        } else {
            assert_ne!(g.quoted.source, bilayer::stats::ErrorSource::Runs);
        }
    }
}

#[test]
fn the_recorder_refuses_bad_frames_naming_what_is_wrong_and_records_nothing_of_them() {
    let config = periodic_config();
    let header = header(&config, 1);
    let frame = |step: u64, time: f64, x: f64| Frame {
        step,
        time,
        positions: vec![[x, 0.01, 0.0], [0.02, 0.02, 0.0]],
        velocities: vec![[0.1, 0.0, 0.0]; 2],
    };
    let mut recorder = Recorder::from_config(config.clone());
    recorder.frame(&header, &frame(0, 0.0, 0.01)).unwrap();
    let err = recorder.frame(&header, &frame(1, 0.0, 0.01)).unwrap_err();
    assert_eq!((err.step, err.time), (1, 0.0));
    assert!(err.to_string().contains("time order"), "{err}");
    let err = recorder
        .frame(&header, &frame(2, DT, f64::NAN))
        .unwrap_err();
    assert!(err.to_string().contains("particle 0's position"), "{err}");
    let mut short = frame(3, DT, 0.01);
    short.velocities.pop();
    let err = recorder.frame(&header, &short).unwrap_err();
    assert!(
        err.to_string().contains("2 positions but 1 velocities"),
        "{err}"
    );
    assert_eq!(recorder.frames(), 1, "refused frames are not recorded");
    recorder.frame(&header, &frame(4, DT, 0.011)).unwrap();
    let mut merged = recorder.clone();
    merged.merge(&recorder).unwrap();
    let err = merged
        .frame(&header, &frame(5, 2.0 * DT, 0.01))
        .unwrap_err();
    assert!(err.to_string().contains("merged recorder"), "{err}");
}

#[test]
fn a_frozen_lower_layer_writes_an_empty_flatness_and_says_why() {
    // Particle 2 is the tracer (Gaussian velocities); the two lower spheres never move.
    let mut rng = ChaCha8Rng::seed_from_u64(7);
    let summary = run_periodic(3, 200, |i, _| match i {
        2 => 0.05 * gaussian(&mut rng),
        _ => 0.0,
    })
    .finish();
    let lower = group(&summary, VelocityKind::Camera, Species::Lower);
    assert_eq!(lower.mean_v2, 0.0);
    let why = lower.flatness_undefined.as_deref().unwrap_or_default();
    assert!(why.contains("no motion"), "{why:?}");
    let tracer = group(&summary, VelocityKind::Camera, Species::Tracer);
    assert_eq!(tracer.flatness_undefined, None, "{}", tracer.flatness);

    let csv_text = output::stats_csv(&summary);
    assert!(
        !csv_text.contains("NaN") && !csv_text.contains("inf"),
        "{csv_text}"
    );
    let mut reader = csv::Reader::from_reader(csv_text.as_bytes());
    let header = reader.headers().unwrap().clone();
    let column = |name: &str| header.iter().position(|h| h == name).unwrap();
    let (species, cut, flatness) = (column("species"), column("cut"), column("flatness"));
    let rows: Vec<csv::StringRecord> = reader.records().map(Result::unwrap).collect();
    let lower_full = rows
        .iter()
        .find(|r| r[species] == *"lower" && r[cut] == *bilayer::stats::FULL_CELL)
        .unwrap();
    assert_eq!(&lower_full[flatness], "", "{lower_full:?}");

    let json = serde_json::to_value(&summary).unwrap();
    let reasons = json["groups"]
        .as_array()
        .unwrap()
        .iter()
        .filter(|g| g["flatness_undefined"].is_string())
        .count();
    assert!(reasons > 0, "summary.json gives no reason");
}
