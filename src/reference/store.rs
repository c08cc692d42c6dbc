//! Writing a reference so that an interrupted or concurrent regeneration loses nothing, and
//! reading it back.
//!
//! A regeneration locks `<scene>/<code>` (`<scene>/.<code>.lock`, with the owner's process id)
//! from before its long run until the new set is in place, so a second regeneration of the same
//! reference refuses, naming the first one's process id. All files are written to
//! `<scene>/.<code>.new-<pid>` beside the target, then swapped in as a whole
//! ([`crate::output::StagedDir`]): a crash leaves the complete old set (at `<code>` or, between
//! the two renames, at `.<code>.old-<pid>`, which the next regeneration moves back) or the
//! complete new set. Temporaries are cleaned up only when their owner is no longer running.
//! `provenance.json`, written with the set, marks a reference complete.

use super::provenance::MAX_PROVENANCE_BYTES;
use super::{Generated, Provenance, ReferenceError};
use crate::codes::Code;
use crate::compare::{camera_estimates, GroupEstimate};
use crate::output::{join_name, write_json_atomic, StagedDir, WhenLocked, Written};
use crate::scene::Scene;
use crate::stats::{
    check_summary_json, recorder_json_bound, summary_json_bound, Recorder, RecorderState, Summary,
};
use crate::valid::ValidScene;
use std::path::{Path, PathBuf};

/// The merged accumulators of a reference (every f64 as its bit pattern): what its
/// statistics files are finished from.
pub const RECORDER_FILE: &str = "recorder.json";

/// Every file bilayer writes into a reference directory (`recorder.json` only for a reference
/// merged from a plan or rederived); anything else there is the user's, carried over when the
/// reference is replaced ([`crate::output::StagedDir`]).
pub const REFERENCE_FILES: [&str; 5] = [
    "summary.json",
    "stats.csv",
    "pdf.csv",
    RECORDER_FILE,
    "provenance.json",
];

/// What bilayer writes into a reference directory, for [`StagedDir`].
const REFERENCE_WRITTEN: Written = Written {
    files: &REFERENCE_FILES,
    subdir: None,
};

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

/// `root/<scene>/<code>`; refuses a scene name that is not one plain path component.
pub fn reference_dir(root: &Path, scene: &str, code: Code) -> Result<PathBuf, ReferenceError> {
    Ok(join_name(&join_name(root, scene)?, code.name())?)
}

/// A locked reference directory, checked replaceable, waiting for its new set.
#[derive(Debug)]
pub struct Regeneration {
    staged: StagedDir,
    scene_sha256: String,
    code: Code,
}

impl Regeneration {
    /// Locks `root/<scene>/<code>` (refusing with the owner's process id, or waiting, if
    /// another regeneration holds it) and checks (unless `force`) that what is there may be
    /// replaced by a reference of the scene hashing to `scene_sha256` (see
    /// [`ensure_replaceable`]); call it before the long run.
    pub fn begin(
        root: &Path,
        scene: &str,
        scene_sha256: &str,
        code: Code,
        force: bool,
        when_locked: WhenLocked,
    ) -> Result<Regeneration, ReferenceError> {
        let dir = reference_dir(root, scene, code)?;
        let staged = StagedDir::begin(&dir, when_locked, REFERENCE_WRITTEN)?;
        ensure_replaceable(&dir, code, scene_sha256, force)?;
        Ok(Regeneration {
            staged,
            scene_sha256: scene_sha256.to_string(),
            code,
        })
    }

    /// The reference directory.
    pub fn dir(&self) -> &Path {
        self.staged.target()
    }

    /// The process id of a dead regeneration whose stale lock was taken over, if any.
    pub fn took_over_from(&self) -> Option<u32> {
        self.staged.took_over_from()
    }

    /// Writes `generated` (of the scene and code this regeneration was begun for) and swaps
    /// it in; returns the reference directory.
    pub fn store(self, generated: &Generated) -> Result<PathBuf, ReferenceError> {
        self.store_then(generated, || Ok(()))
    }

    /// [`Regeneration::store`], then `then()` before the lock is released (the plan of the
    /// regeneration is removed there, so that no other regeneration sees it half removed).
    pub fn store_then(
        self,
        generated: &Generated,
        then: impl FnOnce() -> Result<(), ReferenceError>,
    ) -> Result<PathBuf, ReferenceError> {
        assert!(
            generated.provenance.scene_sha256 == self.scene_sha256
                && generated.ensemble.code == self.code,
            "a regeneration begun for scene {} with {} was given scene {} with {}",
            self.scene_sha256,
            self.code.name(),
            generated.provenance.scene_sha256,
            generated.ensemble.code.name()
        );
        write_all(self.staged.path(), generated)?;
        let (dir, after) = self.staged.commit_then(|_| then())?;
        after?;
        Ok(dir)
    }
}

/// Stores `generated` under `root`, replacing an existing reference of the same code and scene
/// hash (or anything with `force`): [`Regeneration::begin`] then [`Regeneration::store`].
pub fn store(root: &Path, generated: &Generated, force: bool) -> Result<PathBuf, ReferenceError> {
    let p = &generated.provenance;
    Regeneration::begin(
        root,
        &p.scene,
        &p.scene_sha256,
        generated.ensemble.code,
        force,
        WhenLocked::Refuse,
    )?
    .store(generated)
}

