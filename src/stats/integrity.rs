//! Stored statistics checked before they are believed: counts merged with checked arithmetic
//! ([`CountOverflow`]), the size bounds of `summary.json` and `recorder.json` that follow
//! from the scene's groups and the runs, and a stored `summary.json` compared with the one
//! its `recorder.json` finishes to ([`check_summary_json`]).

use super::summary::Summary;

/// A count (samples, frames, blocks, histogram bins) that would pass `u64::MAX` when runs
/// are merged: the accumulators cannot be ones bilayer recorded (a tampered or corrupt file).
#[derive(Debug, Clone, Copy, PartialEq, Eq, thiserror::Error)]
#[error("the {what} count overflows when runs are merged (more than {} in all): not counts bilayer recorded", u64::MAX)]
pub struct CountOverflow {
    /// Which count ("samples", "frames", "blocks", "histogram bin", ...).
    pub what: &'static str,
}

/// `*count += more`, refusing an overflow of the count named `what`.
pub(super) fn add_count(
    count: &mut u64,
    more: u64,
    what: &'static str,
) -> Result<(), CountOverflow> {
    *count = count.checked_add(more).ok_or(CountOverflow { what })?;
    Ok(())
}

/// Most blocking levels of a group: level k holds blocks of 2^k frames, and a frame count
/// is a u64.
pub const MAX_LEVELS: u64 = 65;

/// Bytes of pretty JSON one group of `summary.json` can take apart from its levels, runs and
/// pdf points: its fixed fields (numbers at most 24 characters, counts at most 20) and the
/// quoted error's reason and the undefined flatness's explanation (a few hundred characters).
const SUMMARY_GROUP_BYTES: u64 = 8 << 10;
/// Bytes of pretty JSON of one blocking level, one run's values or one pdf point (each a few
/// numbers of at most 24 characters with their keys and indentation, about 200 bytes).
const SUMMARY_ITEM_BYTES: u64 = 512;
/// Points of a group's pdf: +-8 sigma in bins of 0.2 sigma.
const PDF_POINTS: u64 = 80;

/// The largest `summary.json` bilayer writes for `groups` groups and `runs` merged runs
/// (bytes): each group's fixed fields, at most [`MAX_LEVELS`] blocking levels, one entry per
/// run and the pdf's points, every number at its longest.
pub fn summary_json_bound(groups: usize, runs: u64) -> u64 {
    let per_group = SUMMARY_GROUP_BYTES + (MAX_LEVELS + PDF_POINTS + runs) * SUMMARY_ITEM_BYTES;
    4096 + groups as u64 * per_group
}

/// Bytes of compact JSON one group of `recorder.json` can take apart from its histogram and
/// levels: its moments (a count and three compensated sums as 16-digit bit patterns), the
/// non-finite count and the keys.
const RECORDER_GROUP_BYTES: u64 = 1 << 10;
/// Bytes of compact JSON of one blocking level (a count, nine compensated sums and a pending
/// block, about 700 bytes) or one run's record of a group (moments and two errors).
const RECORDER_ITEM_BYTES: u64 = 1 << 10;
/// Bytes of one histogram bin: a dense count (at most 20 digits and a comma) or a far
/// outlier (its bin index as a key, its count).
const RECORDER_BIN_BYTES: u64 = 48;

/// The largest `recorder.json` bilayer writes for `groups` groups and `runs` merged runs
/// (bytes): per group its moments, at most [`MAX_LEVELS`] blocking levels, one run record per
/// run, and a histogram of at most [`super::histogram::MAX_BINS`] bins (its dense range and
/// its far outliers).
pub fn recorder_json_bound(groups: usize, runs: u64) -> u64 {
    let per_group = RECORDER_GROUP_BYTES
        + (MAX_LEVELS + runs) * RECORDER_ITEM_BYTES
        + super::histogram::MAX_BINS as u64 * RECORDER_BIN_BYTES;
    4096 + groups as u64 * per_group
}

/// Keys of `summary.json` whose values go through the platform's transcendental functions
/// rather than IEEE arithmetic: the chi^2 p-values of the runs' consistency (statrs' gamma
/// functions on the C library's `exp` and `ln`, which are not correctly rounded and differ in
/// their last bits between machines: four of the stored references, finished elsewhere, hold
/// p-values a few ulp from those finished here from the same accumulators), and the pdf's
/// Gaussian column (a function of the bin centre only, not of the data). Everything else is
/// IEEE-754 arithmetic and square roots of the accumulators, the same bits everywhere.
const PLATFORM_MATH_KEYS: [&str; 3] = ["p_mean_v2", "p_flatness", "gaussian"];

