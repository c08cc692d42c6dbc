//! The |z| above which a difference counts as a disagreement.
//!
//! One comparison tests every species x cut x quantity (<v^2>, F) that both sides can judge.
//! The radial cuts are nested discs, so their differences are strongly but not fully
//! correlated; rather than guess the effective number of independent tests we count every
//! judged row as a test. Sidak's correction for a family-wise false-alarm probability
//! [`FAMILY_FALSE_ALARM`] over n independent tests gives the per-test two-sided tail
//! 1 - (1 - alpha)^(1/n); for correlated tests that is conservative (the family-wise rate is
//! at most alpha).
//!
//! The errors are estimates with finite degrees of freedom (K - 1 for the scatter of K runs,
//! B - 1 for a blocking plateau of B blocks). A difference over such an error is Student-t
//! distributed, so the critical value is the t quantile at the combined degrees of freedom
//! (Welch-Satterthwaite, [`welch_dof`]), not the Gaussian one: with 7 degrees of freedom a
//! two-sided 1e-3 tail is at 5.4, not 3.3. Rows whose combined degrees of freedom are below
//! [`MIN_JUDGED_DOF`] are not judged: their critical value (tens to hundreds) would let
//! almost any difference "agree".

use statrs::distribution::{ContinuousCDF, Normal, StudentsT};

/// Family-wise probability that statistically equal codes are declared different.
pub const FAMILY_FALSE_ALARM: f64 = 0.01;

/// Combined degrees of freedom below which a row is not judged (K = 4 runs give 3).
pub const MIN_JUDGED_DOF: f64 = 3.0;

/// Effective independent tests of a comparison: every judged row counts.
pub fn effective_tests(judged_rows: usize) -> usize {
    judged_rows.max(1)
}

/// Per-test two-sided tail for `tests` independent tests at family-wise probability `alpha`
/// (Sidak).
pub fn per_test_tail(alpha: f64, tests: usize) -> f64 {
    1.0 - (1.0 - alpha).powf(1.0 / tests.max(1) as f64)
}

/// Sidak threshold |z| for `tests` independent two-sided tests at family-wise false-alarm
/// probability `alpha`, for errors known exactly (Gaussian).
pub fn sidak_z(alpha: f64, tests: usize) -> f64 {
    critical_value(per_test_tail(alpha, tests), None)
}

/// The |t| with two-sided tail `p`: Student t with `dof` degrees of freedom, the standard
/// normal for None (or infinite dof).
pub fn critical_value(p: f64, dof: Option<f64>) -> f64 {
    let q = 1.0 - 0.5 * p;
    match dof.filter(|d| d.is_finite()) {
        Some(d) => StudentsT::new(0.0, 1.0, d)
            .expect("positive degrees of freedom")
            .inverse_cdf(q),
        None => Normal::standard().inverse_cdf(q),
    }
}

/// P(|Z| > z) for a standard normal Z.
pub fn two_sided_tail(z: f64) -> f64 {
    2.0 * Normal::standard().sf(z.abs())
}

/// The Welch-Satterthwaite degrees of freedom of sqrt(ea^2 + eb^2), None (infinite) when
/// neither side has finite degrees of freedom.
pub fn welch_dof(ea: f64, dof_a: Option<f64>, eb: f64, dof_b: Option<f64>) -> Option<f64> {
    let term = |e: f64, d: Option<f64>| d.map_or(0.0, |d| e.powi(4) / d);
    let denominator = term(ea, dof_a) + term(eb, dof_b);
    (denominator > 0.0).then(|| (ea * ea + eb * eb).powi(2) / denominator)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn tails_and_quantiles_of_the_normal_and_of_student_t() {
        assert!((two_sided_tail(1.959_964) - 0.05).abs() < 1e-6);
        assert!((two_sided_tail(3.0) - 0.002_699_8).abs() < 1e-6);
        assert!((critical_value(0.05, None) - 1.959_964).abs() < 1e-5);
        // Tables: t_{0.975, 7} = 2.3646, t_{0.995, 3} = 5.8409.
        assert!((critical_value(0.05, Some(7.0)) - 2.3646).abs() < 1e-4);
        assert!((critical_value(0.01, Some(3.0)) - 5.8409).abs() < 1e-4);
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

    #[test]
    fn welch_dof_of_two_equal_errors_adds_the_dof() {
        let d = welch_dof(1.0, Some(7.0), 1.0, Some(7.0)).unwrap();
        assert!((d - 14.0).abs() < 1e-12);
        assert_eq!(welch_dof(1.0, None, 2.0, None), None);
        let one_sided = welch_dof(1.0, Some(5.0), 1.0, None).unwrap();
        assert!((one_sided - 20.0).abs() < 1e-12);
    }
}
