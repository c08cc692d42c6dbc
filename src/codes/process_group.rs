//! External runs as sessions of their own, so that a time limit, Ctrl-C (SIGINT) or SIGTERM
//! ends every process of a run: the code, a wrapper's children, `mpirun`'s ranks.
//!
//! Each external process starts a new session (`setsid`, which also makes it the leader of a
//! new process group). Open MPI puts each rank in a process group of its own, so a process group
//! alone would miss them; they stay in the session. Ending a run sends SIGTERM to its process
//! group and to every process of its session, waits up to [`GRACE`], then sends SIGKILL. A
//! process that starts a session of its own (`setsid`) escapes this; codes do not do that.
//!
//! Live runs are recorded in a registry. On SIGINT or SIGTERM a handler thread (installed with
//! the first external run) ends every recorded run and exits with the conventional status
//! (130 for SIGINT, 143 for SIGTERM) and a message on stderr. Under [`keep_finished_runs`]
//! (`bilayer run`'s ensembles) the first signal ends the live runs and refuses new ones but
//! does not exit: each ended run returns [`super::process::ExternalError::Stopped`], and the
//! caller keeps the runs that finished; a second signal exits at once.
//!
//! Temporary run directories registered with [`remove_on_exit`] are removed when the handler
//! exits the process (a run stopped under [`keep_finished_runs`] removes its own).

use std::io;
use std::os::unix::process::CommandExt;
use std::path::{Path, PathBuf};
use std::process::{Child, Command};
use std::sync::{Mutex, MutexGuard, Once};
use std::time::{Duration, Instant};

/// How long a run is given to end after SIGTERM before it is sent SIGKILL.
pub const GRACE: Duration = Duration::from_secs(2);

/// Sessions (= leader pids) of the live external runs, the signal bilayer is stopping on
/// (once one arrived), and whether the first signal keeps the process alive.
struct Registry {
    sessions: Vec<i32>,
    stopping: Option<i32>,
    keep_finished: bool,
    /// Temporary run directories, removed if the handler exits the process.
    run_dirs: Vec<PathBuf>,
}

static LIVE: Mutex<Registry> = Mutex::new(Registry {
    sessions: Vec::new(),
    stopping: None,
    keep_finished: false,
    run_dirs: Vec::new(),
});

fn live() -> MutexGuard<'static, Registry> {
    LIVE.lock().unwrap_or_else(|poisoned| poisoned.into_inner())
}

/// A live external run. Dropping it ends whatever is left of the run's session (nothing,
/// normally, once the code has exited; everything, after a time limit). Drop it before
/// waiting for the child (see [`has_exited`]).
#[derive(Debug)]
pub struct Session {
    sid: i32,
}

impl Session {
    /// The session id, which is the pid of the process started.
    pub fn id(&self) -> i32 {
        self.sid
    }
}

/// Starts `command` as the leader of a new session and records it as live. Refused once
/// bilayer has received SIGINT or SIGTERM.
pub fn spawn(command: &mut Command) -> io::Result<(Child, Session)> {
    install_signal_handler();
    // SAFETY: setsid is async-signal-safe and touches no memory of the parent.
    unsafe {
        command.pre_exec(|| {
            if libc::setsid() == -1 {
                return Err(io::Error::last_os_error());
            }
            Ok(())
        });
    }
    let mut registry = live();
    if registry.stopping.is_some() {
        return Err(io::Error::other("bilayer is stopping (SIGINT or SIGTERM)"));
    }
    let child = command.spawn()?;
    let sid = i32::try_from(child.id()).map_err(io::Error::other)?;
    registry.sessions.push(sid);
    Ok((child, Session { sid }))
}

impl Drop for Session {
    fn drop(&mut self) {
        let mut registry = live();
        let Some(at) = registry.sessions.iter().position(|&s| s == self.sid) else {
            // The signal handler took it and is ending it.
            return;
        };
        registry.sessions.swap_remove(at);
        drop(registry);
        terminate(&[self.sid]);
    }
}

/// A temporary run directory that the signal handler removes if it exits the process while
/// the guard lives (otherwise the directory's owner removes or keeps it as usual).
#[derive(Debug)]
pub struct RemoveOnExit {
    dir: PathBuf,
}

/// Registers `dir` for removal should the handler exit the process before the guard drops.
pub fn remove_on_exit(dir: &Path) -> RemoveOnExit {
    live().run_dirs.push(dir.to_path_buf());
    RemoveOnExit {
        dir: dir.to_path_buf(),
    }
}

impl Drop for RemoveOnExit {
    fn drop(&mut self) {
        let mut registry = live();
        if let Some(at) = registry.run_dirs.iter().position(|d| *d == self.dir) {
            registry.run_dirs.swap_remove(at);
        }
    }
}

/// True once SIGINT or SIGTERM was received.
pub fn stopping() -> bool {
    live().stopping.is_some()
}

/// Makes the first SIGINT or SIGTERM end the live external runs (and refuse new ones)
/// without exiting, so that the caller can keep the runs that finished; a second signal
/// ends them and exits at once with 128 + its number. For the whole process, from now on.
pub fn keep_finished_runs() {
    live().keep_finished = true;
    install_signal_handler();
}

/// The signal bilayer is stopping on, if one arrived, for a run that just ended: under
/// [`keep_finished_runs`] the caller reports the run as stopped. Otherwise the handler is
/// exiting the process, and this blocks the calling thread for good, so that a run it killed
/// is never reported as a failure.
pub fn stopped_by() -> Option<i32> {
    let (signal, keep) = {
        let registry = live();
        (registry.stopping, registry.keep_finished)
    };
    match (signal, keep) {
        (None, _) => None,
        (Some(signal), true) => Some(signal),
        (Some(_), false) => loop {
            std::thread::park_timeout(Duration::from_secs(1));
        },
    }
}

