//! Reading one result directory of `bilayer run`: `summary.json`, `run.json` and `scene.toml`.
//! Only a directory whose run.json is marked `"status": "complete"` is read: `bilayer run`
//! swaps its directory in as a whole when every file is written, so a directory without the
//! marker (an older bilayer, a hand-made or killed run) may hold files cut short or from
//! different runs.

use super::error::ReportError;
use crate::output::{join_name, Completeness};
use crate::scene::Scene;
use crate::stats::Summary;
use serde::Deserialize;
use std::path::{Path, PathBuf};

/// The provenance record `run.json` of a result directory.
#[derive(Debug, Clone, PartialEq, Deserialize)]
pub struct RunInfo {
    /// bilayer's version (Cargo package version).
    pub bilayer_version: String,
    /// The code that ran: native, liggghts or yade.
    pub code: String,
    /// Scene name.
    pub scene: String,
    /// SHA-256 of the scene's canonical TOML.
    pub scene_sha256: String,
    /// One record per run of the ensemble, in run order.
    pub runs: Vec<RunEntry>,
    /// Time step (s).
    pub dt_s: f64,
    /// Interval between camera frames (s).
    pub frame_interval_s: f64,
    /// Settling phase (s).
    pub settle_s: f64,
    /// Transient discarded after settling (s).
    pub transient_s: f64,
    /// Recorded (sample) duration (s).
    pub sample_s: f64,
    /// Wall time of the whole `bilayer run` (s).
    pub wall_seconds: f64,
}

/// One run's record in `run.json`.
#[derive(Debug, Clone, PartialEq, Deserialize)]
pub struct RunEntry {
    /// Seed stream.
    pub run: u64,
    /// Code version (LIGGGHTS, YADE) or native engine specialisation.
    pub detail: String,
    /// Steps in all phases.
    pub steps: u64,
    /// Frames recorded.
    pub frames: u64,
    /// Wall time of the step loop (s).
    pub wall_seconds: f64,
}

/// Everything a report needs from one result directory.
#[derive(Debug, Clone, PartialEq)]
pub struct ResultDir {
    /// The directory as given.
    pub path: PathBuf,
    /// Its statistics.
    pub summary: Summary,
    /// Its provenance.
    pub run: RunInfo,
    /// The scene that ran.
    pub scene: Scene,
    /// The scene file's text, as written by the run.
    pub scene_toml: String,
}

impl ResultDir {
    /// Reads `summary.json`, `run.json` and `scene.toml` from `dir`.
    pub fn load(dir: &Path) -> Result<ResultDir, ReportError> {
        if !dir.is_dir() {
            return Err(ReportError::NoDirectory {
                path: dir.to_path_buf(),
            });
        }
        let run_path = dir.join("run.json");
        let run_json: serde_json::Value = serde_json::from_str(&read(&run_path)?)
            .map_err(|e| malformed(&run_path, "provenance record", e.to_string()))?;
        ensure_complete(dir, &run_json)?;
        let run: RunInfo = serde_json::from_value(run_json)
            .map_err(|e| malformed(&run_path, "provenance record", e.to_string()))?;
        let summary_path = dir.join("summary.json");
        let summary = serde_json::from_str(&read(&summary_path)?)
            .map_err(|e| malformed(&summary_path, "statistics summary", e.to_string()))?;
        let scene_path = dir.join("scene.toml");
        let scene_toml = read(&scene_path)?;
        let scene = Scene::from_toml_str(&scene_toml, &scene_path.display().to_string())
            .map_err(|e| malformed(&scene_path, "scene", e.to_string()))?;
        // The scene names become file names (figures) and paths (committed inputs).
        join_name(dir, &run.scene)?;
        join_name(dir, &scene.name)?;
        Ok(ResultDir {
            path: dir.to_path_buf(),
            summary,
            run,
            scene,
            scene_toml,
        })
    }

    /// Whether scene.toml is the scene run.json names (same SHA-256).
    pub fn scene_matches_record(&self) -> bool {
        self.scene.hash_hex() == self.run.scene_sha256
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

fn read(path: &Path) -> Result<String, ReportError> {
    std::fs::read_to_string(path).map_err(|source| match source.kind() {
        std::io::ErrorKind::NotFound => ReportError::Missing {
            path: path.to_path_buf(),
        },
        _ => ReportError::Unreadable {
            path: path.to_path_buf(),
            source,
        },
    })
}

fn malformed(path: &Path, what: &'static str, message: String) -> ReportError {
    ReportError::Malformed {
        path: path.to_path_buf(),
        what,
        message,
    }
}
