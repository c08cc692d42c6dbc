//! The block length from a plateau of the blocking curve, the correlation time read off that
//! plateau, and the error a group quotes (independent runs first, the plateau otherwise).
//!
//! # Plateau
//! The blocking error err(L) of a mean over correlated frames grows with the block length L
//! until the blocks are longer than the correlations, then stays flat within noise; the
//! uncertainty of err(L) from B blocks is about err / sqrt(2 (B - 1)). The quoted block
//! length is the shortest L with at least [`MIN_BLOCKS`] blocks such that
//! - err(2L) and err(4L) agree with err(L) within [`PLATEAU_SIGMAS`] of their own uncertainty,
//!   for <v^2> and for F, and
//! - L is at least [`BLOCK_OVER_TAU`] times the correlation time implied by err(L) itself,
//!   tau_int(L) = (err(L) / err(1))^2 / 2 (frames), with err(1) the naive error of one-frame
//!   blocks (Var(mean) = 2 tau_int Var(x) / n). A curve still rising steeply (blocks shorter
//!   than the correlations, where err(L)^2 grows like L) fails this even when its noise hides
//!   the rise from the 2L and 4L test.
//!
//! Without such an L the group quotes no blocking error: `too_few_blocks` when no level has
//! the blocks the test needs, `no_plateau` when the curve is still rising. tau_int comes from
//! the same curve, so it is not capped by any window and memory stays O(log frames).
//!
//! # Quoted error
//! With at least [`MIN_RUNS`] independent runs the error of the ensemble value is the runs'
//! scatter ([`runs_delta_errors`]: std / sqrt(K) for <v^2>, each run one block of the delta
//! method for F) with K - 1 degrees of freedom: it holds whatever the correlations
//! within a run, including a layer that settles into run-dependent structures. With fewer runs
//! the plateau error is quoted with B - 1 degrees of freedom, unless the runs' own values
//! contradict it: chi^2 = sum_k (x_k - xbar)^2 / err_k^2 over the runs (weighted mean xbar),
//! K - 1 degrees of freedom, rejected below [`CONSISTENCY_P`]. err_k is the run's own plateau
//! error; a run without one (too short, or stored before runs kept theirs) gets the merged
//! plateau error scaled by sqrt(N / N_k) with N_k its samples, which is what independent
//! blocks of equal statistics give.

use super::blocking::LevelError;
use serde::{Deserialize, Serialize};
use statrs::distribution::{ChiSquared, ContinuousCDF};

/// The quoted block length needs at least this many blocks, so that err(4L) rests on 16 and
/// the plateau test has the power to see a rise of ~20 % (a slow mode carrying a small part of
/// the variance: with 16 blocks at L, err(4L) from 4 blocks is known only to 41 %, and the
/// synthetic two-time-scale test quoted errors half the truth).
pub const MIN_BLOCKS: u64 = 64;
/// ... and at least this many tau_int(L): blocks ten correlation times long are independent
/// to within a few percent of the variance (bias about tau_int / L).
pub const BLOCK_OVER_TAU: f64 = 10.0;
/// err(2L) and err(4L) must not exceed err(L) by more than this many of their own standard
/// errors. One sigma, one-sided: a true plateau passes each level about 84 % of the time
/// (and is then accepted one level later), while a curve still rising by 1 sigma per
/// doubling is refused.
pub const PLATEAU_SIGMAS: f64 = 1.0;
/// Independent runs from which the runs' scatter is the quoted error.
pub const MIN_RUNS: usize = 4;
/// p-value of the chi^2 consistency check below which blocking errors are contradicted.
pub const CONSISTENCY_P: f64 = 0.01;
/// F's finite-sample bias (about -2 F / N_eff) is flagged above this fraction of F's error.
pub const BIAS_FLAG_FRACTION: f64 = 0.25;

