//! `provenance.json`: where a reference came from, precisely enough to redo it and to notice
//! when the scene or the code's generated input has changed since.

use super::ReferenceError;
use crate::codes::{Code, RunRecord};
use crate::ensemble::Ensemble;
use crate::scene::Scene;
use crate::stats::{Cut, Species, VelocityKind};
use crate::valid::ValidScene;
use serde::{Deserialize, Serialize};
use sha2::{Digest, Sha256};

/// The largest provenance.json or run.json bilayer reads (bytes). It holds the scene's TOML
/// (at most [`crate::valid::MAX_SCENE_BYTES`]), one run record of a few hundred bytes per run
/// (at most [`crate::codes::MAX_RUNS`]: 1 KiB each allowed) and the command line, which the
/// system bounds (ARG_MAX, 2 MiB) but JSON escaping may grow up to six times: a generous
/// bound, not one any reference comes near (they hold a few KB).
pub const MAX_PROVENANCE_BYTES: u64 =
    2 * crate::valid::MAX_SCENE_BYTES + crate::codes::MAX_RUNS * 1024 + (12 << 20);

/// Everything recorded about how a result was made: a stored reference's `provenance.json`
/// and a `bilayer run` result's `run.json` (which adds its completeness marker) are this one
/// record. Both older layouts are read: run.json before this type (its `runs` a list of run
/// records, no version, commit, date or counts) and provenance.json before the command, host
/// and threads were recorded.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(from = "ProvenanceFile")]
pub struct Provenance {
    /// Which code ran (native, liggghts, yade).
    pub code: String,
    /// The Debian package version of LIGGGHTS or YADE (dpkg-query), or bilayer's for native.
    pub code_version: Option<String>,
    /// bilayer's crate version.
    pub bilayer_version: String,
    /// `git rev-parse HEAD` of the working tree that made the result, if in a repository.
    pub git_commit: Option<String>,
    /// Whether that working tree had uncommitted changes (`git status --porcelain`).
    pub git_dirty: Option<bool>,
    /// Scene name.
    pub scene: String,
    /// sha256 of the scene TOML below (hex).
    pub scene_sha256: String,
    /// The exact scene that ran, durations included (empty in an old run.json, whose scene is
    /// only in scene.toml).
    pub scene_toml: String,
    /// sha256 of the emitted deck/script files of runs 0..runs (see [`inputs_sha256`]); None
    /// for the native engine, which has no input file.
    pub inputs_sha256: Option<String>,
    /// Independent runs merged; run k uses seed stream k for its placement.
    pub runs: u64,
    /// Each run's own record (seed stream, code detail, steps, frames, wall time), in run
    /// order; empty in a reference made before they were kept.
    #[serde(skip_serializing_if = "Vec::is_empty")]
    pub run_records: Vec<RunRecord>,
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
    /// Wall time of the whole regeneration or `bilayer run` (s).
    pub wall_seconds: f64,
    /// Each run's step-loop wall time as the code measured it (s).
    pub run_wall_seconds: Vec<f64>,
    /// When the result was finished (UTC, ISO 8601); None in an old run.json.
    pub date_utc: Option<String>,
    /// The id of the job plan (`crate::jobs::Plan::id`) whose chunks were merged; None for a
    /// result made in one process (or made before plans).
    pub plan_id: Option<String>,
    /// Chunks of that plan merged (one per run; an extension's plan holds the added runs only).
    pub plan_chunks: Option<u64>,
    /// The command line that made the result (program name first); None where not recorded.
    pub command: Option<Vec<String>>,
    /// The machine's host name; None where not recorded.
    pub host: Option<String>,
    /// Worker threads of the process that made the result; None where not recorded.
    pub threads: Option<usize>,
    /// The stored reference this one extends (its runs 0..`runs` are kept, bit for bit, and
    /// the later runs added), None for a reference made whole. `wall_seconds` and
    /// `run_wall_seconds` above then count the earlier runs too.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub extends: Option<Extension>,
}

impl Provenance {
    /// The native schemes its run records name (the second `/`-field of their detail, e.g.
    /// `velocity_verlet+closed_form`), sorted and deduplicated; empty when it keeps no run
    /// records.
    pub fn recorded_schemes(&self) -> Vec<&str> {
        let mut named: Vec<&str> = self
            .run_records
            .iter()
            .map(|r| r.detail.split('/').nth(1).unwrap_or(""))
            .collect();
        named.sort_unstable();
        named.dedup();
        named
    }
}

/// What a reference extended from an earlier one records of it.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Extension {
    /// Runs kept from the earlier reference (seed streams 0..runs).
    pub runs: u64,
    /// When the earlier reference was finished (UTC, ISO 8601).
    pub date_utc: Option<String>,
    /// The git commit that made it.
    pub git_commit: Option<String>,
    /// Its plan id.
    pub plan_id: Option<String>,
    /// Its own wall time (s).
    pub wall_seconds: f64,
}

/// The on-disk layouts [`Provenance`] is read from (every field that some layout lacks has a
/// default).
#[derive(Deserialize)]
struct ProvenanceFile {
    code: String,
    #[serde(default)]
    code_version: Option<String>,
    bilayer_version: String,
    #[serde(default)]
    git_commit: Option<String>,
    #[serde(default)]
    git_dirty: Option<bool>,
    scene: String,
    scene_sha256: String,
    #[serde(default)]
    scene_toml: String,
    #[serde(default)]
    inputs_sha256: Option<String>,
    runs: RunsField,
    #[serde(default)]
    run_records: Vec<RunRecord>,
    dt_s: f64,
    frame_interval_s: f64,
    settle_s: f64,
    transient_s: f64,
    sample_s: f64,
    #[serde(default)]
    frames: Option<u64>,
    #[serde(default)]
    tracer_samples: u64,
    wall_seconds: f64,
    #[serde(default)]
    run_wall_seconds: Vec<f64>,
    #[serde(default)]
    date_utc: Option<String>,
    #[serde(default)]
    plan_id: Option<String>,
    #[serde(default)]
    plan_chunks: Option<u64>,
    #[serde(default)]
    command: Option<Vec<String>>,
    #[serde(default)]
    host: Option<String>,
    #[serde(default)]
    threads: Option<usize>,
    #[serde(default)]
    extends: Option<Extension>,
}

