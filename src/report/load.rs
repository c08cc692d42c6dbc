//! Reading one result directory of `bilayer run`: `summary.json`, `run.json` and `scene.toml`.

use super::error::ReportError;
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
        let summary_path = dir.join("summary.json");
        let summary = serde_json::from_str(&read(&summary_path)?)
            .map_err(|e| malformed(&summary_path, "statistics summary", e.to_string()))?;
        let run_path = dir.join("run.json");
        let run = serde_json::from_str(&read(&run_path)?)
            .map_err(|e| malformed(&run_path, "provenance record", e.to_string()))?;
        let scene_path = dir.join("scene.toml");
        let scene_toml = read(&scene_path)?;
        let scene = Scene::from_toml_str(&scene_toml, &scene_path.display().to_string())
            .map_err(|e| malformed(&scene_path, "scene", e.to_string()))?;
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
