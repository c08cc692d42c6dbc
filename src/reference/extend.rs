//! Extending a stored reference with more runs instead of running every run again: the
//! stored runs 0..n are kept (their merged accumulators, `recorder.json`, and their run
//! records) and a plan of runs n..N adds the rest. The merge is a left fold in run order,
//! so the extended reference is bit-identical to a regeneration of all N runs, provided
//! the stored runs are the ones that regeneration would make: the same scene (durations
//! included), the same generated inputs and code version, and for the native engine the
//! same git commit of a clean tree (its runs are made by that commit's engine).

use super::provenance::{code_version, git_state, inputs_sha256, Extension, Provenance};
use super::store::{read_provenance, read_recorder};
use super::ReferenceError;
use crate::codes::{Code, RunRecord};
use crate::scene::Scene;
use crate::stats::Recorder;
use crate::valid::ValidScene;
use std::path::Path;

/// The stored runs a regeneration keeps when it extends a reference.
#[derive(Debug, Clone)]
pub struct Earlier {
    /// Their merged accumulators.
    pub recorder: Recorder,
    /// Their run records, in run order (seed streams 0..n).
    pub records: Vec<RunRecord>,
    /// What the extended reference records of them.
    pub extension: Extension,
}

impl Earlier {
    /// Runs kept (seed streams 0..runs).
    pub fn runs(&self) -> u64 {
        self.records.len() as u64
    }
}

/// The runs of the reference stored in `dir` that a regeneration of `runs` runs of `scene`
/// with `code` can keep, or why it cannot (naming what differs and what to do instead).
pub fn earlier_runs(
    dir: &Path,
    scene: &ValidScene,
    code: Code,
    runs: u64,
) -> Result<Earlier, ReferenceError> {
    let refuse = |why: String| ReferenceError::NotExtendable {
        dir: dir.to_path_buf(),
        why,
    };
    let p = read_provenance(dir)?.ok_or_else(|| {
        refuse("there is no stored reference; regenerate without --extend".into())
    })?;
    check_same_making(&p, scene, code, runs).map_err(refuse)?;
    let recorder = read_recorder(dir, scene, p.runs)?;
    let inputs = inputs_sha256(scene, code, p.runs)?;
    if inputs != p.inputs_sha256 {
        return Err(refuse(format!(
            "its runs were made from other generated inputs (sha256 {}, now {}): the \
             generator changed since; regenerate it whole (--force)",
            p.inputs_sha256.as_deref().unwrap_or("none"),
            inputs.as_deref().unwrap_or("none")
        )));
    }
    Ok(Earlier {
        recorder,
        extension: Extension {
            runs: p.runs,
            date_utc: p.date_utc.clone(),
            git_commit: p.git_commit.clone(),
            plan_id: p.plan_id.clone(),
            wall_seconds: p.wall_seconds,
        },
        records: p.run_records,
    })
}

/// Why the stored reference `p` is not runs 0..n of the regeneration of `runs` runs of
/// `scene` with `code`, if it is not.
fn check_same_making(p: &Provenance, scene: &Scene, code: Code, runs: u64) -> Result<(), String> {
    if p.code != code.name() {
        return Err(format!(
            "it is a reference of {}, not {}",
            p.code,
            code.name()
        ));
    }
    let sha = scene.hash_hex();
    if p.scene_sha256 != sha {
        return Err(format!(
            "it was made from scene sha256 {} (sample {} s per run), the scene now hashes to \
             {sha} (sample {} s): an extension keeps the stored scene and durations",
            p.scene_sha256, p.sample_s, scene.time.sample
        ));
    }
    if p.run_records.len() as u64 != p.runs {
        return Err(format!(
            "it records {} run record(s) for {} run(s) (made before references kept them): \
             regenerate it whole",
            p.run_records.len(),
            p.runs
        ));
    }
    if runs <= p.runs {
        return Err(format!(
            "it has {} run(s) already; --runs {runs} adds none",
            p.runs
        ));
    }
    let version = code_version(code);
    if p.code_version != version {
        return Err(format!(
            "its runs were made by {} version {}, this is {}",
            code.name(),
            p.code_version.as_deref().unwrap_or("unknown"),
            version.as_deref().unwrap_or("unknown")
        ));
    }
    if code.capabilities().results_follow_the_commit {
        let (commit, dirty) = git_state();
        let clean = |d: Option<bool>| d == Some(false);
        if commit.is_none() || p.git_commit != commit || !clean(p.git_dirty) || !clean(dirty) {
            return Err(format!(
                "native runs are the engine of one clean git commit: stored {}{}, this is {}{}",
                p.git_commit.as_deref().unwrap_or("(none)"),
                if clean(p.git_dirty) {
                    ""
                } else {
                    " (dirty or unknown)"
                },
                commit.as_deref().unwrap_or("(none)"),
                if clean(dirty) {
                    ""
                } else {
                    " (dirty or unknown)"
                }
            ));
        }
    }
    Ok(())
}
