//! The results of a run or an ensemble, with error bars chosen from the blocking analysis.

use super::blocking::LevelError;
use super::group::GroupAccumulator;
use super::groups::{Cut, Species, VelocityKind};
use super::histogram::PdfPoint;
use super::moments::Moments;
use super::plateau::runs_delta_errors;
use super::plateau::{plateau, quote, MergedMoments, Quoted, RunPoint};
#[allow(unused_imports)] // named in doc links
use super::plateau::{BLOCK_OVER_TAU, MIN_BLOCKS};
use serde::{Deserialize, Serialize};

/// Statistics of every group of a run or of an ensemble of independent runs.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Summary {
    /// Interval between camera frames (s); NaN (null) before the first frame.
    #[serde(deserialize_with = "null_as_nan")]
    pub frame_interval: f64,
    /// Frames received, summed over runs.
    pub frames: u64,
    /// Number of independent runs merged.
    pub runs: usize,
    /// One entry per velocity kind x species x cut.
    pub groups: Vec<GroupSummary>,
}

/// Statistics of one group. Moments are NaN (null in JSON) without samples.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct GroupSummary {
    /// How the velocities were obtained.
    pub kind: VelocityKind,
    /// Which particles.
    pub species: Species,
    /// Which region.
    pub cut: Cut,
    /// Number of samples (vx and vy pooled: two per particle per frame).
    pub samples: u64,
    /// Samples refused because they were NaN or infinite.
    pub non_finite: u64,
    /// <v> (m/s), about 0 for a symmetric drive.
    #[serde(deserialize_with = "null_as_nan")]
    pub mean_v: f64,
    /// <v^2> (m^2/s^2).
    #[serde(deserialize_with = "null_as_nan")]
    pub mean_v2: f64,
    /// <v^4> (m^4/s^4).
    #[serde(deserialize_with = "null_as_nan")]
    pub mean_v4: f64,
    /// Flatness F = <v^4> / <v^2>^2 (3 for a Gaussian).
    #[serde(deserialize_with = "null_as_nan")]
    pub flatness: f64,
    /// Why F is undefined (no samples; no motion, as in a frozen layer: <v^2> = 0 makes F
    /// 0/0), None when it is a number. In JSON only when set.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub flatness_undefined: Option<String>,
    /// Blocking error bars at the plateau of the blocking curve.
    pub errors: ErrorBars,
    /// The error the group quotes (runs' scatter or plateau) and why; every comparison uses it.
    #[serde(default)]
    pub quoted: Quoted,
    /// Blocking errors at every block length (Flyvbjerg-Petersen plateau plot).
    pub levels: Vec<LevelError>,
    /// Scatter of independent runs.
    pub seeds: SeedScatter,
    /// sigma = sqrt(<v^2>) (m/s), the unit of the pdf's abscissa.
    #[serde(deserialize_with = "null_as_nan")]
    pub sigma: f64,
    /// Normalised pdf P(v/sigma) with the Gaussian for comparison.
    pub pdf: Vec<PdfPoint>,
}

/// Whether the quoted errors can be trusted.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum ErrorStatus {
    /// The blocking curve has a plateau (see [`super::plateau`]): a block length of at least
    /// [`BLOCK_OVER_TAU`] tau_int with [`MIN_BLOCKS`] blocks whose error the errors at twice and
    /// four times that length confirm.
    Reliable,
    /// No sample variance, so no correlation time (no samples, or a constant series).
    NoCorrelationTime,
    /// Written by earlier versions, whose 256-frame autocorrelation window capped tau_int;
    /// never produced now (read from stored summaries only).
    CorrelationBeyondWindow,
    /// No level has the [`MIN_BLOCKS`] blocks and the two longer levels the plateau test needs.
    TooFewBlocks,
    /// The blocking curve is still rising at every testable block length: the error is larger
    /// than any level shows, so none is quoted.
    NoPlateau,
}

