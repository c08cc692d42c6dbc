//! Raw moments of the pooled horizontal velocity components of one group.

use super::integrity::{add_count, CountOverflow};
use super::sum::NeumaierSum;

/// Count and compensated power sums of velocity samples v (m/s).
#[derive(Debug, Clone, Default, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Moments {
    /// Number of samples.
    pub count: u64,
    /// Sum of v (m/s).
    pub sum_v: NeumaierSum,
    /// Sum of v^2 (m^2/s^2).
    pub sum_v2: NeumaierSum,
    /// Sum of v^4 (m^4/s^4).
    pub sum_v4: NeumaierSum,
}

/// Plain sums of the samples of one group in one frame; at most a few hundred terms, so a plain
/// sum is exact enough before it enters the compensated totals.
#[derive(Debug, Clone, Copy, Default, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct FrameTotals {
    /// Number of samples in the frame.
    pub count: u64,
    /// Sum of v (m/s).
    #[serde(with = "super::exact")]
    pub sum_v: f64,
    /// Sum of v^2 (m^2/s^2).
    #[serde(with = "super::exact")]
    pub sum_v2: f64,
    /// Sum of v^4 (m^4/s^4).
    #[serde(with = "super::exact")]
    pub sum_v4: f64,
}

impl FrameTotals {
    /// Adds one sample v (m/s).
    #[inline]
    pub fn add(&mut self, v: f64) {
        let v2 = v * v;
        self.count += 1;
        self.sum_v += v;
        self.sum_v2 += v2;
        self.sum_v4 += v2 * v2;
    }
}

impl Moments {
    /// Adds the totals of one frame.
    pub fn add_frame(&mut self, totals: &FrameTotals) {
        self.count += totals.count;
        self.sum_v.add(totals.sum_v);
        self.sum_v2.add(totals.sum_v2);
        self.sum_v4.add(totals.sum_v4);
    }

    /// Adds the moments of an independent run; refuses (changing nothing) a sample count
    /// that would overflow.
    pub fn merge(&mut self, other: &Moments) -> Result<(), CountOverflow> {
        add_count(&mut self.count, other.count, "samples")?;
        self.sum_v.merge(&other.sum_v);
        self.sum_v2.merge(&other.sum_v2);
        self.sum_v4.merge(&other.sum_v4);
        Ok(())
    }

    /// Why moments read from a file cannot be sums of `count` real samples, if they cannot: a
    /// sum that is not finite, a negative sum of squares or fourth powers, or a second moment
    /// below the square of the first (<v>^2 <= <v^2>, <v^2>^2 <= <v^4>, Cauchy-Schwarz),
    /// allowing the few ulp by which compensated sums can round.
    pub fn implausible(&self) -> Option<String> {
        let sums = [&self.sum_v, &self.sum_v2, &self.sum_v4];
        if let Some(s) = sums.iter().find(|s| !s.is_finite()) {
            return Some(format!("a moment sum is not finite ({:?})", s));
        }
        let (s1, s2, s4) = (self.sum_v.value(), self.sum_v2.value(), self.sum_v4.value());
        if s2 < 0.0 || s4 < 0.0 {
            return Some(format!("negative sum of v^2 ({s2:e}) or v^4 ({s4:e})"));
        }
        if self.count == 0 && (s1, s2, s4) != (0.0, 0.0, 0.0) {
            return Some("sums of no samples that are not zero".into());
        }
        let n = self.count as f64;
        let rounding = 1.0 + 64.0 * f64::EPSILON;
        if s1 * s1 > n * s2 * rounding || s2 * s2 > n * s4 * rounding {
            return Some(format!(
                "<v>^2 above <v^2> or <v^2>^2 above <v^4> (sums {s1:e}, {s2:e}, {s4:e} of \
                 {} samples)",
                self.count
            ));
        }
        None
    }

    /// <v> (m/s); NaN without samples.
    pub fn mean_v(&self) -> f64 {
        self.sum_v.value() / self.count as f64
    }

    /// <v^2> (m^2/s^2); NaN without samples.
    pub fn mean_v2(&self) -> f64 {
        self.sum_v2.value() / self.count as f64
    }

    /// <v^4> (m^4/s^4); NaN without samples.
    pub fn mean_v4(&self) -> f64 {
        self.sum_v4.value() / self.count as f64
    }

    /// Flatness F = <v^4> / <v^2>^2 (dimensionless; 3 for a Gaussian, 9/5 for a uniform
    /// distribution); NaN without samples or when every sample is zero.
    pub fn flatness(&self) -> f64 {
        self.mean_v4() / self.mean_v2().powi(2)
    }
}

#[cfg(test)]
mod tests {
    use super::{FrameTotals, Moments};

    #[test]
    fn two_point_distribution_has_flatness_one() {
        let mut frame = FrameTotals::default();
        for v in [-2.0, 2.0, 2.0, -2.0] {
            frame.add(v);
        }
        let mut m = Moments::default();
        m.add_frame(&frame);
        assert_eq!((m.count, m.mean_v(), m.mean_v2()), (4, 0.0, 4.0));
        assert_eq!(m.flatness(), 1.0);
    }
}
