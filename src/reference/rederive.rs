//! Rewriting a reference's derived files (stats.csv, summary.json, pdf.csv) from its stored
//! accumulators (`recorder.json`), without rerunning anything: when the statistics or the
//! output format change, an hour of YADE need not be redone to show its data the new way.
//! The provenance is kept as it is (it describes how the data was made, which has not
//! changed); the swap is atomic and under the reference's lock, like a regeneration.

use super::store::{read_provenance, read_recorder};
use super::{Generated, ReferenceError, Regeneration};
use crate::codes::Code;
use crate::ensemble::Ensemble;
use crate::output::WhenLocked;
use crate::valid::ValidScene;
use std::path::{Path, PathBuf};

/// Rewrites the derived files of the reference in `dir` from its `recorder.json`; returns
/// the directory. Refuses a reference without one (made before references stored their
/// accumulators: regenerate it), one whose scene does not match its recorded hash, and
/// accumulators that do not fit the scene.
pub fn rederive(dir: &Path) -> Result<PathBuf, ReferenceError> {
    let format = |path: PathBuf, message: String| ReferenceError::Format { path, message };
    let provenance = read_provenance(dir)?.ok_or_else(|| {
        format(
            dir.join("provenance.json"),
            "missing: not a stored reference".into(),
        )
    })?;
    let scene = ValidScene::from_toml_str(&provenance.scene_toml, "provenance.json scene_toml")?;
    if scene.hash_hex() != provenance.scene_sha256 {
        return Err(format(
            dir.join("provenance.json"),
            format!(
                "scene_toml hashes to {}, not the recorded scene_sha256 {}",
                scene.hash_hex(),
                provenance.scene_sha256
            ),
        ));
    }
    let code = Code::ALL
        .into_iter()
        .find(|c| c.name() == provenance.code)
        .ok_or_else(|| {
            format(
                dir.join("provenance.json"),
                format!("unknown code `{}`", provenance.code),
            )
        })?;
    let recorder = read_recorder(dir, &scene, provenance.runs)?;
    let name = |p: Option<&Path>| {
        p.and_then(Path::file_name)
            .map(|n| n.to_string_lossy().into_owned())
    };
    if name(Some(dir)).as_deref() != Some(code.name())
        || name(dir.parent()).as_deref() != Some(provenance.scene.as_str())
    {
        return Err(format(
            dir.to_path_buf(),
            format!(
                "a reference of {} with {} lives in <root>/{}/{}, not here",
                provenance.scene,
                code.name(),
                provenance.scene,
                code.name()
            ),
        ));
    }
    let root = dir
        .parent()
        .and_then(Path::parent)
        .unwrap_or(Path::new("."));
    let regeneration = Regeneration::begin(
        root,
        &provenance.scene,
        &provenance.scene_sha256,
        code,
        false,
        WhenLocked::Refuse,
    )?;
    let generated = Generated {
        ensemble: Ensemble {
            code,
            summary: recorder.finish(),
            runs: Vec::new(),
        },
        recorder: Some(recorder.state()),
        provenance,
    };
    regeneration.store(&generated)
}