/// Error bars of <v^2> and F from the plateau of the blocking curve; errors are given only
/// when `status` is `Reliable`.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct ErrorBars {
    /// Whether the errors are quoted.
    pub status: ErrorStatus,
    /// Integrated autocorrelation time (frames) of the per-frame totals, from the blocking
    /// curve: (err(L) / err(1))^2 / 2 at the plateau (the larger of <v^2>'s and F's); without a
    /// plateau, a lower bound from the longest level with [`MIN_BLOCKS`] blocks.
    pub tau_int_frames: Option<f64>,
    /// The same in seconds.
    pub tau_int_s: Option<f64>,
    /// Chosen block length (frames).
    pub block_frames: Option<u64>,
    /// Chosen block length (s).
    pub block_s: Option<f64>,
    /// Number of blocks at the chosen length.
    pub blocks: Option<u64>,
    /// Standard error of <v^2> (m^2/s^2).
    pub mean_v2_err: Option<f64>,
    /// Standard error of F.
    pub flatness_err: Option<f64>,
}

/// The per-run values and the errors of the merged values from their scatter
/// ([`super::plateau::runs_delta_errors`]: std / sqrt(K) for <v^2> with equal runs).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct SeedScatter {
    /// Standard error of <v^2> from the scatter of runs (m^2/s^2); needs two runs with samples.
    pub mean_v2: Option<f64>,
    /// Standard error of F from the scatter of runs.
    pub flatness: Option<f64>,
    /// Each run's values, in run order.
    pub per_run: Vec<RunValues>,
}

/// One run's values of a group.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct RunValues {
    /// Samples in the run.
    pub samples: u64,
    /// <v^2> (m^2/s^2).
    #[serde(deserialize_with = "null_as_nan")]
    pub mean_v2: f64,
    /// Flatness.
    #[serde(deserialize_with = "null_as_nan")]
    pub flatness: f64,
    /// The run's own plateau error of <v^2> (m^2/s^2), if its blocking curve has one.
    #[serde(default)]
    pub mean_v2_err: Option<f64>,
    /// The run's own plateau error of F.
    #[serde(default)]
    pub flatness_err: Option<f64>,
}

impl RunValues {
    fn point(&self) -> RunPoint {
        RunPoint {
            samples: self.samples,
            mean_v2: self.mean_v2,
            flatness: self.flatness,
            errs: self.mean_v2_err.zip(self.flatness_err),
        }
    }
}

/// One run's moments of a group and its own plateau errors of <v^2> and F.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub(crate) struct RunRecord {
    pub moments: Moments,
    #[serde(with = "super::exact::pair")]
    pub errs: Option<(f64, f64)>,
}

impl RunRecord {
    /// Why a run record read from a file is not plausible, if it is not: implausible moments
    /// ([`Moments::implausible`]) or own errors that are not positive finite numbers.
    pub fn implausible(&self) -> Option<String> {
        if let Some(why) = self.moments.implausible() {
            return Some(why);
        }
        let bad = |e: f64| !(e.is_finite() && e >= 0.0);
        match self.errs {
            Some((a, b)) if bad(a) || bad(b) => Some(format!("own errors {a:e} and {b:e}")),
            _ => None,
        }
    }

    /// The record of a group of a single run.
    pub fn of(group: &GroupAccumulator) -> RunRecord {
        let p = plateau(&group.blocking.level_errors());
        RunRecord {
            moments: group.moments.clone(),
            errs: p.level.and_then(|l| l.mean_v2_err.zip(l.flatness_err)),
        }
    }
}

/// The labels of a group.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct GroupLabels {
    /// Velocity kind.
    pub kind: VelocityKind,
    /// Species.
    pub species: Species,
    /// Cut.
    pub cut: Cut,
}

/// Reads a float written by serde_json, which writes NaN as `null`, back as NaN.
fn null_as_nan<'de, D: serde::Deserializer<'de>>(d: D) -> Result<f64, D::Error> {
    Ok(Option::<f64>::deserialize(d)?.unwrap_or(f64::NAN))
}

impl Summary {
    /// The group with these labels.
    pub fn group(&self, kind: VelocityKind, species: Species, cut: Cut) -> Option<&GroupSummary> {
        self.groups
            .iter()
            .find(|g| g.kind == kind && g.species == species && g.cut == cut)
    }
}

