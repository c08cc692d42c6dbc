//! Writing a reference so that an interrupted regeneration loses nothing, and reading it back.
//!
//! All files of one reference are written to `<scene>/.<code>.new-<pid>` beside the target,
//! then the old directory is renamed to `.<code>.old-<pid>`, the new one into place, and the
//! old one removed. A crash leaves either the complete old set (at `<code>` or, between the two
//! renames, at `.<code>.old-<pid>`, which the next [`store`] moves back before it starts) or
//! the complete new set.

use super::{Generated, Provenance, ReferenceError};
use crate::compare::{camera_estimates_from_json, GroupEstimate};
use crate::ensemble::Code;
use crate::output::write_json;
use std::path::{Path, PathBuf};

/// A reference read from disk.
#[derive(Debug, Clone)]
pub struct Stored {
    /// The directory it was read from.
    pub dir: PathBuf,
    /// How it was made.
    pub provenance: Provenance,
    /// Its camera groups.
    pub estimates: Vec<GroupEstimate>,
}

/// `root/<scene>/<code>`.
pub fn reference_dir(root: &Path, scene: &str, code: Code) -> PathBuf {
    root.join(scene).join(code.name())
}

/// Stores `generated` under `root`, replacing an existing reference of the same scene hash
/// (or of any scene with `force`).
pub fn store(root: &Path, generated: &Generated, force: bool) -> Result<PathBuf, ReferenceError> {
    let p = &generated.provenance;
    let code = generated.ensemble.code;
    let dir = reference_dir(root, &p.scene, code);
    let parent = dir
        .parent()
        .expect("reference_dir has a parent")
        .to_path_buf();
    std::fs::create_dir_all(&parent).map_err(ReferenceError::io(&parent))?;
    recover_interrupted(&parent, code.name(), &dir)?;
    ensure_replaceable(&dir, &p.scene_sha256, force)?;
    let pid = std::process::id();
    let fresh = parent.join(format!(".{}.new-{pid}", code.name()));
    write_all(&fresh, generated)?;
    swap_in(
        &fresh,
        &dir,
        &parent.join(format!(".{}.old-{pid}", code.name())),
    )?;
    Ok(dir)
}

/// Refuses (unless `force`) when `dir` holds a reference made from a scene other than the one
/// hashing to `scene_sha256`; call it before a long regeneration as well as when storing.
pub fn ensure_replaceable(
    dir: &Path,
    scene_sha256: &str,
    force: bool,
) -> Result<(), ReferenceError> {
    match read_provenance(dir)? {
        Some(old) if old.scene_sha256 != scene_sha256 && !force => {
            Err(ReferenceError::SceneChanged {
                dir: dir.to_path_buf(),
                stored: old.scene_sha256,
                current: scene_sha256.to_string(),
            })
        }
        _ => Ok(()),
    }
}

/// Reads the reference in `dir`.
pub fn load(dir: &Path) -> Result<Stored, ReferenceError> {
    let provenance = read_provenance(dir)?.ok_or_else(|| ReferenceError::Io {
        path: dir.join("provenance.json"),
        source: std::io::Error::new(std::io::ErrorKind::NotFound, "no stored reference here"),
    })?;
    let path = dir.join("summary.json");
    let text = std::fs::read_to_string(&path).map_err(ReferenceError::io(&path))?;
    let estimates = camera_estimates_from_json(&text).map_err(|e| ReferenceError::Format {
        path,
        message: e.to_string(),
    })?;
    Ok(Stored {
        dir: dir.to_path_buf(),
        provenance,
        estimates,
    })
}

fn read_provenance(dir: &Path) -> Result<Option<Provenance>, ReferenceError> {
    let path = dir.join("provenance.json");
    let text = match std::fs::read_to_string(&path) {
        Ok(t) => t,
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => return Ok(None),
        Err(e) => return Err(ReferenceError::io(&path)(e)),
    };
    serde_json::from_str(&text)
        .map(Some)
        .map_err(|e| ReferenceError::Format {
            path,
            message: e.to_string(),
        })
}

fn write_all(fresh: &Path, generated: &Generated) -> Result<(), ReferenceError> {
    if fresh.exists() {
        std::fs::remove_dir_all(fresh).map_err(ReferenceError::io(fresh))?;
    }
    std::fs::create_dir_all(fresh).map_err(ReferenceError::io(fresh))?;
    crate::stats::write_outputs(&generated.ensemble.summary, fresh)
        .map_err(ReferenceError::io(fresh))?;
    let path = fresh.join("provenance.json");
    write_json(&path, &generated.provenance).map_err(|e| ReferenceError::Io {
        path,
        source: std::io::Error::other(e.to_string()),
    })
}

fn swap_in(fresh: &Path, dir: &Path, old: &Path) -> Result<(), ReferenceError> {
    let had_old = dir.exists();
    if had_old {
        std::fs::rename(dir, old).map_err(ReferenceError::io(dir))?;
    }
    std::fs::rename(fresh, dir).map_err(ReferenceError::io(dir))?;
    if had_old {
        std::fs::remove_dir_all(old).map_err(ReferenceError::io(old))?;
    }
    Ok(())
}

/// After a crash between the two renames of [`swap_in`] the target is missing and the
/// complete old set is at `.<code>.old-*`: move it back. Leftover `.new-*` and `.old-*`
/// directories beside a present target are incomplete or superseded, and are removed.
fn recover_interrupted(parent: &Path, code: &str, dir: &Path) -> Result<(), ReferenceError> {
    let entries = std::fs::read_dir(parent).map_err(ReferenceError::io(parent))?;
    for entry in entries.flatten() {
        let name = entry.file_name().to_string_lossy().to_string();
        let path = entry.path();
        if name.starts_with(&format!(".{code}.old-")) && !dir.exists() {
            std::fs::rename(&path, dir).map_err(ReferenceError::io(&path))?;
        } else if name.starts_with(&format!(".{code}.new-"))
            || name.starts_with(&format!(".{code}.old-"))
        {
            std::fs::remove_dir_all(&path).map_err(ReferenceError::io(&path))?;
        }
    }
    Ok(())
}
