//! The |z| above which a difference counts as a disagreement.
//!
//! One comparison tests every species x cut x quantity (<v^2>, F) that both sides can judge,
//! in two families ([`Family`]), each corrected on its own for a family-wise false-alarm
//! probability [`FAMILY_FALSE_ALARM`]:
//!
//! * **primary**: the four full-cell observables (lower and tracer <v^2> and F), the numbers
//!   a user reads off a run and the paper quotes;
//! * **cuts**: the radial cuts. They are nested discs, so their differences are strongly but
//!   not fully correlated with each other and with the full cell's; rather than guess the
//!   effective number of independent tests we count every judged cut row as a test.
//!
//! Judged as one family of 28 rows, the headline observables paid for the cuts: the critical
//! |z| was about 4 and a 3.6-sigma difference in the tracer's F "agreed". Split, the primary
//! critical value is Sidak's for at most four tests (3.0 for exact errors at 1 %), and the
//! cuts keep their own correction. The price: the false-alarm probability of a whole
//! comparison is at most 1 - (1 - alpha)^2 (about 2 % for alpha = 1 %), alpha per family.
//!
//! Sidak's correction over n independent tests gives the per-test two-sided tail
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

/// Effective independent tests of a family: every judged row of it counts.
pub fn effective_tests(judged_rows: usize) -> usize {
    judged_rows.max(1)
}

/// The family a row is judged in (see the module documentation).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, serde::Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Family {
    /// The full-cell observables: lower and tracer <v^2> and F.
    Primary,
    /// The radial cuts.
    Cuts,
}

impl Family {
    /// Both families, primary first.
    pub const ALL: [Family; 2] = [Family::Primary, Family::Cuts];

    /// The family of a row of cut `cut` (None: the full cell).
    pub fn of_cut(cut: Option<f64>) -> Family {
        match cut {
            None => Family::Primary,
            Some(_) => Family::Cuts,
        }
    }

    /// "primary" or "cuts", as in tables and files.
    pub fn name(self) -> &'static str {
        match self {
            Family::Primary => "primary",
            Family::Cuts => "cuts",
        }
    }
}

/// The correction of one family: its tests, the Sidak per-test tail and the Gaussian
/// critical |z| at a family-wise probability.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub struct FamilyThreshold {
    /// Which family.
    pub family: Family,
    /// Its judged rows (at least 1), the tests the tail is corrected for.
    pub tests: usize,
    /// Two-sided tail per test (Sidak).
    pub per_test_tail: f64,
    /// |z| above which a row with exactly known errors disagrees; a row's own critical value
    /// is Student t's at its degrees of freedom, larger.
    pub z_threshold: f64,
}

impl FamilyThreshold {
    /// The correction of `family` with `judged_rows` judged rows at family-wise `alpha`.
    pub fn new(family: Family, judged_rows: usize, alpha: f64) -> FamilyThreshold {
        let tests = effective_tests(judged_rows);
        FamilyThreshold {
            family,
            tests,
            per_test_tail: per_test_tail(alpha, tests),
            z_threshold: sidak_z(alpha, tests),
        }
    }

    /// The critical |z| of a row of this family with `dof` degrees of freedom.
    pub fn critical(&self, dof: Option<f64>) -> f64 {
        critical_value(self.per_test_tail, dof)
    }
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
