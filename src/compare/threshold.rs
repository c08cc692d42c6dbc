//! The z-score above which a difference counts as a disagreement.
//!
//! One comparison tests every species x cut x quantity (<v^2>, F) at once. The radial cuts are
//! nested discs (r/R = 0.409 inside 0.5 inside ... inside the full cell), so their differences
//! are strongly correlated: a cut shares most of its samples with the next larger one. We count
//! the nested cuts of one species and quantity as two effective independent tests (the central
//! disc and the full cell overlap by only about a quarter of the tracer's samples), and each
//! species x quantity separately (<v^2> and F of one group are correlated too, so this
//! over-counts slightly, i.e. errs towards a stricter threshold). The per-test threshold is then
//! Sidak's correction for a family-wise false-alarm probability [`FAMILY_FALSE_ALARM`] over
//! those effective tests, two-sided, for Gaussian errors.
//!
//! The error bars are themselves estimates from at least 16 blocks (relative uncertainty about
//! 1 / sqrt(2 (16 - 1)) = 18 %), so the realised false-alarm rate is some times higher than the
//! nominal 1 %: with a Student t of 15 degrees of freedom instead of a Gaussian, z = 3.2 has a
//! two-sided tail of about 0.6 % per test, about 4 % for the eight effective tests of a
//! circular cell. That is the price of not widening the threshold beyond what the numbers say.

/// Family-wise probability that statistically equal codes are declared different.
pub const FAMILY_FALSE_ALARM: f64 = 0.01;

/// Effective independent tests for `species x quantities` groups with `cuts` nested radial
/// cuts besides the full cell (0 in a periodic box).
pub fn effective_tests(species: usize, quantities: usize, cuts: usize) -> usize {
    species * quantities * if cuts == 0 { 1 } else { 2 }
}

/// Sidak threshold |z| for `tests` independent two-sided tests at family-wise false-alarm
/// probability `alpha`.
pub fn sidak_z(alpha: f64, tests: usize) -> f64 {
    let per_test = 1.0 - (1.0 - alpha).powf(1.0 / tests.max(1) as f64);
    inverse_two_sided_tail(per_test)
}

/// The z with P(|Z| > z) = p for a standard normal Z, by bisection on [`two_sided_tail`].
pub fn inverse_two_sided_tail(p: f64) -> f64 {
    let (mut lo, mut hi) = (0.0_f64, 40.0_f64);
    for _ in 0..200 {
        let mid = 0.5 * (lo + hi);
        if two_sided_tail(mid) > p {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    0.5 * (lo + hi)
}

/// P(|Z| > z) = erfc(z / sqrt 2) for a standard normal Z.
pub fn two_sided_tail(z: f64) -> f64 {
    erfc(z.abs() / std::f64::consts::SQRT_2)
}

/// Complementary error function, Chebyshev fit of Numerical Recipes (`erfcc`), relative
/// error below 1.2e-7 everywhere.
fn erfc(x: f64) -> f64 {
    let z = x.abs();
    let t = 1.0 / (1.0 + 0.5 * z);
    let poly = -z * z - 1.265_512_23
        + t * (1.000_023_68
            + t * (0.374_091_96
                + t * (0.096_784_18
                    + t * (-0.186_288_06
                        + t * (0.278_868_07
                            + t * (-1.135_203_98
                                + t * (1.488_515_87 + t * (-0.822_152_23 + t * 0.170_872_77))))))));
    let r = t * poly.exp();
    if x >= 0.0 {
        r
    } else {
        2.0 - r
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn tails_of_the_standard_normal() {
        assert!((two_sided_tail(1.959_964) - 0.05).abs() < 1e-6);
        assert!((two_sided_tail(3.0) - 0.002_699_8).abs() < 1e-6);
        assert!((inverse_two_sided_tail(0.05) - 1.959_964).abs() < 1e-4);
    }

    #[test]
    fn sidak_threshold_grows_with_the_number_of_tests() {
        let one = sidak_z(0.01, 1);
        let eight = sidak_z(0.01, 8);
        assert!((one - 2.5758).abs() < 1e-3, "one test: {one}");
        assert!(
            eight > one && (eight - 3.22).abs() < 0.01,
            "eight tests: {eight}"
        );
    }
}
