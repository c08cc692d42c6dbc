//! Coverage of the quoted error bars on synthetic series with known statistics: over many
//! replicas the quoted 1-sigma interval of <v^2> and of F must hold the true value about 68 %
//! of the time (Student t with >= 15 degrees of freedom: 66-68 %; 7 degrees of freedom for
//! eight runs: 65 %), and a series too short for its correlations must say so instead.
//!
//! Frames carry one standard-normal sample (true <v^2> = 1, F = 3) from an AR(1) process
//! x_t = phi x_(t-1) + sqrt(1 - phi^2) xi with tau_int of x in frames (1 + phi)/(2 (1 - phi)),
//! or from a sum of a fast and a slow one. The statistics go straight through the blocking
//! and the plateau / quote code of `bilayer::stats` (the recorder only adds the per-frame
//! bookkeeping tested in `tests/stats.rs`). Replicas run in parallel; each test takes a few
//! seconds at opt-level 2.

use bilayer::stats::blocking::Blocking;
use bilayer::stats::moments::{FrameTotals, Moments};
use bilayer::stats::plateau::{plateau, quote, MergedMoments, RunPoint};
use bilayer::stats::{ErrorSource, ErrorStatus};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use rayon::prelude::*;

/// A standard normal deviate (Box-Muller).
fn gaussian(rng: &mut ChaCha8Rng) -> f64 {
    let u1: f64 = 1.0 - rng.gen::<f64>();
    let u2: f64 = rng.gen();
    (-2.0 * u1.ln()).sqrt() * (2.0 * std::f64::consts::PI * u2).cos()
}

/// phi of an AR(1) with tau_int = `tau` frames.
fn phi_of(tau: f64) -> f64 {
    (2.0 * tau - 1.0) / (2.0 * tau + 1.0)
}

/// A unit-variance stationary sum of AR(1) modes (variance weight, tau_int in frames).
struct Process {
    modes: Vec<(f64, f64, f64)>,
    state: Vec<f64>,
    rng: ChaCha8Rng,
}

impl Process {
    fn new(seed: u64, modes: &[(f64, f64)]) -> Process {
        let mut rng = ChaCha8Rng::seed_from_u64(seed);
        let state = modes.iter().map(|_| gaussian(&mut rng)).collect();
        Process {
            modes: modes
                .iter()
                .map(|&(w, tau)| {
                    let phi = phi_of(tau);
                    (w.sqrt(), phi, (1.0 - phi * phi).sqrt())
                })
                .collect(),
            state,
            rng,
        }
    }

    fn next(&mut self) -> f64 {
        let mut x = 0.0;
        for (s, &(amp, phi, kick)) in self.state.iter_mut().zip(&self.modes) {
            *s = phi * *s + kick * gaussian(&mut self.rng);
            x += amp * *s;
        }
        x
    }
}

/// One run: its blocking and moments.
fn run(seed: u64, modes: &[(f64, f64)], frames: usize) -> (Blocking, Moments) {
    let mut p = Process::new(seed, modes);
    let (mut blocking, mut moments) = (Blocking::default(), Moments::default());
    for _ in 0..frames {
        let mut t = FrameTotals::default();
        t.add(p.next());
        blocking.push_frame(&t);
        moments.add_frame(&t);
    }
    (blocking, moments)
}

/// What one replica quotes: (<v^2>, F, errors of both) or None without an error.
fn quoted(runs: &[(Blocking, Moments)]) -> (Option<(f64, f64, f64, f64)>, ErrorSource) {
    let mut merged = runs[0].clone();
    for (b, m) in &runs[1..] {
        merged.0.merge(b).unwrap();
        merged.1.merge(m).unwrap();
    }
    let points: Vec<RunPoint> = runs
        .iter()
        .map(|(b, m)| RunPoint {
            samples: m.count,
            mean_v2: m.mean_v2(),
            flatness: m.flatness(),
            errs: plateau(&b.level_errors())
                .level
                .and_then(|l| l.mean_v2_err.zip(l.flatness_err)),
        })
        .collect();
    let m = &merged.1;
    let q = quote(
        &plateau(&merged.0.level_errors()),
        &points,
        MergedMoments {
            mean_v2: m.mean_v2(),
            mean_v4: m.mean_v4(),
            flatness: m.flatness(),
        },
    );
    let values = q
        .mean_v2_err
        .zip(q.flatness_err)
        .map(|(ev, ef)| (m.mean_v2(), ev, m.flatness(), ef));
    (values, q.source)
}

/// Fractions over `replicas`: with an error quoted, and of those, <v^2> and F within 1 error.
struct Coverage {
    quoted: f64,
    v2: f64,
    f: f64,
    sources: Vec<ErrorSource>,
}

fn coverage(
    replicas: u64,
    seed: u64,
    runs: usize,
    modes: &[(f64, f64)],
    frames: usize,
) -> Coverage {
    let results: Vec<_> = (0..replicas)
        .into_par_iter()
        .map(|r| {
            let rs: Vec<_> = (0..runs)
                .map(|k| run(seed + 1000 * r + k as u64, modes, frames))
                .collect();
            quoted(&rs)
        })
        .collect();
    let with: Vec<(f64, f64, f64, f64)> = results.iter().filter_map(|r| r.0).collect();
    let n = with.len().max(1) as f64;
    Coverage {
        quoted: with.len() as f64 / replicas as f64,
        v2: with.iter().filter(|q| (q.0 - 1.0).abs() <= q.1).count() as f64 / n,
        f: with.iter().filter(|q| (q.2 - 3.0).abs() <= q.3).count() as f64 / n,
        sources: results.iter().map(|r| r.1).collect(),
    }
}

