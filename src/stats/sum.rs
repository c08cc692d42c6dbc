//! Compensated summation, so that 1e10 samples of very different sizes lose no precision.

/// A running sum with Neumaier's compensation (an improved Kahan sum): the rounding error of each
/// addition is collected in a second term, so the error of the total stays a few ulp of the
/// largest partial sum, independent of the number of terms. Units are those of the terms.
#[derive(Debug, Clone, Copy, Default, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct NeumaierSum {
    #[serde(with = "super::exact")]
    sum: f64,
    #[serde(with = "super::exact")]
    compensation: f64,
}

impl NeumaierSum {
    /// Adds one term.
    #[inline]
    pub fn add(&mut self, x: f64) {
        let t = self.sum + x;
        if self.sum.abs() >= x.abs() {
            self.compensation += (self.sum - t) + x;
        } else {
            self.compensation += (x - t) + self.sum;
        }
        self.sum = t;
    }

    /// Adds another compensated sum (both its parts), as when merging independent runs.
    pub fn merge(&mut self, other: &NeumaierSum) {
        self.add(other.sum);
        self.add(other.compensation);
    }

    /// Whether both parts are finite numbers.
    pub fn is_finite(&self) -> bool {
        self.sum.is_finite() && self.compensation.is_finite()
    }

    /// The compensated total.
    pub fn value(&self) -> f64 {
        self.sum + self.compensation
    }
}

#[cfg(test)]
mod tests {
    use super::NeumaierSum;

    #[test]
    fn recovers_terms_that_a_naive_sum_absorbs() {
        let mut sum = NeumaierSum::default();
        let mut naive = 0.0;
        for x in [1.0, 1e100, 1.0, -1e100] {
            sum.add(x);
            naive += x;
        }
        assert_eq!(sum.value(), 2.0, "naive sum gave {naive}");
    }

    #[test]
    fn merge_adds_both_parts() {
        let mut a = NeumaierSum::default();
        a.add(1e16);
        a.add(1.0);
        let mut b = NeumaierSum::default();
        b.add(-1e16);
        b.add(1.0);
        a.merge(&b);
        assert_eq!(a.value(), 2.0);
    }
}
