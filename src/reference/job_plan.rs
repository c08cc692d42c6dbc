//! A regeneration as a job plan: one chunk per run in `<root>/<scene>/.<code>.plan/` (beside
//! the reference, hidden, never committed), so an interrupted regeneration resumes with the
//! chunks it finished, and its runs can go to several processes or a Slurm array.
//!
//! The plan is made (or reopened) under the reference's lock ([`Regeneration::begin`]) and
//! removed under it once the merged reference is stored, so a plan on disk is always one that
//! was interrupted. A plan is reused only if it is exactly the one this regeneration would
//! make: same scene sha256 (durations included), code, runs, and the same generated inputs
//! (LIGGGHTS deck, YADE script) as recorded in its `reference.json`, and for the native engine
//! the same git commit; anything else is refused, naming what differs, or replaced with
//! `--force`. An external code's plan resumes across commits of bilayer (what determines its
//! chunks is the generated input and the code's version), so its finished chunks can be
//! committed and a long YADE regeneration continued in a later sitting. The merge is in run order, bit-identical to
//! [`super::generate`] of the same scene and runs.

use super::generate::provenance_of;
use super::provenance::git_state;
use super::{inputs_sha256, Earlier, Generated, ReferenceError, Regeneration};
use crate::codes::Code;
use crate::jobs::{self, Plan};
use crate::scene::Scene;
use crate::valid::ValidScene;
use serde::{Deserialize, Serialize};
use std::path::{Path, PathBuf};

/// `<root>/<scene>/.<code>.plan` for the reference directory `<root>/<scene>/<code>`.
pub fn plan_dir(reference_dir: &Path) -> PathBuf {
    let name = reference_dir
        .file_name()
        .map(|n| n.to_string_lossy().into_owned())
        .unwrap_or_default();
    reference_dir
        .parent()
        .unwrap_or(Path::new("."))
        .join(format!(".{name}.plan"))
}

/// The largest `reference.json` of a plan bilayer reads (bytes): a scene name (at most 64
/// characters), a code, a count, a commit, a sha256 and an optional count, a few hundred
/// bytes in all.
const MAX_ORIGIN_BYTES: u64 = 4096;

/// `reference.json` in the plan directory: what a plan must match beyond its chunks to be
/// resumed.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
struct PlanOrigin {
    scene: String,
    code: Code,
    runs: u64,
    git_commit: Option<String>,
    inputs_sha256: Option<String>,
    /// The stored runs (0..n) the plan extends; its chunks are runs n..runs. None (and absent
    /// in plans written before extensions) for a whole regeneration.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    extends: Option<u64>,
}

/// How the plan of a regeneration was found.
#[derive(Debug, Clone, PartialEq)]
pub enum PlanStart {
    /// There was none; a new plan was written.
    Created,
    /// An interrupted regeneration's plan was reopened; `done` of its chunks are finished.
    Resumed {
        /// Chunks already done.
        done: usize,
    },
    /// A plan that did not match was removed (`--force`) and a new one written.
    Replaced {
        /// What did not match.
        why: String,
    },
}

/// Opens the plan of `regeneration` (the runs `runs` of `scene` with `code`: 0..N, or n..N
/// when it extends a stored reference of runs 0..n) if there is one that matches exactly,
/// else writes a new one (replacing a mismatching plan only with `force`). Holding
/// `regeneration` means holding the reference's lock.
pub fn prepare_plan(
    regeneration: &Regeneration,
    scene: &ValidScene,
    code: Code,
    runs: std::ops::Range<u64>,
    force: bool,
) -> Result<(Plan, PlanStart), ReferenceError> {
    let dir = plan_dir(regeneration.dir());
    let origin = PlanOrigin {
        scene: scene.name.clone(),
        code,
        runs: runs.end,
        git_commit: git_state().0,
        inputs_sha256: inputs_sha256(scene, code, runs.end)?,
        extends: (runs.start > 0).then_some(runs.start),
    };
    let planned = runs.end - runs.start;
    // A plan linked elsewhere would have its chunks written wherever it points.
    crate::files::refuse_link(&dir).map_err(ReferenceError::io(&dir))?;
    let exists = dir.symlink_metadata().is_ok();
    let mut replaced = None;
    if exists {
        match mismatch(&dir, scene, &origin, planned) {
            Ok(plan) => {
                let done = jobs::status(&plan)
                    .iter()
                    .filter(|s| matches!(s.state, jobs::ChunkState::Done))
                    .count();
                return Ok((plan, PlanStart::Resumed { done }));
            }
            Err(why) if force => {
                std::fs::remove_dir_all(&dir).map_err(ReferenceError::io(&dir))?;
                replaced = Some(why);
            }
            Err(why) => return Err(ReferenceError::PlanMismatch { dir, why }),
        }
    }
    // Written beside and renamed into place, so a plan directory is complete or absent; only
    // the lock's holder writes here, so a leftover partial one is a dead writer's.
    let partial = dir.with_file_name(format!(
        "{}.partial",
        dir.file_name().unwrap_or_default().to_string_lossy()
    ));
    if partial.symlink_metadata().is_ok() {
        std::fs::remove_dir_all(&partial).map_err(ReferenceError::io(&partial))?;
    }
    Plan::create_runs(&partial, scene, &[code], runs)?;
    let path = partial.join("reference.json");
    crate::output::write_json_atomic(&path, &origin).map_err(ReferenceError::io(&path))?;
    std::fs::rename(&partial, &dir).map_err(ReferenceError::io(&dir))?;
    let plan = Plan::open(&dir)?;
    Ok((
        plan,
        match replaced {
            None => PlanStart::Created,
            Some(why) => PlanStart::Replaced { why },
        },
    ))
}