/// "SIGINT" or "SIGTERM" (the signals the handler takes).
pub fn signal_name(signal: i32) -> &'static str {
    if signal == libc::SIGINT {
        "SIGINT"
    } else {
        "SIGTERM"
    }
}

/// Pids of the live (not zombie) processes of session `sid`, from /proc.
pub fn members(sid: i32) -> Vec<i32> {
    let Ok(entries) = std::fs::read_dir("/proc") else {
        return Vec::new();
    };
    entries
        .filter_map(|e| e.ok()?.file_name().to_str()?.parse::<i32>().ok())
        .filter(|&pid| {
            let Ok(stat) = std::fs::read_to_string(format!("/proc/{pid}/stat")) else {
                return false;
            };
            // pid (comm) state ppid pgrp session ...; comm may hold spaces and parentheses.
            let Some(after) = stat.rfind(')').map(|at| &stat[at + 1..]) else {
                return false;
            };
            let fields: Vec<&str> = after.split_whitespace().collect();
            fields.first() != Some(&"Z") && fields.get(3) == Some(&sid.to_string().as_str())
        })
        .collect()
}

fn signal(sid: i32, sig: i32) {
    // SAFETY: plain system calls on pids; no memory is shared.
    unsafe {
        libc::killpg(sid, sig);
        for pid in members(sid) {
            libc::kill(pid, sig);
        }
    }
}

/// True once `child` has exited, without reaping it: until the caller waits for it, its pid
/// (the session id) cannot be taken by another process, so ending the session after the
/// leader's exit can never hit an unrelated process.
pub fn has_exited(child: &Child) -> io::Result<bool> {
    // SAFETY: waitid with WNOWAIT | WNOHANG on one pid writes only `info`.
    unsafe {
        let mut info: libc::siginfo_t = std::mem::zeroed();
        let flags = libc::WEXITED | libc::WNOHANG | libc::WNOWAIT;
        if libc::waitid(libc::P_PID, child.id(), &mut info, flags) == -1 {
            return Err(io::Error::last_os_error());
        }
        Ok(info.si_pid() != 0)
    }
}

/// Waits until no process of the sessions is alive (zombies count as gone: the leader stays
/// one until its owner waits for it).
fn wait_until_gone(sessions: &[i32], within: Duration) -> bool {
    let deadline = Instant::now() + within;
    loop {
        if sessions.iter().all(|&s| members(s).is_empty()) {
            return true;
        }
        if Instant::now() >= deadline {
            return false;
        }
        std::thread::sleep(Duration::from_millis(10));
    }
}

/// Ends every process of these sessions: SIGTERM, up to [`GRACE`] to go, then SIGKILL.
pub fn terminate(sessions: &[i32]) {
    if sessions.iter().all(|&s| members(s).is_empty()) {
        return;
    }
    sessions.iter().for_each(|&s| signal(s, libc::SIGTERM));
    if !wait_until_gone(sessions, GRACE) {
        sessions.iter().for_each(|&s| signal(s, libc::SIGKILL));
        wait_until_gone(sessions, GRACE);
    }
}

/// Installs (once) the SIGINT/SIGTERM handler that ends every live run and exits.
pub fn install_signal_handler() {
    static INSTALL: Once = Once::new();
    INSTALL.call_once(|| {
        use signal_hook::consts::{SIGINT, SIGTERM};
        let mut signals = match signal_hook::iterator::Signals::new([SIGINT, SIGTERM]) {
            Ok(signals) => signals,
            Err(e) => {
                eprintln!("warning: no SIGINT/SIGTERM handler ({e}); an interrupted run may leave external processes behind");
                return;
            }
        };
        let started = std::thread::Builder::new()
            .name("bilayer-signals".into())
            .spawn(move || {
                for sig in signals.forever() {
                    match first_of_kept_runs(sig) {
                        true => end_live_runs(sig),
                        false => stop_everything(sig),
                    }
                }
            });
        if let Err(e) = started {
            eprintln!("warning: no SIGINT/SIGTERM handler thread ({e})");
        }
    });
}

/// Records `sig` as the one bilayer is stopping on (if it is the first); true if it is the
/// first under [`keep_finished_runs`].
fn first_of_kept_runs(sig: i32) -> bool {
    let mut registry = live();
    let first = registry.stopping.is_none();
    registry.stopping.get_or_insert(sig);
    first && registry.keep_finished
}

/// Ends every live run without exiting (their threads reap them and report them stopped).
fn end_live_runs(sig: i32) {
    let sessions = std::mem::take(&mut live().sessions);
    eprintln!(
        "bilayer: {} received; ending {} external run(s) and keeping the runs that finished \
         (again: quit at once, no results)",
        signal_name(sig),
        sessions.len()
    );
    terminate(&sessions);
}

fn stop_everything(sig: i32) -> ! {
    let sessions = std::mem::take(&mut live().sessions);
    let name = signal_name(sig);
    eprintln!(
        "bilayer: {name} received; ending {} external run(s) and exiting without results",
        sessions.len()
    );
    terminate(&sessions);
    for dir in std::mem::take(&mut live().run_dirs) {
        let _ = std::fs::remove_dir_all(dir);
    }
    for &sid in &sessions {
        // The leaders are our unreaped children: reap them rather than leave zombies to init.
        let mut status = 0;
        // SAFETY: waitpid on one pid with WNOHANG writes only `status`.
        unsafe { libc::waitpid(sid, &mut status, libc::WNOHANG) };
    }
    std::process::exit(128 + sig)
}
