//! Writing a whole directory of results so that it appears complete or not at all.
//!
//! The files go into `.<name>.new-<pid>` beside the target `<name>`, under the target's
//! [`DirLock`]; [`StagedDir::commit`] renames the old directory to `.<name>.old-<pid>`, the
//! new one into place, and removes the old one. A writer that dies leaves the old directory
//! complete (at `<name>` or, between the two renames, at `.<name>.old-<pid>`) and an incomplete
//! `.<name>.new-<pid>`; the next writer of the same target moves the old one back if the
//! target is missing and removes the rest, but only what belongs to processes that are no
//! longer running.
//!
//! Files and subdirectories that bilayer did not write (a `NOTES.md`, a directory of the
//! user's) are never deleted: each directory is swapped in with the list of what bilayer
//! writes there ([`Written`]), and whatever else the old directory holds is carried into the
//! new one after the swap. Carrying rather than refusing: a reference is regenerated or
//! rederived because the statistics changed, and the notes kept beside it stay true of it;
//! refusing would make them a reason never to regenerate. The carry is a rename of each entry
//! (nothing is copied); a writer that dies before it is done leaves them in
//! `.<name>.old-<pid>`, and the next writer of the target finishes the carry before it removes
//! that directory. Of an old directory only bilayer's own files are removed, so anything that
//! cannot be carried (its name is taken in the new set) stays where it is, and is named.

use super::lock::{parent_of, process_alive, sibling, DirLock, WhenLocked};
use super::OutputError;
use crate::files;
use std::path::{Path, PathBuf};

/// What bilayer writes into a directory it swaps in as a whole: everything else there is
/// foreign, carried into the new directory and never deleted.
#[derive(Debug, Clone, Copy)]
pub struct Written {
    /// The regular files bilayer writes at the top of the directory.
    pub files: &'static [&'static str],
    /// A subdirectory bilayer writes, with which of its files are bilayer's.
    pub subdir: Option<(&'static str, IsWrittenName)>,
}

/// Whether a file name in a [`Written::subdir`] is one bilayer writes.
pub type IsWrittenName = fn(&str) -> bool;

impl Written {
    /// Whether the entry `name` of kind `kind` at the top of the directory is bilayer's.
    fn is_file(&self, name: &str, kind: std::fs::FileType) -> bool {
        kind.is_file() && self.files.contains(&name)
    }

    /// Whether the entry `name` of kind `kind` is bilayer's subdirectory.
    fn is_subdir(&self, name: &str, kind: std::fs::FileType) -> bool {
        kind.is_dir() && self.subdir.is_some_and(|(dir, _)| dir == name)
    }
}

/// A directory being written beside its target, locked; removed if dropped uncommitted.
#[derive(Debug)]
pub struct StagedDir {
    target: PathBuf,
    temp: PathBuf,
    lock: DirLock,
    finished: bool,
    written: Written,
}

impl StagedDir {
    /// Locks `target` (refusing or waiting if another process holds the lock), cleans up after
    /// dead writers of it, and creates the temporary directory. The caller checks, under the
    /// lock, that the target may be replaced.
    /// `written` is what bilayer writes into such a directory (anything else in the old one is
    /// carried into the new one).
    pub fn begin(
        target: &Path,
        when_locked: WhenLocked,
        written: Written,
    ) -> Result<StagedDir, OutputError> {
        let lock = DirLock::acquire(target, when_locked)?;
        recover_interrupted(target, written)?;
        let temp = temporary(target, Kind::New, std::process::id())?;
        if temp.symlink_metadata().is_ok() {
            // A link is removed itself, never what it points to.
            std::fs::remove_dir_all(&temp).map_err(OutputError::io(&temp))?;
        }
        std::fs::create_dir(&temp).map_err(OutputError::io(&temp))?;
        Ok(StagedDir {
            target: target.to_path_buf(),
            temp,
            lock,
            finished: false,
            written,
        })
    }

    /// The temporary directory to write into.
    pub fn path(&self) -> &Path {
        &self.temp
    }

    /// The directory the result will replace.
    pub fn target(&self) -> &Path {
        &self.target
    }

    /// The process id of a dead writer whose stale lock was taken over, if any.
    pub fn took_over_from(&self) -> Option<u32> {
        self.lock.took_over_from()
    }

