//! The accumulators of one group (velocity kind x species x cut).

use super::blocking::Blocking;
use super::histogram::Histogram;
use super::integrity::{add_count, CountOverflow};
use super::moments::{FrameTotals, Moments};

/// Everything streamed for one group; memory is independent of the run length.
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct GroupAccumulator {
    /// Moments of all samples.
    pub moments: Moments,
    /// Samples refused because they were NaN or infinite.
    pub non_finite: u64,
    /// Blocking of the per-frame totals.
    pub blocking: Blocking,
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

    /// Ends the current frame: its totals enter the moments and the blocking.
    pub fn close_frame(&mut self) {
        let t = std::mem::take(&mut self.open_frame);
        self.moments.add_frame(&t);
        self.blocking.push_frame(&t);
    }

    /// Whether an accumulator read from a file has histogram bins of `bin_width` (m/s) and no
    /// frame left open.
    pub fn is_consistent(&self, bin_width: f64) -> bool {
        self.histogram.is_consistent(bin_width) && self.open_frame == FrameTotals::default()
    }

    /// Adds an independent run of the same group. Refuses a count that would overflow
    /// (this group is then partly merged and is to be dropped).
    pub fn merge(&mut self, other: &GroupAccumulator) -> Result<(), CountOverflow> {
        self.moments.merge(&other.moments)?;
        add_count(&mut self.non_finite, other.non_finite, "non-finite samples")?;
        self.blocking.merge(&other.blocking)?;
        self.histogram.merge(&other.histogram)
    }

    /// Why an accumulator read from a file cannot be one bilayer recorded, if it cannot:
    /// implausible moments or blocking sums, or a histogram whose counts do not add up to
    /// the samples.
    pub fn implausible(&self) -> Option<String> {
        if let Some(why) = self.moments.implausible() {
            return Some(why);
        }
        if let Some(why) = self.blocking.implausible() {
            return Some(why);
        }
        match self.histogram.checked_total() {
            Some(total) if total == self.moments.count => None,
            Some(total) => Some(format!(
                "its histogram counts {total} samples, its moments {}",
                self.moments.count
            )),
            None => Some("its histogram's counts overflow u64".into()),
        }
    }
}
