//! Velocity histogram in fixed-width bins (growing as needed) and its rebinning to a normalised
//! pdf of v/sigma.

use super::integrity::{add_count, CountOverflow};
use serde::{Deserialize, Serialize};
use std::collections::BTreeMap;

/// Output pdf bins: width in units of sigma, and the half-range covered (in sigma).
pub const PDF_BIN_SIGMA: f64 = 0.2;
/// Half-range of the output pdf (in units of sigma).
pub const PDF_RANGE_SIGMA: f64 = 8.0;

/// Most dense bins kept (512 kB of counts, +-3.3 m/s at 0.1 mm/s bins); bins that would
/// stretch the dense range further are kept sparsely.
const DENSE_LIMIT: usize = 1 << 16;

/// Most bins of a histogram read from a file: the dense range and as many far outliers. The
/// finest bins ([`crate::scene::MIN_PDF_BIN_WIDTH`]) span +-0.33 m/s densely, every speed of a
/// vibrated layer, so as many bins again beyond that range are not a histogram of one.
pub const MAX_BINS: usize = 2 * DENSE_LIMIT;

/// Counts of v in bins [i w, (i + 1) w) of width w (m/s), growing as needed: a dense range of
/// bins (fast for the bulk of the distribution) and a sparse, ordered map for far outliers, so
/// any velocity can be recorded and iteration order is deterministic.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Histogram {
    #[serde(with = "super::exact")]
    bin_width: f64,
    first_bin: i64,
    dense: Vec<u64>,
    outliers: BTreeMap<i64, u64>,
}

/// One point of a pdf P(v/sigma) with the standard Gaussian at the same abscissa.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct PdfPoint {
    /// Bin centre v/sigma (dimensionless).
    pub v_over_sigma: f64,
    /// Probability density per unit v/sigma.
    pub pdf: f64,
    /// exp(-x^2/2) / sqrt(2 pi) at the bin centre.
    pub gaussian: f64,
}

impl Histogram {
    /// An empty histogram with bins of `bin_width` (m/s).
    pub fn new(bin_width: f64) -> Histogram {
        Histogram {
            bin_width,
            first_bin: 0,
            dense: Vec::new(),
            outliers: BTreeMap::new(),
        }
    }

    /// Whether a histogram read from a file is one of bins of `bin_width` (m/s, bit-equal)
    /// that [`Histogram::add`] could have built: a dense range within its limit whose end
    /// does not overflow, and at most as many far outliers (see [`MAX_BINS`]).
    pub fn is_consistent(&self, bin_width: f64) -> bool {
        self.bin_width.to_bits() == bin_width.to_bits()
            && self.dense.len() <= DENSE_LIMIT
            && self.outliers.len() <= MAX_BINS - DENSE_LIMIT
            && self
                .first_bin
                .checked_add(self.dense.len() as i64)
                .is_some()
    }

    /// Counts one finite sample v (m/s).
    #[inline]
    pub fn add(&mut self, v: f64) {
        // One more sample than the group's count, which a run of at most 1e11 steps keeps
        // far from u64::MAX.
        let _ = self.add_count((v / self.bin_width).floor() as i64, 1);
    }

    fn add_count(&mut self, bin: i64, n: u64) -> Result<(), CountOverflow> {
        let count = match self.dense_slot(bin) {
            Some(slot) => &mut self.dense[slot],
            None => self.outliers.entry(bin).or_insert(0),
        };
        add_count(count, n, "histogram bin")
    }

    /// The index of `bin` in the dense range, extending the range if it stays under the limit.
    fn dense_slot(&mut self, bin: i64) -> Option<usize> {
        if self.dense.is_empty() {
            self.first_bin = bin;
            self.dense.push(0);
        }
        let len = self.dense.len() as i128;
        let offset = bin as i128 - self.first_bin as i128;
        let needed = if offset < 0 {
            len - offset
        } else {
            len.max(offset + 1)
        };
        if needed > DENSE_LIMIT as i128 {
            return None;
        }
        if offset < 0 {
            let grow = (-offset) as usize;
            self.dense.splice(0..0, std::iter::repeat_n(0, grow));
            self.first_bin = bin;
            return Some(0);
        }
        if offset >= len {
            self.dense.resize(offset as usize + 1, 0);
        }
        Some(offset as usize)
    }

