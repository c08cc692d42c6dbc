//! Numbers as the report prints them: a value with its error to the error's two significant
//! digits, otherwise four significant digits.

/// Significant digits of an error bar.
const ERROR_DIGITS: i32 = 2;
/// Significant digits of a value without an error.
const VALUE_DIGITS: i32 = 4;
/// Most decimals printed.
const MAX_DECIMALS: i32 = 8;

/// "value ± err" with both to the decimals of the error's two significant digits, or the
/// value alone to four significant digits when the error is unknown. "—" for NaN.
pub fn value_pm(value: f64, err: Option<f64>) -> String {
    if !value.is_finite() {
        return "—".to_string();
    }
    match err.filter(|e| e.is_finite() && *e > 0.0) {
        Some(e) => format!("{} ± {}", to_decimals_of(value, e), to_decimals_of(e, e)),
        None => significant(value, VALUE_DIGITS),
    }
}

/// `value` to the decimals of the two significant digits of `err` (> 0).
pub fn to_decimals_of(value: f64, err: f64) -> String {
    fixed(value, decimals(err, ERROR_DIGITS))
}

/// `value` to `digits` significant digits in plain notation; "—" for NaN.
pub fn significant(value: f64, digits: i32) -> String {
    if !value.is_finite() {
        return "—".to_string();
    }
    if value == 0.0 {
        return "0".to_string();
    }
    fixed(value, decimals(value.abs(), digits))
}

/// `value` in exponent notation with `digits` significant digits ("8.000e-7").
pub fn scientific(value: f64, digits: usize) -> String {
    if value == 0.0 {
        return "0".to_string();
    }
    minus(format!("{:.*e}", digits.saturating_sub(1), value))
}

/// A signed z-score to two decimals.
pub fn z_score(z: f64) -> String {
    minus(format!("{z:+.2}"))
}

/// Decimals that show `digits` significant digits of x (> 0), within 0..=MAX_DECIMALS.
fn decimals(x: f64, digits: i32) -> usize {
    (digits - 1 - x.log10().floor() as i32).clamp(0, MAX_DECIMALS) as usize
}

fn fixed(x: f64, decimals: usize) -> String {
    minus(format!("{:.*}", decimals, x))
}

/// A typographic minus for a leading hyphen; "-0.00" becomes "0.00".
fn minus(s: String) -> String {
    match s.strip_prefix('-') {
        Some(rest) if rest.chars().all(|c| c == '0' || c == '.') => rest.to_string(),
        Some(rest) => format!("\u{2212}{rest}"),
        None => s,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_error_sets_the_decimals() {
        assert_eq!(value_pm(4.53802, Some(0.0823)), "4.538 ± 0.082");
        assert_eq!(value_pm(64.37, Some(0.53)), "64.37 ± 0.53");
        assert_eq!(value_pm(1523.4, Some(27.0)), "1523 ± 27");
        assert_eq!(value_pm(-0.0041, Some(0.0012)), "\u{2212}0.0041 ± 0.0012");
        assert_eq!(value_pm(2.25706, None), "2.257");
        assert_eq!(value_pm(f64::NAN, Some(1.0)), "—");
    }

    #[test]
    fn z_scores_are_signed() {
        assert_eq!(z_score(1.234), "+1.23");
        assert_eq!(z_score(-3.5), "\u{2212}3.50");
    }
}