/// Refuses (unless `force`) to replace `dir` by a reference of `code` made from the scene
/// hashing to `scene_sha256` when it holds a reference of another scene or code, or is not
/// a bilayer reference at all (anything but an empty directory without `provenance.json`).
pub fn ensure_replaceable(
    dir: &Path,
    code: Code,
    scene_sha256: &str,
    force: bool,
) -> Result<(), ReferenceError> {
    if force {
        return Ok(());
    }
    let not_a_reference = |reason: String| ReferenceError::NotAReference {
        dir: dir.to_path_buf(),
        reason,
    };
    match std::fs::symlink_metadata(dir) {
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => return Ok(()),
        Err(e) => return Err(ReferenceError::io(dir)(e)),
        Ok(m) if !m.is_dir() => return Err(not_a_reference("it is not a directory".into())),
        Ok(_) => {}
    }
    match read_provenance(dir)? {
        None => {
            let mut entries = std::fs::read_dir(dir).map_err(ReferenceError::io(dir))?;
            match entries.next() {
                None => Ok(()),
                Some(_) => Err(not_a_reference("it has no provenance.json".into())),
            }
        }
        Some(old) if old.code != code.name() => Err(not_a_reference(format!(
            "its provenance.json is of code {}, not {}",
            old.code,
            code.name()
        ))),
        Some(old) if old.scene_sha256 != scene_sha256 => Err(ReferenceError::SceneChanged {
            dir: dir.to_path_buf(),
            stored: old.scene_sha256,
            current: scene_sha256.to_string(),
        }),
        Some(_) => Ok(()),
    }
}

/// Reads the reference in `dir`: its provenance, and its camera groups from the statistics
/// finished from its accumulators and checked against its summary.json
/// ([`verified_summary`]).
pub fn load(dir: &Path) -> Result<Stored, ReferenceError> {
    let provenance = read_provenance(dir)?.ok_or_else(|| ReferenceError::Io {
        path: dir.join("provenance.json"),
        cause: std::io::Error::new(std::io::ErrorKind::NotFound, "no stored reference here"),
    })?;
    let summary = verified_summary(dir, &provenance)?;
    Ok(Stored {
        dir: dir.to_path_buf(),
        estimates: camera_estimates(&summary),
        provenance,
    })
}

/// The statistics of the stored reference in `dir`, made as `provenance` records: finished
/// from its `recorder.json` (the exact accumulators) by the code that wrote its summary.json,
/// and refused, naming the file, unless summary.json holds the same values
/// ([`crate::stats::check_summary_json`]). What is shown and compared is therefore what the
/// accumulators give, and an edited summary.json is an error rather than a result.
pub fn verified_summary(dir: &Path, provenance: &Provenance) -> Result<Summary, ReferenceError> {
    let scene = ValidScene::from_toml_str(
        &provenance.scene_toml,
        &format!("{} (scene_toml)", dir.join("provenance.json").display()),
    )?;
    let recorder = read_recorder(dir, &scene, provenance.runs)?;
    let derived = recorder.finish();
    let path = dir.join("summary.json");
    let bound = summary_json_bound(Recorder::group_count(&scene), provenance.runs);
    let text = crate::files::read_text_bounded(&path, bound, "a reference's summary.json")
        .map_err(ReferenceError::io(&path))?;
    check_summary_json(&derived, &text)
        .map_err(|message| ReferenceError::Format { path, message })?;
    Ok(derived)
}

/// The merged accumulators of the reference in `dir` (`recorder.json`) for `scene`, holding
/// `runs` runs: read within the size the scene's groups and the runs imply, and refused,
/// naming the file, when missing (a reference stored before references kept them), not of
/// the scene, of another number of runs, or not counts bilayer can have recorded.
pub(super) fn read_recorder(
    dir: &Path,
    scene: &Scene,
    runs: u64,
) -> Result<Recorder, ReferenceError> {
    let path = dir.join(RECORDER_FILE);
    let format = |message: String| ReferenceError::Format {
        path: path.clone(),
        message,
    };
    let bound = recorder_json_bound(Recorder::group_count(scene), runs);
    let bytes = match crate::files::read_bounded(&path, bound, "a reference's recorder.json") {
        Ok(b) => b,
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => {
            return Err(format(
                "missing: this reference was stored before references kept their \
                 accumulators; regenerate it (`bilayer reference regenerate`)"
                    .into(),
            ))
        }
        Err(e) => return Err(ReferenceError::io(&path)(e)),
    };
    let state: RecorderState = serde_json::from_slice(&bytes).map_err(|e| format(e.to_string()))?;
    let recorder = Recorder::restore(scene, state)
        .map_err(|e| format(format!("does not fit the scene: {e}")))?;
    if recorder.runs() != runs {
        return Err(format(format!(
            "holds {} run(s), provenance.json records {runs}",
            recorder.runs()
        )));
    }
    Ok(recorder)
}

pub(super) fn read_provenance(dir: &Path) -> Result<Option<Provenance>, ReferenceError> {
    let path = dir.join("provenance.json");
    let text =
        match crate::files::read_text_bounded(&path, MAX_PROVENANCE_BYTES, "a provenance.json") {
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
    crate::output::write_statistics(&generated.ensemble.summary, fresh)
        .map_err(ReferenceError::io(fresh))?;
    if let Some(state) = &generated.recorder {
        let path = fresh.join(RECORDER_FILE);
        let bytes = serde_json::to_vec(state).map_err(|e| ReferenceError::Io {
            path: path.clone(),
            cause: std::io::Error::other(e),
        })?;
        crate::output::write_atomic(&path, &bytes).map_err(ReferenceError::io(&path))?;
    }
    let path = fresh.join("provenance.json");
    write_json_atomic(&path, &generated.provenance).map_err(ReferenceError::io(&path))
}