    /// Non-empty bins as (bin index, count): the dense range in order, then the outliers.
    fn bins(&self) -> impl Iterator<Item = (i64, u64)> + '_ {
        let dense = (self.first_bin..).zip(self.dense.iter().copied());
        dense
            .chain(self.outliers.iter().map(|(&b, &n)| (b, n)))
            .filter(|&(_, n)| n > 0)
    }

    /// Adds the counts of another histogram with the same bin width; refuses a bin count
    /// that would overflow (this histogram is then partly merged and is to be dropped).
    pub fn merge(&mut self, other: &Histogram) -> Result<(), CountOverflow> {
        assert_eq!(
            self.bin_width, other.bin_width,
            "histograms of different bins"
        );
        other.bins().try_for_each(|(bin, n)| self.add_count(bin, n))
    }

    /// Total number of samples (at most the group's sample count, which merges keep below
    /// u64::MAX; a sum that would overflow saturates).
    pub fn total(&self) -> u64 {
        self.bins()
            .fold(0u64, |total, (_, n)| total.saturating_add(n))
    }

    /// Total number of samples, None if it overflows u64 (a histogram read from a file).
    pub fn checked_total(&self) -> Option<u64> {
        self.bins()
            .try_fold(0u64, |total, (_, n)| total.checked_add(n))
    }

    /// The pdf of v/sigma in bins of [`PDF_BIN_SIGMA`] over +-[`PDF_RANGE_SIGMA`], normalised by
    /// all samples (those beyond the range included). Each fine bin's count is shared among the
    /// output bins in proportion to overlap (uniform within a fine bin). Empty when there are no
    /// samples or sigma (m/s) is not positive.
    pub fn pdf(&self, sigma: f64) -> Vec<PdfPoint> {
        let total = self.total();
        if total == 0 || sigma.is_nan() || sigma <= 0.0 {
            return Vec::new();
        }
        let n_out = (2.0 * PDF_RANGE_SIGMA / PDF_BIN_SIGMA).round() as usize;
        let mut mass = vec![0.0; n_out];
        for (bin, count) in self.bins() {
            let lo = bin as f64 * self.bin_width / sigma;
            let hi = (bin as f64 + 1.0) * self.bin_width / sigma;
            share(lo, hi, count as f64, &mut mass);
        }
        let norm = 1.0 / (total as f64 * PDF_BIN_SIGMA);
        mass.iter()
            .enumerate()
            .map(|(j, m)| {
                let x = -PDF_RANGE_SIGMA + (j as f64 + 0.5) * PDF_BIN_SIGMA;
                PdfPoint {
                    v_over_sigma: x,
                    pdf: m * norm,
                    gaussian: (-0.5 * x * x).exp() / (2.0 * std::f64::consts::PI).sqrt(),
                }
            })
            .collect()
    }
}

/// Spreads `count` uniformly over [lo, hi) (units of sigma) into the output bins.
fn share(lo: f64, hi: f64, count: f64, mass: &mut [f64]) {
    let first = ((lo + PDF_RANGE_SIGMA) / PDF_BIN_SIGMA).floor().max(0.0) as usize;
    let last = ((hi + PDF_RANGE_SIGMA) / PDF_BIN_SIGMA).ceil().max(0.0) as usize;
    for (j, m) in mass.iter_mut().enumerate().take(last).skip(first) {
        let a = -PDF_RANGE_SIGMA + j as f64 * PDF_BIN_SIGMA;
        let overlap = (hi.min(a + PDF_BIN_SIGMA) - lo.max(a)).max(0.0);
        *m += count * overlap / (hi - lo);
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn bins_are_half_open_and_grow_both_ways() {
        let mut h = Histogram::new(0.5);
        for v in [0.0, 0.49, 0.5, -0.01, -7.0] {
            h.add(v);
        }
        let bins: Vec<_> = h.bins().collect();
        assert_eq!(bins, vec![(-14, 1), (-1, 1), (0, 2), (1, 1)]);
    }

    #[test]
    fn far_outliers_are_kept_sparsely_and_in_order() {
        let mut h = Histogram::new(1.0);
        for v in [0.5, 1e300, -1e300, 2.5] {
            h.add(v);
        }
        assert!(h.dense.len() <= 3, "dense range of {} bins", h.dense.len());
        let bins: Vec<_> = h.bins().collect();
        assert_eq!(bins, vec![(0, 1), (2, 1), (i64::MIN, 1), (i64::MAX, 1)]);
        let mass: f64 = h.pdf(1.0).iter().map(|p| p.pdf * PDF_BIN_SIGMA).sum();
        assert!((mass - 0.5).abs() < 1e-12, "mass within +-8 sigma {mass}");
    }

    #[test]
    fn a_fine_bin_straddling_two_output_bins_is_shared_by_overlap() {
        let mut h = Histogram::new(0.3);
        h.add(0.1); // bin [0, 0.3) m/s = [0, 0.3) sigma for sigma = 1 m/s
        let pdf = h.pdf(1.0);
        let filled: Vec<_> = pdf
            .iter()
            .filter(|p| p.pdf > 0.0)
            .map(|p| (p.v_over_sigma, p.pdf * PDF_BIN_SIGMA))
            .collect();
        assert_eq!(filled.len(), 2, "{filled:?}");
        assert!((filled[0].0 - 0.1).abs() < 1e-12 && (filled[0].1 - 2.0 / 3.0).abs() < 1e-12);
        assert!((filled[1].0 - 0.3).abs() < 1e-12 && (filled[1].1 - 1.0 / 3.0).abs() < 1e-12);
    }
}
