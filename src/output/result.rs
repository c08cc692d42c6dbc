//! The result directory of `bilayer run`: written as a whole through a [`StagedDir`], marked
//! complete in `run.json`, never written into a stored reference or over files it did not
//! write.

use super::{write_json, OutputError, StagedDir, WhenLocked};
use serde::{Deserialize, Serialize};
use std::path::{Path, PathBuf};

/// Every file `bilayer run` writes into its result directory (besides the directory
/// [`super::TRAJECTORY_VTU_DIR`] of `frame_NNNNNN.vtu` files).
pub const RESULT_FILES: [&str; 8] = [
    "stats.csv",
    "pdf.csv",
    "summary.json",
    "run.json",
    "scene.toml",
    super::TRAJECTORY_CSV,
    super::TRAJECTORY_LAMMPS,
    super::TRAJECTORY_PVD,
];

/// What `bilayer run` writes into its result directory, for [`StagedDir`]: [`RESULT_FILES`]
/// and the frames of [`super::TRAJECTORY_VTU_DIR`].
pub const RESULT_WRITTEN: super::Written = super::Written {
    files: &RESULT_FILES,
    subdir: Some((super::TRAJECTORY_VTU_DIR, super::is_vtu_frame_name)),
};

/// The completeness marker of `run.json`: `"status": "complete"`, or `"status": "partial"`
/// with a `"reason"`.
#[derive(Debug, Clone, PartialEq, Eq, Serialize, Deserialize)]
#[serde(tag = "status", rename_all = "lowercase")]
pub enum Completeness {
    /// Every file of the result was written.
    Complete,
    /// The directory is not (yet) a finished result.
    Partial {
        /// Why.
        reason: String,
    },
}

/// Refuses a target for `bilayer run` that is a stored reference, holds files `bilayer run`
/// does not write, or is not a directory; an absent or empty target, or one with only result
/// files, may be replaced.
pub fn ensure_result_target(dir: &Path) -> Result<(), OutputError> {
    let meta = match std::fs::symlink_metadata(dir) {
        Ok(m) => m,
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => return Ok(()),
        Err(e) => return Err(OutputError::io(dir)(e)),
    };
    let not_a_directory = |what| OutputError::NotADirectory {
        dir: dir.to_path_buf(),
        what,
    };
    if meta.file_type().is_symlink() {
        return Err(not_a_directory("a symbolic link"));
    }
    if !meta.is_dir() {
        return Err(not_a_directory("a file"));
    }
    if dir.join("provenance.json").symlink_metadata().is_ok() {
        return Err(OutputError::StoredReference {
            dir: dir.to_path_buf(),
        });
    }
    let foreign = foreign_entries(dir)?;
    if foreign.is_empty() {
        Ok(())
    } else {
        Err(OutputError::NotAResult {
            dir: dir.to_path_buf(),
            foreign,
        })
    }
}

/// Entries of `dir` that are not regular files named in [`RESULT_FILES`] (or the VTK frame
/// directory holding only frame files), sorted.
fn foreign_entries(dir: &Path) -> Result<Vec<String>, OutputError> {
    let entries = std::fs::read_dir(dir).map_err(OutputError::io(dir))?;
    let mut foreign = Vec::new();
    for entry in entries {
        let entry = entry.map_err(OutputError::io(dir))?;
        let name = entry.file_name().to_string_lossy().into_owned();
        let kind = entry.file_type().ok();
        let is_file = kind.is_some_and(|t| t.is_file());
        let is_dir = kind.is_some_and(|t| t.is_dir());
        if is_dir && name == super::TRAJECTORY_VTU_DIR {
            let frames = dir.join(&name);
            let inner = std::fs::read_dir(&frames).map_err(OutputError::io(&frames))?;
            for entry in inner {
                let entry = entry.map_err(OutputError::io(&frames))?;
                let file = entry.file_name().to_string_lossy().into_owned();
                let is_file = entry.file_type().is_ok_and(|t| t.is_file());
                if !(is_file && super::is_vtu_frame_name(&file)) {
                    foreign.push(format!("{name}/{file}"));
                }
            }
        } else if !(is_file && RESULT_FILES.contains(&name.as_str())) {
            foreign.push(name);
        }
    }
    foreign.sort();
    Ok(foreign)
}

