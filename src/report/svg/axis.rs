//! Axis scales (linear, or logarithmic over whole decades) and their ticks.
//!
//! The ticks are chosen here, not by plotters: a log axis gets a tick at every power of ten
//! and a linear one round steps of 1, 2 or 5, and a figure may name its own ticks (the codes of
//! the runs figure, the full cell right of the cuts), which plotters' automatic key points
//! cannot do. A log axis is drawn by plotters as a linear axis over log10 of the value
//! ([`Scale::to_axis`]), so every panel has the same coordinate type whatever its scales.

/// How data values map onto an axis.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Scale {
    /// Linear from `lo` to `hi` (data units).
    Linear {
        /// Value at the start of the axis.
        lo: f64,
        /// Value at the end of the axis.
        hi: f64,
    },
    /// Logarithmic from 10^`lo_decade` to 10^`hi_decade`.
    Log {
        /// Exponent of the value at the start of the axis.
        lo_decade: i32,
        /// Exponent of the value at the end of the axis.
        hi_decade: i32,
    },
}

/// A tick: its value (data units) and its label, a mantissa text with an optional exponent
/// shown as a superscript ("10" with "-3" for 10^-3, drawn "10⁻³").
#[derive(Debug, Clone, PartialEq)]
pub struct Tick {
    /// Position (data units).
    pub value: f64,
    /// Label text.
    pub text: String,
    /// Superscript after the text, if any.
    pub exponent: Option<String>,
}

impl Tick {
    /// The label as drawn: the text, then the exponent in Unicode superscript characters
    /// (plotters writes a label as one plain `<text>`, without a raised `<tspan>`).
    pub fn label(&self) -> String {
        let exponent: String = self
            .exponent
            .iter()
            .flat_map(|e| e.chars())
            .map(superscript)
            .collect();
        format!("{}{exponent}", self.text)
    }
}

/// The superscript form of a digit or minus sign (other characters unchanged).
fn superscript(c: char) -> char {
    const DIGITS: [char; 10] = ['⁰', '¹', '²', '³', '⁴', '⁵', '⁶', '⁷', '⁸', '⁹'];
    match c {
        '0'..='9' => DIGITS[c as usize - '0' as usize],
        '-' | '\u{2212}' => '⁻',
        other => other,
    }
}

impl Scale {
    /// The position of `value` in axis units, the coordinates plotters draws in: the value on a
    /// linear axis, its log10 on a log one (None where [`Scale::fraction`] is None).
    pub fn to_axis(&self, value: f64) -> Option<f64> {
        if !value.is_finite() {
            return None;
        }
        match self {
            Scale::Linear { .. } => Some(value),
            Scale::Log { .. } => (value > 0.0).then(|| value.log10()),
        }
    }

    /// The start and end of the axis in axis units.
    pub fn axis_range(&self) -> (f64, f64) {
        match *self {
            Scale::Linear { lo, hi } => (lo, hi),
            Scale::Log {
                lo_decade,
                hi_decade,
            } => (lo_decade as f64, hi_decade as f64),
        }
    }

    /// The fraction 0..1 of the axis at which `value` lies (outside 0..1 when off the axis;
    /// None for a non-positive value on a log axis or a non-finite value).
    pub fn fraction(&self, value: f64) -> Option<f64> {
        if !value.is_finite() {
            return None;
        }
        match *self {
            Scale::Linear { lo, hi } => Some((value - lo) / (hi - lo)),
            Scale::Log {
                lo_decade,
                hi_decade,
            } => (value > 0.0)
                .then(|| (value.log10() - lo_decade as f64) / (hi_decade - lo_decade) as f64),
        }
    }

    /// The ticks inside the axis: every power of ten on a log axis, about `target` evenly
    /// spaced round values (steps of 1, 2 or 5 times a power of ten) on a linear one.
    pub fn ticks(&self, target: usize) -> Vec<Tick> {
        match *self {
            Scale::Linear { lo, hi } => linear_ticks(lo, hi, target),
            Scale::Log {
                lo_decade,
                hi_decade,
            } => (lo_decade..=hi_decade)
                .map(|k| Tick {
                    value: 10f64.powi(k),
                    text: "10".to_string(),
                    exponent: Some(minus_sign(&k.to_string())),
                })
                .collect(),
        }
    }

