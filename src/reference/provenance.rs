//! `provenance.json`: where a reference came from, precisely enough to redo it and to notice
//! when the scene or the code's generated input has changed since.

use super::ReferenceError;
use crate::ensemble::Code;
use crate::scene::Scene;
use serde::{Deserialize, Serialize};
use sha2::{Digest, Sha256};

/// Everything recorded about how a reference was made.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Provenance {
    /// Which code ran (native, liggghts, yade).
    pub code: String,
    /// The Debian package version of LIGGGHTS or YADE (dpkg-query), or bilayer's for native.
    pub code_version: Option<String>,
    /// bilayer's crate version.
    pub bilayer_version: String,
    /// `git rev-parse HEAD` of the working tree that made the reference, if in a repository.
    pub git_commit: Option<String>,
    /// Whether that working tree had uncommitted changes (`git status --porcelain`).
    pub git_dirty: Option<bool>,
    /// Scene name.
    pub scene: String,
    /// sha256 of the scene TOML below (hex).
    pub scene_sha256: String,
    /// The exact scene that ran, durations included.
    pub scene_toml: String,
    /// sha256 of the emitted deck/script files of runs 0..runs (see [`inputs_sha256`]); None
    /// for the native engine, which has no input file.
    pub inputs_sha256: Option<String>,
    /// Independent runs merged; run k uses seed stream k for its placement.
    pub runs: u64,
    /// Time step (s).
    pub dt_s: f64,
    /// Camera frame interval (s).
    pub frame_interval_s: f64,
    /// Settling phase per run (s, simulated).
    pub settle_s: f64,
    /// Unrecorded transient per run (s, simulated).
    pub transient_s: f64,
    /// Recorded phase per run (s, simulated).
    pub sample_s: f64,
    /// Camera frames recorded, summed over runs.
    pub frames: u64,
    /// Tracer camera samples in the full cell (vx and vy pooled).
    pub tracer_samples: u64,
    /// Wall time of the whole regeneration (s).
    pub wall_seconds: f64,
    /// Each run's step-loop wall time as the code measured it (s).
    pub run_wall_seconds: Vec<f64>,
    /// When the reference was finished (UTC, ISO 8601).
    pub date_utc: String,
    /// The id of the job plan (`crate::jobs::Plan::id`) whose chunks were merged; None for a
    /// reference run in one process (or made before plans).
    #[serde(default)]
    pub plan_id: Option<String>,
    /// Chunks of that plan merged (one per run).
    #[serde(default)]
    pub plan_chunks: Option<u64>,
}

/// sha256 (hex) of the input files a code is given for runs 0..runs of `scene`: each file's
/// name and text, in emit order. None for the native engine.
pub fn inputs_sha256(
    scene: &Scene,
    code: Code,
    runs: u64,
) -> Result<Option<String>, ReferenceError> {
    let mut hasher = Sha256::new();
    for k in 0..runs {
        let Some(files) = code.sim().inputs(scene, k)? else {
            return Ok(None);
        };
        for (name, text) in files {
            hasher.update(name.as_bytes());
            hasher.update([0u8]);
            hasher.update(text.as_bytes());
            hasher.update([0u8]);
        }
    }
    Ok(Some(hex(&hasher.finalize())))
}

/// The version of the code that ran: the Debian package of an external code, bilayer's own
/// version for the native engine.
pub(crate) fn code_version(code: Code) -> Option<String> {
    code.sim().version()
}

/// The git commit this binary was built from and whether its sources (src/, Cargo.toml,
/// Cargo.lock, build.rs) differed from it, as recorded by build.rs at build time; `None`
/// for a build outside a git checkout. (Not the checkout a run starts in: a binary run from
/// another directory, or after later commits, still names the code that runs.)
pub(crate) fn git_state() -> (Option<String>, Option<bool>) {
    (
        option_env!("BILAYER_GIT_COMMIT").map(str::to_string),
        option_env!("BILAYER_GIT_DIRTY").map(|d| d == "true"),
    )
}

/// The current time, UTC, as `YYYY-MM-DDTHH:MM:SSZ`.
pub(crate) fn utc_now() -> String {
    let secs = std::time::SystemTime::now()
        .duration_since(std::time::UNIX_EPOCH)
        .map_or(0, |d| d.as_secs());
    let (days, rem) = (secs / 86_400, secs % 86_400);
    let (y, m, d) = civil_from_days(days as i64);
    format!(
        "{y:04}-{m:02}-{d:02}T{:02}:{:02}:{:02}Z",
        rem / 3600,
        rem % 3600 / 60,
        rem % 60
    )
}

/// Proleptic Gregorian (year, month, day) of a day count since 1970-01-01 (Howard Hinnant's
/// `civil_from_days`).
fn civil_from_days(days: i64) -> (i64, u32, u32) {
    let z = days + 719_468;
    let era = z.div_euclid(146_097);
    let doe = z.rem_euclid(146_097);
    let yoe = (doe - doe / 1460 + doe / 36_524 - doe / 146_096) / 365;
    let doy = doe - (365 * yoe + yoe / 4 - yoe / 100);
    let mp = (5 * doy + 2) / 153;
    let d = (doy - (153 * mp + 2) / 5 + 1) as u32;
    let m = if mp < 10 { mp + 3 } else { mp - 9 } as u32;
    (yoe + era * 400 + i64::from(m <= 2), m, d)
}

/// Lower-case hex of bytes.
pub(crate) fn hex(bytes: &[u8]) -> String {
    bytes.iter().map(|b| format!("{b:02x}")).collect()
}

#[cfg(test)]
mod tests {
    use super::civil_from_days;

    #[test]
    fn civil_dates_of_known_day_counts() {
        assert_eq!(civil_from_days(0), (1970, 1, 1));
        assert_eq!(civil_from_days(11_016), (2000, 2, 29));
        assert_eq!(civil_from_days(20_800), (2026, 12, 13));
    }
}

#[cfg(test)]
mod build_state_tests {
    /// Built in a git checkout (as the tests are), the binary knows its commit.
    #[test]
    fn the_build_records_the_commit_it_was_built_from() {
        let in_checkout = std::process::Command::new("git")
            .args(["rev-parse", "HEAD"])
            .current_dir(env!("CARGO_MANIFEST_DIR"))
            .output()
            .is_ok_and(|o| o.status.success());
        let (commit, dirty) = super::git_state();
        if in_checkout {
            let commit = commit.expect("a commit recorded by build.rs");
            assert!(
                commit.len() == 40 && commit.bytes().all(|b| b.is_ascii_hexdigit()),
                "{commit}"
            );
            assert!(dirty.is_some());
        } else {
            assert_eq!((commit, dirty), (None, None));
        }
    }
}