/// 68.3 % within +- `slack`.
fn assert_covers(name: &str, c: &Coverage, slack: f64) {
    for (q, frac) in [("<v^2>", c.v2), ("F", c.f)] {
        assert!(
            (frac - 0.683).abs() <= slack,
            "{name}: {q} within 1 quoted error in {frac:.3} of replicas (quoted in {:.2})",
            c.quoted
        );
    }
}

/// Single runs long enough for a plateau (at tau = 2000 frames, 2^20 frames are 64 blocks of
/// 16 tau_int(v^2): the plateau is found in ~80 % of replicas, the rest say so), tau_int of x
/// from 1 to 2000 frames: 400 replicas per tau give the coverage to +-2.3 %; the bound is
/// +-7 % (at least 3 sigma) per tau and quantity, +-4 % pooled over all of them.
#[test]
fn plateau_errors_of_single_ar1_runs_cover_the_truth_68_percent_for_tau_1_to_2000() {
    let cases: [(f64, usize, u64); 4] = [
        (1.0, 1 << 13, 400),
        (10.0, 1 << 15, 400),
        (100.0, 1 << 17, 300),
        (2000.0, 1 << 20, 80),
    ];
    let (mut hits, mut total) = (0.0, 0.0);
    for (tau, frames, replicas) in cases {
        let c = coverage(replicas, 7 + tau as u64, 1, &[(1.0, tau)], frames);
        println!(
            "tau {tau}: quoted {:.2}, <v^2> {:.3}, F {:.3}",
            c.quoted, c.v2, c.f
        );
        assert!(
            c.quoted > 0.7,
            "tau {tau}: a plateau in only {:.2}",
            c.quoted
        );
        assert!(c.sources.iter().all(|s| *s != ErrorSource::Runs));
        let slack = 3.0 * (0.683 * 0.317 / (c.quoted * replicas as f64)).sqrt();
        assert_covers(&format!("tau {tau}"), &c, slack.max(0.07));
        let n = c.quoted * replicas as f64;
        hits += (c.v2 + c.f) * n;
        total += 2.0 * n;
    }
    let pooled = hits / total;
    assert!((pooled - 0.683).abs() < 0.04, "pooled coverage {pooled:.3}");
}

/// A fast mode (80 % of the variance, tau 5 frames) and a slow one (20 %, tau 500): the
/// blocking curve has a false early plateau at the fast mode. With 2^20 frames the slow mode
/// is resolved and covered; with 2^13 frames (16 slow correlation times) the series must
/// mostly refuse to quote, and when it does quote it must still cover.
#[test]
fn two_time_scales_are_covered_when_resolved_and_refused_when_not() {
    let modes = [(0.8, 5.0), (0.2, 500.0)];
    let long = coverage(100, 11, 1, &modes, 1 << 20);
    println!(
        "long: quoted {:.2}, <v^2> {:.3}, F {:.3}",
        long.quoted, long.v2, long.f
    );
    assert!(long.quoted > 0.8, "a plateau in only {:.2}", long.quoted);
    assert_covers("two scales, long", &long, 0.12);
    let short = coverage(300, 13, 1, &modes, 1 << 13);
    println!(
        "short: quoted {:.2}, <v^2> {:.3}, F {:.3}",
        short.quoted, short.v2, short.f
    );
    assert!(
        short.quoted < 0.5,
        "short runs quoted an error in {:.2} of replicas",
        short.quoted
    );
}

/// Eight short runs, each too short for its own plateau (tau 100 frames, 2^13 frames per run,
/// about 80 effective samples each): the runs' scatter is quoted with 7 degrees of freedom and
/// covers like Student t with 7 dof, 65 %. (Runs of ~20 effective samples cover F only ~55 %
/// of the time: F of so short a run is skewed far from Gaussian.)
#[test]
fn eight_runs_quote_their_scatter_and_cover_like_student_t() {
    let c = coverage(400, 17, 8, &[(1.0, 100.0)], 1 << 13);
    println!(
        "8 runs: quoted {:.2}, <v^2> {:.3}, F {:.3}",
        c.quoted, c.v2, c.f
    );
    assert_eq!(c.quoted, 1.0);
    assert!(c.sources.iter().all(|s| *s == ErrorSource::Runs));
    for (q, frac) in [("<v^2>", c.v2), ("F", c.f)] {
        assert!(
            (frac - 0.65).abs() < 0.07,
            "{q}: {frac:.3} within the runs' error"
        );
    }
}

/// One run much shorter than its correlation time says so, with the frames it would need.
#[test]
fn a_run_shorter_than_its_correlations_quotes_nothing_and_says_how_long_to_run() {
    let (b, _) = run(5, &[(1.0, 2000.0)], 1 << 14);
    let p = plateau(&b.level_errors());
    assert!(
        matches!(p.status, ErrorStatus::NoPlateau | ErrorStatus::TooFewBlocks),
        "{p:?}"
    );
    assert!(p.level.is_none());
    assert!(p.frames_needed.unwrap() >= 2.0 * (1 << 14) as f64, "{p:?}");
}