/// Summarises one group from its accumulators and its per-run records.
pub(crate) fn summarise(
    labels: GroupLabels,
    group: &GroupAccumulator,
    per_run: &[&RunRecord],
    frame_interval: f64,
) -> GroupSummary {
    let m = &group.moments;
    let levels = group.blocking.level_errors();
    let sigma = m.mean_v2().sqrt();
    let seeds = seed_scatter(per_run);
    let (errors, quoted) = errors_and_quote(
        &levels,
        &seeds.per_run,
        MergedMoments {
            mean_v2: m.mean_v2(),
            mean_v4: m.mean_v4(),
            flatness: m.flatness(),
        },
        frame_interval,
    );
    GroupSummary {
        kind: labels.kind,
        species: labels.species,
        cut: labels.cut,
        samples: m.count,
        non_finite: group.non_finite,
        mean_v: m.mean_v(),
        mean_v2: m.mean_v2(),
        mean_v4: m.mean_v4(),
        flatness: m.flatness(),
        flatness_undefined: why_flatness_undefined(m.count, m.mean_v2(), m.flatness()),
        errors,
        quoted,
        levels,
        seeds,
        sigma,
        pdf: group.histogram.pdf(sigma),
    }
}

/// Why a group's flatness `flatness` is not a number, from its `samples` and <v^2>
/// `mean_v2` (m^2/s^2); None when it is one.
fn why_flatness_undefined(samples: u64, mean_v2: f64, flatness: f64) -> Option<String> {
    if flatness.is_finite() {
        None
    } else if samples == 0 {
        Some("no samples in this group".into())
    } else if mean_v2 == 0.0 {
        Some(
            "no motion: every velocity of the group is 0 (<v^2> = 0, so F = <v^4>/<v^2>^2 is \
             0/0); a frozen lower layer has no motion of its own"
                .into(),
        )
    } else {
        Some(format!(
            "<v^2> = {mean_v2:e} m^2/s^2 is not a positive finite number"
        ))
    }
}

/// The plateau errors and the quoted error of a group from its blocking curve `levels`, its
/// runs and its merged moments; `dt` is the frame interval (s). Live summaries and stored
/// `summary.json` files (which hold all of these) go through this one function.
pub fn errors_and_quote(
    levels: &[LevelError],
    runs: &[RunValues],
    moments: MergedMoments,
    dt: f64,
) -> (ErrorBars, Quoted) {
    let p = plateau(levels);
    let level = p.level;
    let bars = ErrorBars {
        status: p.status,
        tau_int_frames: p.tau_frames,
        tau_int_s: p.tau_frames.map(|t| t * dt),
        block_frames: level.map(|l| l.block_frames),
        block_s: level.map(|l| l.block_frames as f64 * dt),
        blocks: level.map(|l| l.blocks),
        mean_v2_err: level.and_then(|l| l.mean_v2_err),
        flatness_err: level.and_then(|l| l.flatness_err),
    };
    let points: Vec<RunPoint> = runs.iter().map(RunValues::point).collect();
    let mut quoted = quote(&p, &points, moments);
    // Frames needed per run: the merged curve's need shared over the runs.
    quoted.frames_needed = quoted.frames_needed.map(|f| f / runs.len().max(1) as f64);
    (bars, quoted)
}

fn seed_scatter(per_run: &[&RunRecord]) -> SeedScatter {
    let values: Vec<RunValues> = per_run
        .iter()
        .map(|r| RunValues {
            samples: r.moments.count,
            mean_v2: r.moments.mean_v2(),
            flatness: r.moments.flatness(),
            mean_v2_err: r.errs.map(|e| e.0),
            flatness_err: r.errs.map(|e| e.1),
        })
        .collect();
    let points: Vec<RunPoint> = values.iter().map(RunValues::point).collect();
    let errors = runs_delta_errors(&points);
    SeedScatter {
        mean_v2: errors.map(|e| e.0),
        flatness: errors.map(|e| e.1),
        per_run: values,
    }
}