/// The plateau of one blocking curve.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Plateau {
    /// Why the errors are or are not given.
    pub status: super::ErrorStatus,
    /// The accepted level.
    pub level: Option<LevelError>,
    /// tau_int (frames) from the accepted level; otherwise a lower bound from the longest
    /// level with [`MIN_BLOCKS`] blocks.
    pub tau_frames: Option<f64>,
    /// Frames the data would need for the test to have a chance ([`MIN_BLOCKS`] blocks of
    /// [`BLOCK_OVER_TAU`] tau_int, at least twice what there is when the curve is still
    /// rising); None once accepted.
    pub frames_needed: Option<f64>,
}

fn err_of_err(err: f64, blocks: u64) -> f64 {
    err / (2.0 * (blocks as f64 - 1.0)).sqrt()
}

/// err(L') does not rise above err(L) by more than [`PLATEAU_SIGMAS`] of its own
/// uncertainty (a lower err(L') is noise, never evidence of correlations missed).
fn agrees(base: f64, other: Option<f64>, blocks: u64) -> bool {
    other.is_some_and(|e| e - base <= PLATEAU_SIGMAS * err_of_err(e, blocks))
}

/// tau_int(L) (frames) from the error at L and the naive error at L = 1, for <v^2> and F,
/// the larger of the two.
fn tau_at(level: &LevelError, naive: &LevelError) -> Option<f64> {
    let ratio = |e: Option<f64>, e1: Option<f64>| {
        e.zip(e1)
            .filter(|(_, e1)| *e1 > 0.0)
            .map(|(e, e1)| 0.5 * (e / e1).powi(2))
    };
    let v2 = ratio(level.mean_v2_err, naive.mean_v2_err);
    let f = ratio(level.flatness_err, naive.flatness_err);
    v2.into_iter().chain(f).reduce(f64::max)
}

/// The plateau of `levels` (shortest blocks first, as [`super::blocking::Blocking::level_errors`]).
pub fn plateau(levels: &[LevelError]) -> Plateau {
    use super::ErrorStatus as S;
    let frames: f64 = levels.first().map_or(0.0, |l| l.blocks as f64);
    let Some(naive) = levels
        .first()
        .filter(|l| l.mean_v2_err.is_some_and(|e| e > 0.0))
    else {
        return Plateau {
            status: S::NoCorrelationTime,
            level: None,
            tau_frames: None,
            frames_needed: None,
        };
    };
    let mut tested = false;
    let mut tau_bound: Option<f64> = None;
    for (i, level) in levels.iter().enumerate() {
        if level.blocks < MIN_BLOCKS {
            break;
        }
        let tau = tau_at(level, naive);
        tau_bound = tau_bound.into_iter().chain(tau).reduce(f64::max);
        let (Some(twice), Some(four)) = (levels.get(i + 1), levels.get(i + 2)) else {
            break;
        };
        tested = true;
        let (Some(v2), Some(f)) = (level.mean_v2_err, level.flatness_err) else {
            continue;
        };
        let flat = [(twice, v2, f), (four, v2, f)].iter().all(|(l, v2, f)| {
            agrees(*v2, l.mean_v2_err, l.blocks) && agrees(*f, l.flatness_err, l.blocks)
        });
        let long_enough = tau.is_some_and(|t| level.block_frames as f64 >= BLOCK_OVER_TAU * t);
        if flat && long_enough {
            return Plateau {
                status: S::Reliable,
                level: Some(*level),
                tau_frames: tau,
                frames_needed: None,
            };
        }
    }
    let needed =
        tau_bound.map(|t| (4.0 * MIN_BLOCKS as f64 * BLOCK_OVER_TAU * t).max(2.0 * frames));
    Plateau {
        status: if tested {
            S::NoPlateau
        } else {
            S::TooFewBlocks
        },
        level: None,
        tau_frames: tau_bound,
        frames_needed: needed.or(Some((2.0 * frames).max(4.0 * MIN_BLOCKS as f64))),
    }
}

/// Which error a group quotes.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum ErrorSource {
    /// The scatter of independent runs, K - 1 degrees of freedom.
    Runs,
    /// The plateau of the blocking curve, B - 1 degrees of freedom.
    Blocking,
    /// No error can be quoted (see `reason`).
    None,
}

