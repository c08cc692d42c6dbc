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
            for (p, v) in positions.iter_mut().zip(&velocities) {
                p[0] = (p[0] + v[0] * DT).rem_euclid(BOX);
                p[1] = (p[1] + v[1] * DT).rem_euclid(BOX);
            }
        }
        let frame = Frame {
            step: k as u64,
            time: k as f64 * DT,
            positions: positions.clone(),
            velocities,
        };
        recorder.frame(&header, &frame);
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
    // tau_int of the mean-v series is (1 + phi) / (2 (1 - phi)) = 9.5 frames (that of v^2,
    // (1 + phi^2) / (2 (1 - phi^2)) = 4.76, is smaller). Stopping at the first negative rho
    // drops the tail phi^W / (1 - phi), about 0.4 frames (4 %) for W ~ 30 lags, and Sokal's
    // statistical error tau sqrt(2 (2W + 1) / N) is about 2.5 %: 12 % is the bias plus three
    // statistical errors.
    let expected = (1.0 + phi) / (2.0 * (1.0 - phi));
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
        .map(|seed| ar1_run(100 + seed, phi, sigma, 4, 8192))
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
    for run in &runs {
        let summary = run.finish();
        let g = group(&summary, VelocityKind::Instantaneous, Species::Lower);
        assert_eq!(g.errors.status, ErrorStatus::Reliable, "{:?}", g.errors);
        flatness.values.push(g.flatness);
        flatness.errors.push(g.errors.flatness_err.unwrap());
        flatness
            .naive_errors
            .push(g.levels[0].flatness_err.unwrap());
        mean_v2.values.push(g.mean_v2);
        mean_v2.errors.push(g.errors.mean_v2_err.unwrap());
        mean_v2.naive_errors.push(g.levels[0].mean_v2_err.unwrap());
    }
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
}
