//! One writer per result directory: an advisory lock (`flock`) on `.<name>.lock` beside the
//! directory, holding the owner's process id for the message another writer gets.
//!
//! The operating system releases the lock when its owner dies, however it dies; a lock file
//! left by a killed owner is taken over (and [`DirLock::took_over_from`] says from whom). The
//! owner removes the file before it unlocks; a writer that locked a file which is no longer
//! the one at the path (removed or replaced meanwhile) drops it and tries again.

use super::OutputError;
use crate::files;
use std::fs::{File, TryLockError};
use std::io::{Read, Seek, Write};
use std::path::{Path, PathBuf};

/// `parent/.<name>.<suffix>` for the target `parent/<name>`: the siblings bilayer keeps
/// beside a directory it writes (lock, temporaries).
pub(crate) fn sibling(target: &Path, suffix: &str) -> Result<PathBuf, OutputError> {
    let name = target
        .file_name()
        .ok_or_else(|| OutputError::NoName {
            path: target.to_path_buf(),
        })?
        .to_string_lossy();
    Ok(parent_of(target).join(format!(".{name}.{suffix}")))
}

/// The directory holding `target` (`.` for a bare name).
pub(crate) fn parent_of(target: &Path) -> PathBuf {
    target
        .parent()
        .filter(|p| !p.as_os_str().is_empty())
        .unwrap_or(Path::new("."))
        .to_path_buf()
}

/// What [`DirLock::acquire`] does when another process holds the lock.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum WhenLocked {
    /// Return [`OutputError::Locked`] with the owner's process id.
    #[default]
    Refuse,
    /// Block until the owner releases it (finishes or dies).
    Wait,
}

/// The lock of one target directory, held until dropped.
#[derive(Debug)]
pub struct DirLock {
    path: PathBuf,
    file: File,
    took_over_from: Option<u32>,
}

impl DirLock {
    /// Locks `target` (which need not exist; its parent is created); if another process holds
    /// the lock, says which or waits for it, as `when_locked` asks. The lock file is opened
    /// without following a link (a link there, or as the parent, is refused naming it), so
    /// the file [`Drop`] removes is always the one this lock created or took over.
    pub fn acquire(target: &Path, when_locked: WhenLocked) -> Result<DirLock, OutputError> {
        let path = sibling(target, "lock")?;
        let parent = parent_of(target);
        files::ensure_dir(&parent).map_err(OutputError::io(&parent))?;
        loop {
            // Never through a link: a planted `.<name>.lock` would be truncated otherwise.
            let mut file = files::open_for_write(&path, files::WriteMode::ReadWriteKeep)
                .map_err(OutputError::io(&path))?;
            match file.try_lock() {
                Ok(()) => {}
                Err(TryLockError::WouldBlock) if when_locked == WhenLocked::Wait => {
                    file.lock().map_err(OutputError::io(&path))?;
                }
                Err(TryLockError::WouldBlock) => {
                    return Err(OutputError::Locked {
                        dir: target.to_path_buf(),
                        owner: read_live_owner(&mut file),
                        lock: path,
                    })
                }
                Err(TryLockError::Error(e)) => return Err(OutputError::io(&path)(e)),
            }
            if !still_at(&file, &path) {
                continue;
            }
            let took_over_from = read_pid(&mut file);
            let write = file
                .set_len(0)
                .and_then(|()| file.rewind())
                .and_then(|()| writeln!(file, "{}", std::process::id()))
                .and_then(|()| file.flush());
            write.map_err(OutputError::io(&path))?;
            return Ok(DirLock {
                path,
                file,
                took_over_from,
            });
        }
    }

    /// The process id in a lock file left by an owner that died holding it, if there was one.
    pub fn took_over_from(&self) -> Option<u32> {
        self.took_over_from
    }

    /// The lock file.
    pub fn path(&self) -> &Path {
        &self.path
    }
}

impl Drop for DirLock {
    fn drop(&mut self) {
        // Remove while still locked, so that nobody locks a file that is about to vanish
        // without noticing (see `still_at`); closing the file then releases the lock.
        let _ = std::fs::remove_file(&self.path);
        let _ = self.file.unlock();
    }
}

/// Whether `file` is still the file at `path` (same device and inode).
fn still_at(file: &File, path: &Path) -> bool {
    #[cfg(unix)]
    {
        use std::os::unix::fs::MetadataExt;
        match (file.metadata(), std::fs::symlink_metadata(path)) {
            (Ok(a), Ok(b)) => a.dev() == b.dev() && a.ino() == b.ino(),
            _ => false,
        }
    }
    #[cfg(not(unix))]
    {
        let _ = (file, path);
        true
    }
}

/// The process id of the lock's holder. An owner writes its id just after it takes the lock,
/// so right then the file is empty or still holds a dead predecessor's id: read again for up
/// to [`OWNER_WRITE_GRACE`] until the id is that of a running process, then give what is there.
fn read_live_owner(file: &mut File) -> Option<u32> {
    let started = std::time::Instant::now();
    loop {
        let pid = read_pid(file);
        if pid.is_some_and(process_alive) || started.elapsed() >= OWNER_WRITE_GRACE {
            return pid;
        }
        std::thread::sleep(std::time::Duration::from_millis(20));
    }
}

/// How long a refused writer waits for the lock's new owner to write its process id (s).
const OWNER_WRITE_GRACE: std::time::Duration = std::time::Duration::from_secs(2);

fn read_pid(file: &mut File) -> Option<u32> {
    let mut text = String::new();
    file.rewind().ok()?;
    // A process id is a few digits: read no more than a line's worth.
    file.take(64).read_to_string(&mut text).ok()?;
    text.trim().parse().ok()
}

/// Whether the process `pid` is running (a zombie, which has exited, is not). Where this
/// cannot be known (no `/proc`), every process counts as running, so nothing of a live
/// process is ever removed.
pub fn process_alive(pid: u32) -> bool {
    if !Path::new("/proc/self/stat").exists() {
        return true;
    }
    let Ok(stat) = std::fs::read_to_string(format!("/proc/{pid}/stat")) else {
        return false;
    };
    // "pid (comm) S ...": the state follows the last ')' (comm may contain anything).
    let state = stat
        .rsplit_once(')')
        .and_then(|(_, rest)| rest.split_whitespace().next());
    !matches!(state, Some("Z" | "X"))
}
