//! The results of a run or an ensemble, with error bars chosen from the blocking analysis.

use super::blocking::LevelError;
use super::group::GroupAccumulator;
use super::groups::{Cut, Species, VelocityKind};
use super::histogram::PdfPoint;
use super::moments::Moments;
use super::recorder::Recorder;
use serde::{Deserialize, Serialize};

/// The quoted block length is the shortest with at least this many tau_int: blocks ten
/// correlation times long are independent to within a few percent of the variance
/// (the bias of the blocked variance is about tau_int / block length).
pub const BLOCK_OVER_TAU: f64 = 10.0;
/// ... and at least this many blocks, so that the error itself is known to about
/// sqrt(1 / (2 (B - 1))) ~ 18 %.
pub const MIN_BLOCKS: u64 = 16;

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
    /// Error bars at the chosen block length.
    pub errors: ErrorBars,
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
    /// A block length of at least [`BLOCK_OVER_TAU`] tau_int with [`MIN_BLOCKS`] blocks exists.
    Reliable,
    /// No sample variance, so no correlation time (no samples, or a constant series).
    NoCorrelationTime,
    /// The autocorrelation stayed positive over the whole window: tau_int is only a lower bound.
    CorrelationBeyondWindow,
    /// The run is shorter than [`MIN_BLOCKS`] x [`BLOCK_OVER_TAU`] tau_int.
    TooFewBlocks,
}

/// Error bars of <v^2> and F from the chosen blocking level; errors are given only when
/// `status` is `Reliable`.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct ErrorBars {
    /// Whether the errors are quoted.
    pub status: ErrorStatus,
    /// Integrated autocorrelation time (frames), the larger of those of the per-frame means of
    /// v and of v^2.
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

/// The per-run values and their standard error std / sqrt(K), a check on the blocking errors.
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
    /// The summary of independent runs, merged in the order given; None for no runs.
    pub fn of_runs(runs: &[Recorder]) -> Option<Summary> {
        let (first, rest) = runs.split_first()?;
        let mut ensemble = first.clone();
        rest.iter().for_each(|r| ensemble.merge(r));
        Some(ensemble.finish())
    }

    /// The group with these labels.
    pub fn group(&self, kind: VelocityKind, species: Species, cut: Cut) -> Option<&GroupSummary> {
        self.groups
            .iter()
            .find(|g| g.kind == kind && g.species == species && g.cut == cut)
    }
}

/// Summarises one group from its accumulators and its per-run moments.
pub(crate) fn summarise(
    labels: GroupLabels,
    group: &GroupAccumulator,
    per_run: &[&Moments],
    frame_interval: f64,
) -> GroupSummary {
    let m = &group.moments;
    let levels = group.blocking.level_errors();
    let sigma = m.mean_v2().sqrt();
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
        errors: choose_errors(group, &levels, frame_interval),
        levels,
        seeds: seed_scatter(per_run),
        sigma,
        pdf: group.histogram.pdf(sigma),
    }
}

/// The errors at the shortest block of at least [`BLOCK_OVER_TAU`] tau_int, if it has at
/// least [`MIN_BLOCKS`] blocks (longer blocks only have fewer).
fn choose_errors(group: &GroupAccumulator, levels: &[LevelError], dt: f64) -> ErrorBars {
    let tau = group.tau();
    let mut bars = ErrorBars {
        status: ErrorStatus::NoCorrelationTime,
        tau_int_frames: tau.map(|t| t.frames),
        tau_int_s: tau.map(|t| t.frames * dt),
        block_frames: None,
        block_s: None,
        blocks: None,
        mean_v2_err: None,
        flatness_err: None,
    };
    let Some(tau) = tau else { return bars };
    if tau.window_exceeded {
        bars.status = ErrorStatus::CorrelationBeyondWindow;
        return bars;
    }
    let chosen = levels
        .iter()
        .find(|l| l.block_frames as f64 >= BLOCK_OVER_TAU * tau.frames)
        .filter(|l| l.blocks >= MIN_BLOCKS && l.flatness_err.is_some());
    bars.status = match chosen {
        Some(level) => {
            bars.block_frames = Some(level.block_frames);
            bars.block_s = Some(level.block_frames as f64 * dt);
            bars.blocks = Some(level.blocks);
            bars.mean_v2_err = level.mean_v2_err;
            bars.flatness_err = level.flatness_err;
            ErrorStatus::Reliable
        }
        None => ErrorStatus::TooFewBlocks,
    };
    bars
}

fn seed_scatter(per_run: &[&Moments]) -> SeedScatter {
    let values: Vec<RunValues> = per_run
        .iter()
        .map(|m| RunValues {
            samples: m.count,
            mean_v2: m.mean_v2(),
            flatness: m.flatness(),
        })
        .collect();
    SeedScatter {
        mean_v2: standard_error(values.iter().map(|r| r.mean_v2)),
        flatness: standard_error(values.iter().map(|r| r.flatness)),
        per_run: values,
    }
}

/// Sample standard deviation / sqrt(K) of the finite values, None for fewer than two.
fn standard_error(values: impl Iterator<Item = f64>) -> Option<f64> {
    let xs: Vec<f64> = values.filter(|x| x.is_finite()).collect();
    let k = xs.len() as f64;
    if xs.len() < 2 {
        return None;
    }
    let mean = xs.iter().sum::<f64>() / k;
    let var = xs.iter().map(|x| (x - mean).powi(2)).sum::<f64>() / (k - 1.0);
    Some((var / k).sqrt())
}
