//! Finding and running an external code's binary, with a wall-clock limit and its output kept;
//! the run is a session of its own ([`group`]), ended whole.

use super::group;
use std::fs::File;
use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};
use std::sync::Mutex;
use std::time::{Duration, Instant};

/// An external code as the user's machine provides it.
#[derive(Debug, Clone, Copy)]
pub struct ExternalCode {
    /// Human name, e.g. "LIGGGHTS".
    pub name: &'static str,
    /// Executable looked up on PATH, e.g. "liggghts".
    pub executable: &'static str,
    /// Environment variable that overrides the executable's path, e.g. "BILAYER_LIGGGHTS".
    pub override_var: &'static str,
    /// Debian package that provides it.
    pub debian_package: &'static str,
}

/// Why an external run gave no usable output.
#[derive(Debug, thiserror::Error)]
pub enum ExternalError {
    #[error(
        "{name} not found: no `{executable}` on PATH and {override_var} is not set; install it \
         with `sudo apt-get install {package}` (Debian/Ubuntu) or set {override_var} to the binary"
    )]
    /// The binary is neither on PATH nor given by the override variable.
    Missing {
        /// Human name of the code.
        name: &'static str,
        /// Executable looked for on PATH.
        executable: &'static str,
        /// Environment variable that could name the binary.
        override_var: &'static str,
        /// Debian package that provides it.
        package: &'static str,
    },
    #[error("{override_var} = {path} is not an executable file")]
    /// The override variable names something that is not a file.
    BadOverride {
        /// The variable.
        override_var: &'static str,
        /// Its value.
        path: String,
    },
    #[error("could not start {name} ({path}): {message}")]
    /// The process could not be started or waited for.
    Spawn {
        /// Human name of the code.
        name: &'static str,
        /// The binary.
        path: String,
        /// The operating system's message.
        message: String,
    },
    #[error("{name} was killed after the time limit of {limit_s} s; its log is {log}")]
    /// The process ran past its wall-clock limit and was killed.
    TimedOut {
        /// Human name of the code.
        name: &'static str,
        /// The limit (s).
        limit_s: f64,
        /// Where its output was kept.
        log: String,
    },
    #[error("{name} was ended by {signal}: bilayer is stopping and keeps only runs that finished")]
    /// bilayer received SIGINT or SIGTERM under [`group::keep_finished_runs`]: the run was
    /// ended (or never started), and is neither a result nor a failure.
    Stopped {
        /// Human name of the code.
        name: &'static str,
        /// "SIGINT" or "SIGTERM".
        signal: &'static str,
    },
    #[error("{name} failed: {detail}; its log is {log}")]
    /// The process ended without the output a run must leave.
    Failed {
        /// Human name of the code.
        name: &'static str,
        /// What went wrong, in the code's words where possible.
        detail: String,
        /// Where its output was kept.
        log: String,
    },
}

/// What a finished run left behind.
#[derive(Debug, Clone)]
pub struct RunOutput {
    /// Exit status code (None if killed by a signal).
    pub status: Option<i32>,
    /// Everything the code printed on stdout.
    pub stdout: String,
    /// Everything the code printed on stderr.
    pub stderr: String,
    /// Wall time of the process as seen from here (s); prefer the code's own timer where it has one.
    pub wall_seconds: f64,
    /// File holding stdout then stderr, kept for the user.
    pub log_path: PathBuf,
}

impl ExternalCode {
    /// The binary to run: `$override_var` if set, else `executable` on PATH.
    pub fn locate(&self) -> Result<PathBuf, ExternalError> {
        if let Some(path) = std::env::var_os(self.override_var) {
            let path = PathBuf::from(path);
            return if path.is_file() {
                Ok(path)
            } else {
                Err(ExternalError::BadOverride {
                    override_var: self.override_var,
                    path: path.display().to_string(),
                })
            };
        }
        let path_var = std::env::var_os("PATH").unwrap_or_default();
        std::env::split_paths(&path_var)
            .map(|dir| dir.join(self.executable))
            .find(|candidate| candidate.is_file())
            .ok_or(ExternalError::Missing {
                name: self.name,
                executable: self.executable,
                override_var: self.override_var,
                package: self.debian_package,
            })
    }

    /// Runs `binary args` in `dir` with no stdin, in a session of its own, killing the whole
    /// session (its children too) after `limit`, or after the limit set by [`set_time_limit`]
    /// if one was. stdout goes to `dir/<log_name>` and stderr to `dir/<log_name>.stderr`
    /// (files, not pipes: nothing here waits for a stray child to close them); afterwards the
    /// log holds stdout then stderr. Processes of the session still alive when the code exits
    /// are ended too. A non-zero exit is *not* an error here: the caller reads the log to say
    /// what went wrong in the code's own words.
    pub fn run(
        &self,
        binary: &Path,
        args: &[&str],
        dir: &Path,
        limit: Duration,
        log_name: &str,
    ) -> Result<RunOutput, ExternalError> {
        self.run_watched(binary, args, dir, limit, log_name, &mut || {})
    }