/// A result directory of `bilayer run` being written.
#[derive(Debug)]
pub struct RunOutput {
    staged: StagedDir,
}

impl RunOutput {
    /// Checks and locks `target` and starts its temporary directory, marked partial
    /// ("in progress") until [`RunOutput::commit`] (so that a directory left by a killed run
    /// says what it is).
    pub fn begin(target: &Path) -> Result<RunOutput, OutputError> {
        ensure_result_target(target)?;
        let staged = StagedDir::begin(target, WhenLocked::Refuse, RESULT_WRITTEN)?;
        // Again under the lock: another writer may have finished in between.
        ensure_result_target(target)?;
        let marker = Completeness::Partial {
            reason: format!(
                "bilayer run (pid {}) was writing this directory and did not finish",
                std::process::id()
            ),
        };
        let run_json = staged.path().join("run.json");
        super::write_json_atomic(&run_json, &marker).map_err(OutputError::io(&run_json))?;
        Ok(RunOutput { staged })
    }

    /// The temporary directory to write the files into.
    pub fn path(&self) -> &Path {
        self.staged.path()
    }

    /// The process id of a dead run whose stale lock was taken over, if any.
    pub fn took_over_from(&self) -> Option<u32> {
        self.staged.took_over_from()
    }

    /// Replaces the target by the finished directory (whose run.json the caller has
    /// rewritten as complete). If files that `bilayer run` does not write appeared in the
    /// target meanwhile, the target is left alone and the new result kept beside it.
    pub fn commit(self) -> Result<PathBuf, OutputError> {
        let target = self.staged.target().to_path_buf();
        match ensure_result_target(&target) {
            Ok(()) => self.staged.commit(),
            Err(OutputError::NotAResult { dir, foreign }) => Err(OutputError::KeptAside {
                dir,
                foreign,
                kept: self.staged.keep_aside()?,
            }),
            Err(OutputError::StoredReference { dir }) => Err(OutputError::KeptAside {
                dir,
                foreign: vec!["provenance.json".to_string()],
                kept: self.staged.keep_aside()?,
            }),
            Err(e) => Err(e),
        }
    }
}

/// What `run.json` records next to the statistics: the completeness marker, the provenance
/// record (the one [`crate::reference::Provenance`] a stored reference carries too) and
/// `extra`, the caller's own record (`bilayer run --target-error`: how it stopped; `bilayer
/// jobs merge`: the plan).
#[derive(Serialize)]
struct RunJson<'a, P: Serialize, T: Serialize> {
    /// `"status": "complete"` (the directory is swapped in only when every file is written).
    #[serde(flatten)]
    completeness: Completeness,
    #[serde(flatten)]
    provenance: &'a P,
    #[serde(flatten)]
    extra: Option<T>,
}

/// Writes the files of a `bilayer run` result into `out` (a staged directory): summary.json,
/// stats.csv, pdf.csv, scene.toml and run.json marked complete, with `provenance` and `extra`
/// flattened into run.json.
pub fn write_results<P: Serialize, T: Serialize>(
    scene: &crate::scene::Scene,
    summary: &crate::stats::Summary,
    provenance: &P,
    out: &Path,
    extra: Option<T>,
) -> anyhow::Result<()> {
    write_marked_results(
        scene,
        summary,
        provenance,
        out,
        extra,
        Completeness::Complete,
    )
}

/// [`write_results`] with run.json marked `completeness` (partial: an ensemble stopped by
/// SIGINT before all its runs, whose files hold the runs that finished).
pub fn write_marked_results<P: Serialize, T: Serialize>(
    scene: &crate::scene::Scene,
    summary: &crate::stats::Summary,
    provenance: &P,
    out: &Path,
    extra: Option<T>,
    completeness: Completeness,
) -> anyhow::Result<()> {
    crate::output::write_statistics(summary, out)
        .map_err(|e| anyhow::anyhow!("{}: {e}", out.display()))?;
    super::write_text(&out.join("scene.toml"), &scene.to_toml_string())?;
    write_json(
        &out.join("run.json"),
        &RunJson {
            completeness,
            provenance,
            extra,
        },
    )
}