/// The plan in `dir` if it is exactly the one `origin` asks for, else what differs.
fn mismatch(dir: &Path, scene: &Scene, origin: &PlanOrigin, planned: u64) -> Result<Plan, String> {
    let plan = Plan::open(dir).map_err(|e| format!("it cannot be resumed: {e}"))?;
    let sha = scene.hash_hex();
    let theirs = plan.scene();
    let mut why = Vec::new();
    if theirs.hash_hex() != sha {
        why.push(format!(
            "scene {} sha256 {} (settle {} s, transient {} s, sample {} s), not {} sha256 {sha} \
             (settle {} s, transient {} s, sample {} s)",
            theirs.name,
            theirs.hash_hex(),
            theirs.time.settle,
            theirs.time.transient,
            theirs.time.sample,
            scene.name,
            scene.time.settle,
            scene.time.transient,
            scene.time.sample
        ));
    }
    if plan.codes() != [origin.code] {
        let codes: Vec<&str> = plan.codes().iter().map(|c| c.name()).collect();
        why.push(format!(
            "code {}, not {}",
            codes.join(","),
            origin.code.name()
        ));
    }
    if plan.chunks().len() as u64 != planned {
        why.push(format!("{} runs, not {planned}", plan.chunks().len()));
    }
    let path = dir.join("reference.json");
    let recorded: Result<PlanOrigin, String> =
        crate::files::read_bounded(&path, MAX_ORIGIN_BYTES, "a plan's reference.json")
            .map_err(|e| e.to_string())
            .and_then(|b| serde_json::from_slice(&b).map_err(|e| e.to_string()));
    match recorded {
        Err(e) => why.push(format!(
            "{}: {e} (not a plan of `reference regenerate`)",
            path.display()
        )),
        Ok(recorded) => {
            // An external code's chunks are determined by its generated inputs (compared
            // next) and its version, not by the commit of bilayer that drove it, so its plan
            // resumes across commits (chunks are committed to carry a YADE regeneration over
            // several sittings); native chunks are made by this commit's engine.
            let commit_matters = origin.inputs_sha256.is_none();
            if commit_matters && recorded.git_commit != origin.git_commit {
                why.push(format!(
                    "made at git commit {}, this is {}",
                    recorded.git_commit.as_deref().unwrap_or("(none)"),
                    origin.git_commit.as_deref().unwrap_or("(none)")
                ));
            }
            if recorded.inputs_sha256 != origin.inputs_sha256 {
                why.push(format!(
                    "generated inputs sha256 {}, now {}",
                    recorded.inputs_sha256.as_deref().unwrap_or("none"),
                    origin.inputs_sha256.as_deref().unwrap_or("none")
                ));
            }
            let comparable = PlanOrigin {
                git_commit: if commit_matters {
                    recorded.git_commit.clone()
                } else {
                    origin.git_commit.clone()
                },
                ..recorded.clone()
            };
            if why.is_empty() && comparable != *origin {
                why.push(format!(
                    "its reference.json records {recorded:?}, this regeneration is {origin:?}"
                ));
            }
        }
    }
    if why.is_empty() {
        Ok(plan)
    } else {
        Err(why.join("; "))
    }
}

/// Merges the done chunks of `plan` (every one of `code` must be done), onto the stored
/// runs it extends if `earlier` is given, into the reference [`super::generate`] would make
/// of the same runs; `wall_seconds` (s) is this regeneration's wall time (an extension
/// records the earlier reference's added to it).
pub fn generated_from_plan(
    plan: &Plan,
    code: Code,
    wall_seconds: f64,
    earlier: Option<Earlier>,
) -> Result<Generated, ReferenceError> {
    let (base, extension) = match earlier {
        Some(e) => (Some((e.recorder, e.records)), Some(e.extension)),
        None => (None, None),
    };
    let (recorder, ensemble) = jobs::merge_exact_onto(plan, code, base)?;
    let runs = ensemble.runs.len() as u64;
    let inputs = inputs_sha256(plan.scene(), code, runs)?;
    let earlier_wall = extension.as_ref().map_or(0.0, |e| e.wall_seconds);
    let mut provenance =
        provenance_of(plan.scene(), &ensemble, inputs, wall_seconds + earlier_wall);
    provenance.plan_id = Some(plan.id().to_string());
    provenance.plan_chunks = Some(plan.chunks().len() as u64);
    provenance.extends = extension;
    Ok(Generated {
        ensemble,
        provenance,
        recorder: Some(recorder.state()),
    })
}

/// Removes the plan of a stored regeneration (call it under the lock, via
/// [`Regeneration::store_then`]).
pub fn remove_plan(plan: &Plan) -> Result<(), ReferenceError> {
    std::fs::remove_dir_all(plan.dir()).map_err(ReferenceError::io(plan.dir()))
}