    /// Replaces the target (if any) by the temporary directory, as a whole.
    pub fn commit(self) -> Result<PathBuf, OutputError> {
        self.commit_then(|_| ()).map(|(target, ())| target)
    }

    /// [`StagedDir::commit`], then `then(target)` while the lock is still held (for cleaning
    /// up what only the lock's owner may touch); returns the target and what `then` returned.
    pub fn commit_then<T>(
        mut self,
        then: impl FnOnce(&Path) -> T,
    ) -> Result<(PathBuf, T), OutputError> {
        let old = temporary(&self.target, Kind::Old, std::process::id())?;
        for path in [&self.target, &old] {
            files::refuse_link(path).map_err(OutputError::io(path))?;
        }
        let had_old = self.target.symlink_metadata().is_ok();
        if had_old {
            std::fs::rename(&self.target, &old).map_err(OutputError::io(&self.target))?;
        }
        if let Err(e) = std::fs::rename(&self.temp, &self.target) {
            if had_old {
                let _ = std::fs::rename(&old, &self.target);
            }
            return Err(OutputError::io(&self.target)(e));
        }
        self.finished = true;
        if had_old {
            retire_old(&old, &self.target, self.written)?;
        }
        let after = then(&self.target);
        Ok((self.target.clone(), after))
    }

    /// Gives up the target without touching it and keeps the complete new result at
    /// `<target>.unsaved-<pid>` (a name no writer cleans up); returns that path.
    pub fn keep_aside(mut self) -> Result<PathBuf, OutputError> {
        let name = self
            .target
            .file_name()
            .map(|n| n.to_string_lossy().into_owned())
            .unwrap_or_default();
        let kept = parent_of(&self.target).join(format!("{name}.unsaved-{}", std::process::id()));
        files::refuse_link(&kept).map_err(OutputError::io(&kept))?;
        std::fs::rename(&self.temp, &kept).map_err(OutputError::io(&kept))?;
        self.finished = true;
        Ok(kept)
    }
}

impl Drop for StagedDir {
    fn drop(&mut self) {
        if !self.finished {
            let _ = std::fs::remove_dir_all(&self.temp);
        }
    }
}

/// The two kinds of temporaries beside a target.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Kind {
    /// A new set being written.
    New,
    /// The previous set, between the two renames of a swap.
    Old,
}

impl Kind {
    fn name(self) -> &'static str {
        match self {
            Kind::New => "new",
            Kind::Old => "old",
        }
    }
}

fn temporary(target: &Path, kind: Kind, pid: u32) -> Result<PathBuf, OutputError> {
    sibling(target, &format!("{}-{pid}", kind.name()))
}

/// The kind and owner of `entry` if it is one of `target`'s temporaries.
fn parse_temporary(target_name: &str, entry: &str) -> Option<(Kind, u32)> {
    let rest = entry.strip_prefix('.')?.strip_prefix(target_name)?;
    let rest = rest.strip_prefix('.')?;
    let (kind, pid) = rest.split_once('-')?;
    let kind = [Kind::New, Kind::Old]
        .into_iter()
        .find(|k| k.name() == kind)?;
    if pid.is_empty() || !pid.bytes().all(|b| b.is_ascii_digit()) {
        return None;
    }
    Some((kind, pid.parse().ok()?))
}

/// What [`recover_interrupted`] did with a temporary.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum Recovery {
    /// A dead writer's old set was moved back to the missing target.
    Restored(PathBuf),
    /// A dead writer's incomplete or superseded set was removed.
    Removed(PathBuf),
    /// A running process's temporary was left alone.
    LeftToLiveOwner(PathBuf, u32),
}

/// Cleans up after writers of `target` that died: moves a dead writer's old set back if the
/// target is missing, removes dead writers' other temporaries, and leaves those of running
/// processes alone. Returns what it did, in directory order.
pub fn recover_interrupted(target: &Path, written: Written) -> Result<Vec<Recovery>, OutputError> {
    let parent = parent_of(target);
    let target_name = target
        .file_name()
        .ok_or_else(|| OutputError::NoName {
            path: target.to_path_buf(),
        })?
        .to_string_lossy()
        .into_owned();
    let entries = match std::fs::read_dir(&parent) {
        Ok(entries) => entries,
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => return Ok(Vec::new()),
        Err(e) => return Err(OutputError::io(&parent)(e)),
    };
    let mut done = Vec::new();
    for entry in entries.flatten() {
        let name = entry.file_name().to_string_lossy().into_owned();
        let Some((kind, pid)) = parse_temporary(&target_name, &name) else {
            continue;
        };
        let path = entry.path();
        if process_alive(pid) {
            done.push(Recovery::LeftToLiveOwner(path, pid));
        } else if kind == Kind::Old && target.symlink_metadata().is_err() {
            std::fs::rename(&path, target).map_err(OutputError::io(&path))?;
            done.push(Recovery::Restored(path));
        } else if kind == Kind::Old {
            // The dead writer swapped its set in: finish carrying the foreign entries.
            retire_old(&path, target, written)?;
            done.push(Recovery::Removed(path));
        } else {
            std::fs::remove_dir_all(&path).map_err(OutputError::io(&path))?;
            done.push(Recovery::Removed(path));
        }
    }
    Ok(done)
}