/// The chi^2 check of the runs' values against their own blocking errors.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Consistency {
    /// Runs in the check.
    pub runs: usize,
    /// chi^2 of <v^2> (K - 1 degrees of freedom).
    pub chi2_mean_v2: f64,
    /// chi^2 of F.
    pub chi2_flatness: f64,
    /// P(chi^2 >= observed) for <v^2>.
    pub p_mean_v2: f64,
    /// P(chi^2 >= observed) for F.
    pub p_flatness: f64,
}

impl Consistency {
    /// Both p-values at least [`CONSISTENCY_P`].
    pub fn consistent(&self) -> bool {
        self.p_mean_v2 >= CONSISTENCY_P && self.p_flatness >= CONSISTENCY_P
    }
}

/// The error a group quotes, where it comes from, and what limits it.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Quoted {
    /// Where the errors come from.
    pub source: ErrorSource,
    /// Why this source (or why none), in words.
    pub reason: String,
    /// Standard error of <v^2> (m^2/s^2).
    pub mean_v2_err: Option<f64>,
    /// Standard error of F.
    pub flatness_err: Option<f64>,
    /// Degrees of freedom of both errors (K - 1 or B - 1).
    pub dof: Option<f64>,
    /// The runs' chi^2 check, where at least two runs have their own plateau errors.
    pub consistency: Option<Consistency>,
    /// Effective number of independent samples, (<v^4> - <v^2>^2) / err(<v^2>)^2.
    pub n_eff: Option<f64>,
    /// F's finite-sample bias estimate -2 F / N_eff.
    pub flatness_bias: Option<f64>,
    /// True when |bias| exceeds [`BIAS_FLAG_FRACTION`] of F's error.
    pub bias_flagged: bool,
    /// Recorded frames (per run, as the runs were) the group would need for a plateau, if it
    /// has none.
    pub frames_needed: Option<f64>,
}

impl Default for Quoted {
    /// What a `summary.json` written before the quote existed reads as.
    fn default() -> Quoted {
        Quoted {
            source: ErrorSource::None,
            reason: "not recorded (older summary)".to_string(),
            mean_v2_err: None,
            flatness_err: None,
            dof: None,
            consistency: None,
            n_eff: None,
            flatness_bias: None,
            bias_flagged: false,
            frames_needed: None,
        }
    }
}

/// What the quoted error needs to know about one run.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RunPoint {
    /// Samples of the run.
    pub samples: u64,
    /// <v^2> (m^2/s^2), NaN without samples.
    pub mean_v2: f64,
    /// F.
    pub flatness: f64,
    /// The run's own plateau errors of <v^2> and F.
    pub errs: Option<(f64, f64)>,
}

/// Moments of the merged group the quote needs.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct MergedMoments {
    /// <v^2> (m^2/s^2).
    pub mean_v2: f64,
    /// <v^4> (m^4/s^4).
    pub mean_v4: f64,
    /// F.
    pub flatness: f64,
}

/// Errors of the merged <v^2> and F from the scatter of K runs, each run one block of the
/// delta method (as in [`super::blocking`]): Var(R) = R^2 K/(K-1) sum_k u_k^2 with
/// u_k = s2_k/S2 - n_k/N for <v^2> and u_k = s4_k/S4 + n_k/N - 2 s2_k/S2 for F, where n_k,
/// s2_k = n_k <v^2>_k and s4_k = n_k F_k <v^2>_k^2 are run k's totals. For runs of equal
/// length the <v^2> error is std / sqrt(K) of the runs' values; for F it linearises about the
/// merged value, which a plain std of the runs' F (skewed for short runs) does not.
/// None for fewer than two runs with samples.
pub fn runs_delta_errors(runs: &[RunPoint]) -> Option<(f64, f64)> {
    let totals: Vec<(f64, f64, f64)> = runs
        .iter()
        .filter(|r| r.samples > 0 && r.mean_v2.is_finite() && r.flatness.is_finite())
        .map(|r| {
            let n = r.samples as f64;
            (n, n * r.mean_v2, n * r.flatness * r.mean_v2 * r.mean_v2)
        })
        .collect();
    let k = totals.len() as f64;
    if totals.len() < 2 {
        return None;
    }
    let (n, s2, s4) = totals
        .iter()
        .fold((0.0, 0.0, 0.0), |a, t| (a.0 + t.0, a.1 + t.1, a.2 + t.2));
    let (v2, f) = (s2 / n, s4 * n / (s2 * s2));
    let sum_sq =
        |u: &dyn Fn(&(f64, f64, f64)) -> f64| totals.iter().map(|t| u(t).powi(2)).sum::<f64>();
    let u_v2 = sum_sq(&|t| t.1 / s2 - t.0 / n);
    let u_f = sum_sq(&|t| t.2 / s4 + t.0 / n - 2.0 * t.1 / s2);
    let bessel = k / (k - 1.0);
    Some((
        (v2 * v2 * bessel * u_v2).sqrt(),
        (f * f * bessel * u_f).sqrt(),
    ))
}