/// Checks that the text of a stored `summary.json` is the summary `derived` (finished from the
/// stored accumulators by [`super::Recorder::finish`], the code that wrote it): every value
/// equal, compared as parsed JSON (every f64 read back exactly) apart from the
/// [`PLATFORM_MATH_KEYS`], which are re-derived rather than trusted. The error names the
/// first value that differs.
pub fn check_summary_json(derived: &Summary, text: &str) -> Result<(), String> {
    let mut stored: serde_json::Value =
        serde_json::from_str(text).map_err(|e| format!("not JSON ({e})"))?;
    let mut expected = serde_json::to_value(derived).map_err(|e| e.to_string())?;
    mask_platform_math(&mut stored);
    mask_platform_math(&mut expected);
    match first_difference(&stored, &expected, String::new()) {
        None => Ok(()),
        Some((at, found, wanted)) => Err(format!(
            "{at} is {found}, but recorder.json (the accumulators it is finished from) gives \
             {wanted}: the file was edited or does not belong to these accumulators; restore \
             it, or rewrite it from recorder.json with `bilayer reference rederive`"
        )),
    }
}

fn mask_platform_math(value: &mut serde_json::Value) {
    match value {
        serde_json::Value::Object(map) => {
            for (key, v) in map.iter_mut() {
                if PLATFORM_MATH_KEYS.contains(&key.as_str()) && v.is_number() {
                    *v = serde_json::Value::Bool(true);
                } else {
                    mask_platform_math(v);
                }
            }
        }
        serde_json::Value::Array(items) => items.iter_mut().for_each(mask_platform_math),
        _ => {}
    }
}

/// The path (`groups[3].flatness`) and both values of the first place where `a` and `b`
/// differ; None when they are equal.
fn first_difference(
    a: &serde_json::Value,
    b: &serde_json::Value,
    at: String,
) -> Option<(String, String, String)> {
    use serde_json::Value;
    let shown = |v: &Value| crate::files::printable_line(&truncated(&v.to_string()));
    match (a, b) {
        (Value::Object(x), Value::Object(y)) => {
            let absent = || "absent".to_string();
            x.iter()
                .find_map(|(key, va)| match y.get(key) {
                    Some(vb) => first_difference(va, vb, join(&at, key)),
                    None => Some((join(&at, key), shown(va), absent())),
                })
                .or_else(|| {
                    y.iter()
                        .find(|(key, _)| !x.contains_key(*key))
                        .map(|(key, vb)| (join(&at, key), absent(), shown(vb)))
                })
        }
        (Value::Array(x), Value::Array(y)) if x.len() == y.len() => x
            .iter()
            .zip(y)
            .enumerate()
            .find_map(|(i, (va, vb))| first_difference(va, vb, format!("{at}[{i}]"))),
        _ if a == b => None,
        _ => Some((
            if at.is_empty() {
                "the summary".into()
            } else {
                at
            },
            shown(a),
            shown(b),
        )),
    }
}

fn join(at: &str, key: &str) -> String {
    let key = crate::files::printable_line(&truncated(key));
    if at.is_empty() {
        key
    } else {
        format!("{at}.{key}")
    }
}

fn truncated(text: &str) -> String {
    const SHOWN: usize = 80;
    match text.char_indices().nth(SHOWN) {
        Some((end, _)) => format!("{}...", &text[..end]),
        None => text.to_string(),
    }
}

/// Why a summary read from a file cannot be one bilayer wrote, if it cannot: in a group with
/// samples, a moment that is not a finite number, a negative <v^2> or <v^4> or sigma, or a
/// flatness that is neither a number of at least 0 nor explained (`flatness_undefined`); a
/// pdf value that is not a non-negative number. (Only a stored reference, which keeps its
/// accumulators, can be checked value for value: [`check_summary_json`].)
pub fn implausible_summary(summary: &Summary) -> Option<String> {
    summary.groups.iter().enumerate().find_map(|(i, g)| {
        let label = || format!("groups[{i}] ({:?} {:?})", g.kind, g.species);
        if g.samples == 0 {
            return None;
        }
        let non_negative = |x: f64| x.is_finite() && x >= 0.0;
        if !(g.mean_v.is_finite() && non_negative(g.mean_v2) && non_negative(g.mean_v4)) {
            return Some(format!(
                "{}: <v> = {}, <v^2> = {}, <v^4> = {} are not what {} samples give",
                label(),
                g.mean_v,
                g.mean_v2,
                g.mean_v4,
                g.samples
            ));
        }
        if !(non_negative(g.sigma) && (non_negative(g.flatness) || g.flatness_undefined.is_some()))
        {
            return Some(format!(
                "{}: sigma {} or flatness {} is not a number of at least 0",
                label(),
                g.sigma,
                g.flatness
            ));
        }
        g.pdf
            .iter()
            .position(|p| !(non_negative(p.pdf) && p.v_over_sigma.is_finite()))
            .map(|k| format!("{}: pdf point {k} is not a non-negative number", label()))
    })
}
