//! The accumulators of one group (velocity kind x species x cut).

use super::autocorr::{AutoCorrelation, TauEstimate};
use super::blocking::Blocking;
use super::histogram::Histogram;
use super::moments::{FrameTotals, Moments};

/// Everything streamed for one group; memory is independent of the run length.
#[derive(Debug, Clone, PartialEq)]
pub struct GroupAccumulator {
    /// Moments of all samples.
    pub moments: Moments,
    /// Samples refused because they were NaN or infinite.
    pub non_finite: u64,
    /// Blocking of the per-frame totals.
    pub blocking: Blocking,
    /// Autocorrelation of the per-frame mean of v (m/s).
    pub corr_v: AutoCorrelation,
    /// Autocorrelation of the per-frame mean of v^2 (m^2/s^2).
    pub corr_v2: AutoCorrelation,
    /// Histogram of v.
    pub histogram: Histogram,
    open_frame: FrameTotals,
}

impl GroupAccumulator {
    /// An empty group with histogram bins of `bin_width` (m/s).
    pub fn new(bin_width: f64) -> GroupAccumulator {
        GroupAccumulator {
            moments: Moments::default(),
            non_finite: 0,
            blocking: Blocking::default(),
            corr_v: AutoCorrelation::default(),
            corr_v2: AutoCorrelation::default(),
            histogram: Histogram::new(bin_width),
            open_frame: FrameTotals::default(),
        }
    }

    /// Adds one sample v (m/s) to the current frame; a non-finite sample is only counted.
    #[inline]
    pub fn add_sample(&mut self, v: f64) {
        if v.is_finite() {
            self.open_frame.add(v);
            self.histogram.add(v);
        } else {
            self.non_finite += 1;
        }
    }

    /// Ends the current frame: its totals enter the moments, the blocking and the
    /// autocorrelations (a frame without samples is a gap in the latter).
    pub fn close_frame(&mut self) {
        let t = std::mem::take(&mut self.open_frame);
        self.moments.add_frame(&t);
        self.blocking.push_frame(&t);
        let n = t.count as f64;
        self.corr_v.push((t.count > 0).then(|| t.sum_v / n));
        self.corr_v2.push((t.count > 0).then(|| t.sum_v2 / n));
    }

    /// Adds an independent run of the same group.
    pub fn merge(&mut self, other: &GroupAccumulator) {
        self.moments.merge(&other.moments);
        self.non_finite += other.non_finite;
        self.blocking.merge(&other.blocking);
        self.corr_v.merge(&other.corr_v);
        self.corr_v2.merge(&other.corr_v2);
        self.histogram.merge(&other.histogram);
    }

    /// The larger tau_int of the mean-v and mean-v^2 series; flagged if either ran past the
    /// correlation window.
    pub fn tau(&self) -> Option<TauEstimate> {
        let estimates = [self.corr_v.tau(), self.corr_v2.tau()];
        let known = estimates.iter().flatten();
        let frames = known.clone().map(|t| t.frames).reduce(f64::max)?;
        Some(TauEstimate {
            frames,
            window_exceeded: known.clone().any(|t| t.window_exceeded),
        })
    }
}
