//! Reading one result directory: the output of `bilayer run` (`summary.json`, `run.json`,
//! `scene.toml`) or a stored reference (`provenance.json`, `summary.json`; the scene is the
//! TOML the provenance records).
//!
//! A run directory is read only when its run.json is marked `"status": "complete"`:
//! `bilayer run` swaps its directory in as a whole when every file is written, so a directory
//! without the marker (an older bilayer, a hand-made or killed run) may hold files cut short or
//! from different runs. A reference is complete when it has provenance.json (written with the
//! set, see [`crate::reference`]). A reference's errors are quoted again from its stored
//! blocking curves and per-run values by today's rules ([`crate::stats::errors_and_quote`]), as
//! the comparison module does, so every table and figure shows the errors that are judged.

use super::error::ReportError;
use crate::output::{join_name, Completeness};
use crate::reference::{Provenance, MAX_PROVENANCE_BYTES};
use crate::scene::Scene;
use crate::stats::integrity::implausible_summary;
use crate::stats::{summary_json_bound, Recorder, Summary};
use crate::valid::ValidScene;
use crate::valid::MAX_SCENE_BYTES;
use serde::Deserialize;
use std::path::{Path, PathBuf};

/// What kind of directory a result was read from.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Origin {
    /// An output directory of `bilayer run` (or `bilayer jobs merge`): run.json.
    Run,
    /// A stored reference (`reference/<scene>/<code>/`): provenance.json.
    Reference,
}

/// Everything a report needs from one result directory.
#[derive(Debug, Clone, PartialEq)]
pub struct ResultDir {
    /// The directory as given.
    pub path: PathBuf,
    /// Run output or stored reference.
    pub origin: Origin,
    /// Its statistics.
    pub summary: Summary,
    /// Its provenance (run.json or provenance.json).
    pub run: Provenance,
    /// The scene that ran.
    pub scene: ValidScene,
    /// The scene file's text, as written by the run (scene.toml) or recorded in provenance.json.
    pub scene_toml: String,
}

impl ResultDir {
    /// Reads a result directory: a stored reference if `dir` holds provenance.json, else the
    /// output of `bilayer run` (summary.json, run.json and scene.toml).
    pub fn load(dir: &Path) -> Result<ResultDir, ReportError> {
        if !dir.is_dir() {
            return Err(ReportError::NoDirectory {
                path: dir.to_path_buf(),
            });
        }
        // Whatever is there (a link to a device, a FIFO) makes it a reference, refused below
        // naming provenance.json, rather than a run directory missing its run.json.
        if dir.join("provenance.json").symlink_metadata().is_ok() {
            return ResultDir::load_reference(dir);
        }
        let run_path = dir.join("run.json");
        let run_json: serde_json::Value =
            serde_json::from_str(&read(&run_path, MAX_PROVENANCE_BYTES)?)
                .map_err(|e| malformed(&run_path, "provenance record", e.to_string()))?;
        ensure_complete(dir, &run_json)?;
        let run: Provenance = serde_json::from_value(run_json)
            .map_err(|e| malformed(&run_path, "provenance record", e.to_string()))?;
        let scene_path = dir.join("scene.toml");
        let scene_toml = read(&scene_path, MAX_SCENE_BYTES)?;
        let scene = ValidScene::from_toml_str(&scene_toml, &scene_path.display().to_string())
            .map_err(|e| malformed(&scene_path, "scene", e.to_string()))?;
        let summary = read_run_summary(dir, &scene, run.runs)?;
        ResultDir::checked(dir, Origin::Run, summary, run, scene, scene_toml)
    }

    /// Reads a stored reference: provenance.json (its scene TOML included) and the statistics
    /// finished from its recorder.json, which its summary.json must match
    /// ([`crate::reference::verified_summary`]): errors are quoted by today's rules.
    pub fn load_reference(dir: &Path) -> Result<ResultDir, ReportError> {
        let path = dir.join("provenance.json");
        let run: Provenance = serde_json::from_str(&read(&path, MAX_PROVENANCE_BYTES)?)
            .map_err(|e| malformed(&path, "reference provenance", e.to_string()))?;
        let scene =
            ValidScene::from_toml_str(&run.scene_toml, &format!("{} (scene_toml)", path.display()))
                .map_err(|e| malformed(&path, "scene_toml", e.to_string()))?;
        let summary = crate::reference::verified_summary(dir, &run)?;
        let scene_toml = run.scene_toml.clone();
        ResultDir::checked(dir, Origin::Reference, summary, run, scene, scene_toml)
    }

    fn checked(
        dir: &Path,
        origin: Origin,
        summary: Summary,
        run: Provenance,
        scene: ValidScene,
        scene_toml: String,
    ) -> Result<ResultDir, ReportError> {
        // The scene names become file names (figures) and paths (committed inputs).
        join_name(dir, &run.scene)?;
        join_name(dir, &scene.name)?;
        Ok(ResultDir {
            path: dir.to_path_buf(),
            origin,
            summary,
            run,
            scene,
            scene_toml,
        })
    }

    /// Whether the scene is the one the provenance names (same SHA-256).
    pub fn scene_matches_record(&self) -> bool {
        self.scene.hash_hex() == self.run.scene_sha256
    }
}

/// summary.json of the run directory `dir` of `scene` with `runs` runs, read within the size
/// they imply and refused when a value is one bilayer cannot have written
/// ([`crate::stats::integrity::implausible_summary`]).
fn read_run_summary(dir: &Path, scene: &Scene, runs: u64) -> Result<Summary, ReportError> {
    let path = dir.join("summary.json");
    let bound = summary_json_bound(Recorder::group_count(scene), runs);
    let summary: Summary = serde_json::from_str(&read(&path, bound)?)
        .map_err(|e| malformed(&path, "statistics summary", e.to_string()))?;
    match implausible_summary(&summary) {
        Some(why) => Err(malformed(&path, "statistics summary", why)),
        None => Ok(summary),
    }
}

/// Refuses `run_json` unless it carries `"status": "complete"`.
fn ensure_complete(dir: &Path, run_json: &serde_json::Value) -> Result<(), ReportError> {
    let incomplete = |reason: String| ReportError::Incomplete {
        dir: dir.to_path_buf(),
        reason,
    };
    if run_json.get("status").is_none() {
        return Err(incomplete(
            "run.json has no completeness marker \"status\": written by a bilayer older than \
             the marker, or not by `bilayer run`"
                .to_string(),
        ));
    }
    match Completeness::deserialize(run_json) {
        Ok(Completeness::Complete) => Ok(()),
        Ok(Completeness::Partial { reason }) => Err(incomplete(format!(
            "run.json says \"status\": \"partial\": {reason}"
        ))),
        Err(e) => Err(incomplete(format!(
            "run.json has an unknown completeness marker: {e}"
        ))),
    }
}

/// The text of `path`, a regular file of at most `limit` bytes.
fn read(path: &Path, limit: u64) -> Result<String, ReportError> {
    crate::files::read_text_bounded(path, limit, "this file of a result directory").map_err(
        |source| match source.kind() {
            std::io::ErrorKind::NotFound => ReportError::Missing {
                path: path.to_path_buf(),
            },
            _ => ReportError::Unreadable {
                path: path.to_path_buf(),
                cause: source,
            },
        },
    )
}

fn malformed(path: &Path, what: &'static str, message: String) -> ReportError {
    ReportError::Malformed {
        path: path.to_path_buf(),
        what,
        message,
    }
}