fn chi2(values: &[(f64, f64)]) -> f64 {
    let w: f64 = values.iter().map(|(_, e)| e.powi(-2)).sum();
    let mean = values.iter().map(|(x, e)| x / (e * e)).sum::<f64>() / w;
    values.iter().map(|(x, e)| ((x - mean) / e).powi(2)).sum()
}

fn consistency(runs: &[RunPoint], merged: Option<(f64, f64)>) -> Option<Consistency> {
    let total: f64 = runs.iter().map(|r| r.samples as f64).sum();
    let scaled = |r: &RunPoint| {
        merged.filter(|_| r.samples > 0).map(|(v2, f)| {
            let k = (total / r.samples as f64).sqrt();
            (v2 * k, f * k)
        })
    };
    let with_errs: Vec<(RunPoint, (f64, f64))> = runs
        .iter()
        .filter(|r| r.mean_v2.is_finite() && r.flatness.is_finite())
        .filter_map(|r| {
            r.errs
                .or_else(|| scaled(r))
                .filter(|(a, b)| *a > 0.0 && *b > 0.0)
                .map(|e| (*r, e))
        })
        .collect();
    if with_errs.len() < 2 {
        return None;
    }
    let v2: Vec<(f64, f64)> = with_errs.iter().map(|(r, e)| (r.mean_v2, e.0)).collect();
    let f: Vec<(f64, f64)> = with_errs.iter().map(|(r, e)| (r.flatness, e.1)).collect();
    let dist = ChiSquared::new((with_errs.len() - 1) as f64).ok()?;
    let (c_v2, c_f) = (chi2(&v2), chi2(&f));
    Some(Consistency {
        runs: with_errs.len(),
        chi2_mean_v2: c_v2,
        chi2_flatness: c_f,
        p_mean_v2: dist.sf(c_v2),
        p_flatness: dist.sf(c_f),
    })
}