    /// A log axis over the whole decades that hold the positive values (at least one decade,
    /// at most `max_decades` below the largest); None when no value is positive.
    pub fn log_covering(values: impl Iterator<Item = f64>, max_decades: i32) -> Option<Scale> {
        let (lo, hi) = positive_range(values)?;
        let hi_decade = hi.log10().ceil() as i32;
        let lo_decade = (lo.log10().floor() as i32)
            .max(hi_decade - max_decades)
            .min(hi_decade - 1);
        Some(Scale::Log {
            lo_decade,
            hi_decade,
        })
    }

    /// A linear axis from the round values just outside [lo, hi] (data units), widened to a
    /// small span when lo == hi.
    pub fn linear_covering(lo: f64, hi: f64) -> Scale {
        let (lo, hi) = if hi > lo {
            (lo, hi)
        } else {
            let pad = (0.1 * lo.abs()).max(1e-12);
            (lo - pad, hi + pad)
        };
        let step = nice_step((hi - lo) / 8.0);
        Scale::Linear {
            lo: (lo / step).floor() * step,
            hi: (hi / step).ceil() * step,
        }
    }
}

fn positive_range(values: impl Iterator<Item = f64>) -> Option<(f64, f64)> {
    values
        .filter(|v| v.is_finite() && *v > 0.0)
        .fold(None, |acc, v| match acc {
            None => Some((v, v)),
            Some((lo, hi)) => Some((v.min(lo), v.max(hi))),
        })
}

/// The round step (1, 2 or 5 times a power of ten) nearest above `rough` (> 0).
fn nice_step(rough: f64) -> f64 {
    let decade = 10f64.powf(rough.log10().floor());
    let m = rough / decade;
    let nice = [1.0, 2.0, 5.0, 10.0]
        .into_iter()
        .find(|&n| m <= n * (1.0 + 1e-9))
        .unwrap_or(10.0);
    nice * decade
}

fn linear_ticks(lo: f64, hi: f64, target: usize) -> Vec<Tick> {
    let step = nice_step((hi - lo) / target.max(1) as f64);
    let decimals = (-step.log10().floor()).max(0.0) as usize;
    let first = (lo / step - 1e-9).ceil() as i64;
    let last = (hi / step + 1e-9).floor() as i64;
    (first..=last)
        .map(|k| {
            let value = k as f64 * step;
            Tick {
                value,
                text: minus_sign(&format!("{:.*}", decimals, value + 0.0)),
                exponent: None,
            }
        })
        .collect()
}

/// A typographic minus (U+2212) for a leading hyphen, as in printed figures.
fn minus_sign(text: &str) -> String {
    match text.strip_prefix('-') {
        Some(rest) if rest.chars().any(|c| c != '0' && c != '.') => format!("\u{2212}{rest}"),
        Some(rest) => rest.to_string(),
        None => text.to_string(),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn linear_ticks_are_round_and_inside() {
        let ticks = Scale::Linear { lo: 0.35, hi: 1.02 }.ticks(8);
        let texts: Vec<_> = ticks.iter().map(|t| t.text.as_str()).collect();
        assert_eq!(texts, ["0.4", "0.5", "0.6", "0.7", "0.8", "0.9", "1.0"]);
        let ticks = Scale::Linear { lo: -4.0, hi: 4.0 }.ticks(4);
        let texts: Vec<_> = ticks.iter().map(|t| t.text.as_str()).collect();
        assert_eq!(texts, ["\u{2212}4", "\u{2212}2", "0", "2", "4"]);
    }

    #[test]
    fn log_axis_covers_whole_decades_capped_below_the_top() {
        let scale = Scale::log_covering([3e-7, 0.4, 0.0, f64::NAN].into_iter(), 5);
        assert_eq!(
            scale,
            Some(Scale::Log {
                lo_decade: -5,
                hi_decade: 0
            })
        );
        let one = Scale::log_covering([0.2, 0.3].into_iter(), 5);
        assert_eq!(
            one,
            Some(Scale::Log {
                lo_decade: -1,
                hi_decade: 0
            })
        );
        assert_eq!(Scale::log_covering([0.0, -1.0].into_iter(), 5), None);
    }

    #[test]
    fn a_decade_label_has_a_superscript_exponent() {
        let ticks = Scale::Log {
            lo_decade: -3,
            hi_decade: 0,
        }
        .ticks(8);
        let labels: Vec<String> = ticks.iter().map(Tick::label).collect();
        assert_eq!(labels, ["10⁻³", "10⁻²", "10⁻¹", "10⁰"]);
    }

    #[test]
    fn linear_covering_rounds_outwards() {
        assert_eq!(
            Scale::linear_covering(2.93, 8.4),
            Scale::Linear { lo: 2.0, hi: 9.0 }
        );
    }
}