/// Ends the old directory `old` of a swap whose new set is at `target`: carries every entry
/// bilayer did not write into `target`, then removes bilayer's own files and `old` itself. An
/// entry whose name is taken in `target` stays in `old`, which is then kept and named.
fn retire_old(old: &Path, target: &Path, written: Written) -> Result<(), OutputError> {
    let mut stuck = Vec::new();
    for entry in std::fs::read_dir(old).map_err(OutputError::io(old))? {
        let entry = entry.map_err(OutputError::io(old))?;
        let name = entry.file_name().to_string_lossy().into_owned();
        let kind = entry.file_type().map_err(OutputError::io(&entry.path()))?;
        if written.is_file(&name, kind) {
            std::fs::remove_file(entry.path()).map_err(OutputError::io(&entry.path()))?;
        } else if written.is_subdir(&name, kind) {
            stuck.extend(retire_subdir(&entry.path(), &target.join(&name), written)?);
        } else if target.join(&name).symlink_metadata().is_ok() {
            stuck.push(name);
        } else {
            let to = target.join(&name);
            std::fs::rename(entry.path(), &to).map_err(OutputError::io(&to))?;
        }
    }
    if !stuck.is_empty() {
        stuck.sort();
        return Err(OutputError::ForeignLeft {
            dir: target.to_path_buf(),
            foreign: stuck,
            left_in: old.to_path_buf(),
        });
    }
    std::fs::remove_dir(old).map_err(OutputError::io(old))
}

/// [`retire_old`] of bilayer's subdirectory `old` (frames): its own files are removed, any
/// other entry carried into `target` (the new set's subdirectory, made if missing); returns
/// the entries that could not be carried (`<subdir>/<name>`).
fn retire_subdir(old: &Path, target: &Path, written: Written) -> Result<Vec<String>, OutputError> {
    let (subdir, is_ours) = written.subdir.expect("a subdirectory of `written`");
    let mut stuck = Vec::new();
    for entry in std::fs::read_dir(old).map_err(OutputError::io(old))? {
        let entry = entry.map_err(OutputError::io(old))?;
        let name = entry.file_name().to_string_lossy().into_owned();
        let kind = entry.file_type().map_err(OutputError::io(&entry.path()))?;
        let to = target.join(&name);
        if kind.is_file() && is_ours(&name) {
            std::fs::remove_file(entry.path()).map_err(OutputError::io(&entry.path()))?;
        } else if to.symlink_metadata().is_ok() {
            stuck.push(format!("{subdir}/{name}"));
        } else {
            files::ensure_dir(target).map_err(OutputError::io(target))?;
            std::fs::rename(entry.path(), &to).map_err(OutputError::io(&to))?;
        }
    }
    if stuck.is_empty() {
        std::fs::remove_dir(old).map_err(OutputError::io(old))?;
    }
    Ok(stuck)
}

#[cfg(test)]
mod tests {
    use super::{parse_temporary, Kind};

    #[test]
    fn only_this_targets_temporaries_with_a_numeric_pid_are_recognised() {
        assert_eq!(
            parse_temporary("native", ".native.new-12"),
            Some((Kind::New, 12))
        );
        assert_eq!(
            parse_temporary("native", ".native.old-7"),
            Some((Kind::Old, 7))
        );
        for other in [
            ".native.new-",
            ".native.new-12x",
            ".native.new--1",
            ".native.lock",
            ".natives.new-12",
            ".native.x.new-12",
            "native",
            ".yade.new-12",
        ] {
            assert_eq!(parse_temporary("native", other), None, "{other}");
        }
    }
}