/// The quoted error of a merged group from its plateau and its runs.
pub fn quote(plateau: &Plateau, runs: &[RunPoint], m: MergedMoments) -> Quoted {
    let with_samples = runs.iter().filter(|r| r.mean_v2.is_finite()).count();
    let merged = plateau
        .level
        .and_then(|l| l.mean_v2_err.zip(l.flatness_err));
    let check = consistency(runs, merged);
    let mut q = Quoted {
        consistency: check,
        ..Quoted::default()
    };
    let (scatter_v2, scatter_f) = runs_delta_errors(runs).unzip();
    let blocking = plateau.level.and_then(|l| {
        l.mean_v2_err
            .zip(l.flatness_err)
            .map(|e| (e, l.blocks, l.block_frames))
    });
    if let (true, Some(v2), Some(f)) = (with_samples >= MIN_RUNS, scatter_v2, scatter_f) {
        q.source = ErrorSource::Runs;
        q.reason = format!(
            "{with_samples} independent runs: error of the mean from their scatter ({} dof)",
            with_samples - 1
        );
        q.mean_v2_err = Some(v2);
        q.flatness_err = Some(f);
        q.dof = Some((with_samples - 1) as f64);
    } else if let Some(((v2, f), blocks, frames)) = blocking {
        if check.is_some_and(|c| !c.consistent()) {
            q.reason = format!(
                "the {} runs scatter more than their blocking errors allow (chi^2 p < {CONSISTENCY_P}); \
                 run at least {MIN_RUNS} runs",
                runs.len()
            );
        } else {
            q.source = ErrorSource::Blocking;
            q.reason = format!(
                "{} run(s): plateau of the blocking curve at {frames} frames ({blocks} blocks, {} dof)",
                runs.len(),
                blocks - 1
            );
            q.mean_v2_err = Some(v2);
            q.flatness_err = Some(f);
            q.dof = Some(blocks as f64 - 1.0);
        }
    } else {
        let status = serde_json::to_value(plateau.status)
            .ok()
            .and_then(|v| v.as_str().map(str::to_string))
            .unwrap_or_default();
        q.frames_needed = plateau.frames_needed;
        q.reason = format!(
            "{with_samples} of {} run(s) with samples, blocking {status}: needs {MIN_RUNS} runs \
             with samples, or longer runs{}",
            runs.len(),
            plateau
                .frames_needed
                .map_or(String::new(), |n| format!(" (about {n:.0} frames)"))
        );
    }
    if let Some(err) = q.mean_v2_err.filter(|e| *e > 0.0) {
        let var_v2 = m.mean_v4 - m.mean_v2 * m.mean_v2;
        let n_eff = var_v2 / (err * err);
        let bias = -2.0 * m.flatness / n_eff;
        q.n_eff = Some(n_eff);
        q.flatness_bias = Some(bias);
        q.bias_flagged = q
            .flatness_err
            .is_some_and(|e| bias.abs() > BIAS_FLAG_FRACTION * e);
    }
    q
}

#[cfg(test)]
mod tests {
    use super::*;

    fn level(k: u32, blocks: u64, err: f64) -> LevelError {
        LevelError {
            block_frames: 1 << k,
            blocks,
            mean_v2_err: Some(err),
            flatness_err: Some(3.0 * err),
        }
    }

    #[test]
    fn a_flat_curve_is_accepted_at_its_first_long_enough_level() {
        // err(1) = 0.1, then flat at 0.5 from L = 64: tau = 12.5, 10 tau = 125 -> L = 128.
        let levels: Vec<LevelError> = (0..12)
            .map(|k| {
                let blocks = 1 << (14 - k);
                level(
                    k,
                    blocks,
                    if k < 6 {
                        0.1 * 1.3f64.powi(k as i32)
                    } else {
                        0.5
                    },
                )
            })
            .collect();
        let p = plateau(&levels);
        assert_eq!(p.status, super::super::ErrorStatus::Reliable);
        assert_eq!(p.level.unwrap().block_frames, 128);
        assert!((p.tau_frames.unwrap() - 12.5).abs() < 1e-9);
    }

    #[test]
    fn a_rising_curve_has_no_plateau() {
        let levels: Vec<LevelError> = (0..12)
            .map(|k| level(k, 1 << (14 - k), 0.1 * 1.4f64.powi(k as i32)))
            .collect();
        let p = plateau(&levels);
        assert_eq!(p.status, super::super::ErrorStatus::NoPlateau);
        assert!(p.level.is_none() && p.frames_needed.unwrap() > 16384.0);
    }

    #[test]
    fn chi2_flags_runs_that_scatter_beyond_their_errors() {
        let runs: Vec<RunPoint> = [1.0, 1.5, 0.5, 1.2]
            .iter()
            .map(|&x| RunPoint {
                samples: 100,
                mean_v2: x,
                flatness: 3.0,
                errs: Some((0.01, 0.1)),
            })
            .collect();
        let c = consistency(&runs, None).unwrap();
        assert!(
            !c.consistent() && c.p_mean_v2 < 1e-6 && c.p_flatness == 1.0,
            "{c:?}"
        );
    }
}