/// `runs`: a count (provenance.json) or, in an old run.json, the list of run records.
#[derive(Deserialize)]
#[serde(untagged)]
enum RunsField {
    Count(u64),
    Records(Vec<RunRecord>),
}

impl From<ProvenanceFile> for Provenance {
    fn from(f: ProvenanceFile) -> Provenance {
        let (runs, mut records) = match f.runs {
            RunsField::Count(n) => (n, Vec::new()),
            RunsField::Records(r) => (r.len() as u64, r),
        };
        if records.is_empty() {
            records = f.run_records;
        }
        let run_wall_seconds = if f.run_wall_seconds.is_empty() {
            records.iter().map(|r| r.wall_seconds).collect()
        } else {
            f.run_wall_seconds
        };
        Provenance {
            code: f.code,
            code_version: f.code_version,
            bilayer_version: f.bilayer_version,
            git_commit: f.git_commit,
            git_dirty: f.git_dirty,
            scene: f.scene,
            scene_sha256: f.scene_sha256,
            scene_toml: f.scene_toml,
            inputs_sha256: f.inputs_sha256,
            runs,
            frames: f
                .frames
                .unwrap_or_else(|| records.iter().map(|r| r.frames).sum()),
            run_records: records,
            dt_s: f.dt_s,
            frame_interval_s: f.frame_interval_s,
            settle_s: f.settle_s,
            transient_s: f.transient_s,
            sample_s: f.sample_s,
            tracer_samples: f.tracer_samples,
            wall_seconds: f.wall_seconds,
            run_wall_seconds,
            date_utc: f.date_utc,
            plan_id: f.plan_id,
            plan_chunks: f.plan_chunks,
            command: f.command,
            host: f.host,
            threads: f.threads,
            extends: f.extends,
        }
    }
}

impl Provenance {
    /// The provenance of a `bilayer run` (or merged plan) result: [`Provenance::of_ensemble`]
    /// with the inputs hashed here (None when the code's inputs cannot be generated).
    pub fn of_run(scene: &ValidScene, ensemble: &Ensemble, wall_seconds: f64) -> Provenance {
        let inputs = inputs_sha256(scene, ensemble.code, ensemble.runs.len() as u64)
            .ok()
            .flatten();
        Provenance::of_ensemble(scene, ensemble, inputs, wall_seconds)
    }

    /// The provenance of `ensemble` (runs of `scene`) made now by this process in
    /// `wall_seconds` (s) from the inputs hashing to `inputs` ([`inputs_sha256`]): versions,
    /// git state, date, command line, host and threads; not from a plan.
    pub fn of_ensemble(
        scene: &Scene,
        ensemble: &Ensemble,
        inputs: Option<String>,
        wall_seconds: f64,
    ) -> Provenance {
        let code = ensemble.code;
        let (git_commit, git_dirty) = git_state();
        let tracer_samples = ensemble
            .summary
            .group(VelocityKind::Camera, Species::Tracer, Cut::All)
            .map_or(0, |g| g.samples);
        Provenance {
            code: code.name().to_string(),
            code_version: code_version(code),
            bilayer_version: env!("CARGO_PKG_VERSION").to_string(),
            git_commit,
            git_dirty,
            scene: scene.name.clone(),
            scene_sha256: scene.hash_hex(),
            scene_toml: scene.to_toml_string(),
            inputs_sha256: inputs,
            runs: ensemble.runs.len() as u64,
            run_records: ensemble.runs.clone(),
            dt_s: scene.dt(),
            frame_interval_s: scene.frame_interval(),
            settle_s: scene.time.settle,
            transient_s: scene.time.transient,
            sample_s: scene.time.sample,
            frames: ensemble.summary.frames,
            tracer_samples,
            wall_seconds,
            run_wall_seconds: ensemble.runs.iter().map(|r| r.wall_seconds).collect(),
            date_utc: Some(utc_now()),
            plan_id: None,
            plan_chunks: None,
            command: Some(std::env::args().collect()),
            host: host_name(),
            threads: Some(rayon::current_num_threads()),
            extends: None,
        }
    }

    /// The command that makes this result again: the recorded command line, else (a
    /// reference made before it was recorded) the regeneration command of its scene and code.
    pub fn reproduce_command(&self) -> String {
        match &self.command {
            Some(args) if !args.is_empty() => {
                let mut words = args.clone();
                words[0] = "bilayer".to_string();
                words.join(" ")
            }
            _ => format!(
                "bilayer reference regenerate --scene {} --code {} --runs {} --duration {}",
                self.scene, self.code, self.runs, self.sample_s
            ),
        }
    }
}

/// The machine's host name (`/proc/sys/kernel/hostname`, else `$HOSTNAME`).
fn host_name() -> Option<String> {
    std::fs::read_to_string("/proc/sys/kernel/hostname")
        .ok()
        .or_else(|| std::env::var("HOSTNAME").ok())
        .map(|h| h.trim().to_string())
        .filter(|h| !h.is_empty())
}

/// sha256 (hex) of the input files a code is given for runs 0..runs of `scene`: each file's
/// name and text, in emit order. None for the native engine.
pub fn inputs_sha256(
    scene: &ValidScene,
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