    /// [`ExternalCode::run`], calling `watch` about every [`WATCH_INTERVAL`] while the code
    /// runs (to read its progress from the files it writes in `dir`).
    pub fn run_watched(
        &self,
        binary: &Path,
        args: &[&str],
        dir: &Path,
        limit: Duration,
        log_name: &str,
        watch: &mut dyn FnMut(),
    ) -> Result<RunOutput, ExternalError> {
        let limit = time_limit_override().unwrap_or(limit);
        let spawn_error = |e: std::io::Error| ExternalError::Spawn {
            name: self.name,
            path: binary.display().to_string(),
            message: e.to_string(),
        };
        let log_path = dir.join(log_name);
        let stderr_path = dir.join(format!("{log_name}.stderr"));
        let stdout = File::create(&log_path).map_err(spawn_error)?;
        let stderr = File::create(&stderr_path).map_err(spawn_error)?;
        let mut command = Command::new(binary);
        command
            .args(args)
            .current_dir(dir)
            .stdin(Stdio::null())
            .stdout(stdout)
            .stderr(stderr);
        let start = Instant::now();
        let mut watched = start;
        let stopped = |signal| ExternalError::Stopped {
            name: self.name,
            signal: group::signal_name(signal),
        };
        let (mut child, session) = match group::spawn(&mut command) {
            Ok(started) => started,
            Err(e) => return Err(group::stopped_by().map_or_else(|| spawn_error(e), stopped)),
        };
        let finished = loop {
            match group::has_exited(&child) {
                Ok(true) => break Ok(()),
                Ok(false) if start.elapsed() > limit => break Err(None),
                Ok(false) => std::thread::sleep(Duration::from_millis(20)),
                Err(e) => break Err(Some(e)),
            }
            if watched.elapsed() >= WATCH_INTERVAL {
                watch();
                watched = Instant::now();
            }
        };
        // Ends what is left: everything after the time limit, stray children after an exit.
        drop(session);
        let stopped_by = group::stopped_by();
        let status = child.wait();
        if let Some(signal) = stopped_by {
            return Err(stopped(signal));
        }
        let stdout = read_lossy(&log_path);
        let stderr = read_lossy(&stderr_path);
        let _ = std::fs::remove_file(&stderr_path);
        let _ = std::fs::write(&log_path, format!("{stdout}\n--- stderr ---\n{stderr}"));
        match finished.and(status.map_err(Some)) {
            Ok(status) => Ok(RunOutput {
                status: status.code(),
                stdout,
                stderr,
                wall_seconds: start.elapsed().as_secs_f64(),
                log_path,
            }),
            Err(Some(e)) => Err(spawn_error(e)),
            Err(None) => Err(ExternalError::TimedOut {
                name: self.name,
                limit_s: limit.as_secs_f64(),
                log: log_path.display().to_string(),
            }),
        }
    }
}

/// How often [`ExternalCode::run_watched`] calls its watcher while the code runs.
pub const WATCH_INTERVAL: Duration = Duration::from_millis(500);

/// The file's text, invalid UTF-8 replaced; empty if it cannot be read.
fn read_lossy(path: &Path) -> String {
    std::fs::read(path)
        .map(|bytes| String::from_utf8_lossy(&bytes).into_owned())
        .unwrap_or_default()
}

/// The wall-clock limit per external run that `--time-limit` sets; None: each caller's own.
static TIME_LIMIT: Mutex<Option<Duration>> = Mutex::new(None);

/// Sets the wall-clock limit of every later external run (None: each caller's own default),
/// for the whole process: the `--time-limit` option of the commands that run external codes.
pub fn set_time_limit(limit: Option<Duration>) {
    *TIME_LIMIT.lock().unwrap_or_else(|p| p.into_inner()) = limit;
}

/// The limit set by [`set_time_limit`], if any.
pub fn time_limit_override() -> Option<Duration> {
    *TIME_LIMIT.lock().unwrap_or_else(|p| p.into_inner())
}

/// The installed Debian package version, e.g. "3.8.0+repack1-9+b2", if dpkg knows it.
pub fn debian_version(package: &str) -> Option<String> {
    let out = Command::new("dpkg-query")
        .args(["-W", "-f=${Version}", package])
        .output()
        .ok()?;
    let v = String::from_utf8_lossy(&out.stdout).trim().to_string();
    (out.status.success() && !v.is_empty()).then_some(v)
}
