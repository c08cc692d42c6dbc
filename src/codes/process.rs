//! Finding and running an external code's binary, with a wall-clock limit and its output kept;
//! the run is a session of its own ([`group`]), ended whole.

use super::process_group;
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
    /// bilayer received SIGINT or SIGTERM under [`process_group::keep_finished_runs`]: the run was
    /// ended (or never started), and is neither a result nor a failure.
    Stopped {
        /// Human name of the code.
        name: &'static str,
        /// "SIGINT" or "SIGTERM".
        signal: &'static str,
    },
    #[error(
        "{name} wrote {written} bytes in its run directory, more than the {limit} bytes a run \
         of this scene can write: it was stopped; the head and tail of its output are in {log}"
    )]
    /// The run wrote more than its bound (stdout, stderr, dumps and logs together): it was
    /// stopped rather than left to fill the disk.
    TooMuchOutput {
        /// Human name of the code.
        name: &'static str,
        /// Bytes found in the run directory.
        written: u64,
        /// The bound (bytes).
        limit: u64,
        /// Where the head and tail of its output were kept.
        log: String,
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

/// What a finished run left behind. Its output is not held in memory: it is read from the
/// files streaming ([`RunOutput::stdout_lines`], [`RunOutput::last_lines`]). The full stdout and
/// stderr files are removed when the `RunOutput` is dropped; the log, a bounded copy of both,
/// stays.
#[derive(Debug)]
pub struct RunOutput {
    /// Exit status code (None if killed by a signal).
    pub status: Option<i32>,
    /// Everything the code printed on stdout.
    pub stdout_path: PathBuf,
    /// Everything the code printed on stderr.
    pub stderr_path: PathBuf,
    /// Wall time of the process as seen from here (s); prefer the code's own timer where it has one.
    pub wall_seconds: f64,
    /// File holding stdout then stderr (each whole up to [`KEPT_LOG_BYTES`], else its head and
    /// tail), kept for the user.
    pub log_path: PathBuf,
}

/// Longest line read from an external code's output (bytes); the rest of a longer line is
/// skipped.
pub const MAX_OUTPUT_LINE: usize = 64 * 1024;

/// Bytes of each of stdout and stderr kept in a run's log: the whole output up to this size,
/// else its head and tail.
pub const KEPT_LOG_BYTES: u64 = 1 << 20;

impl RunOutput {
    /// The lines the code printed on stdout, read one at a time (each cut to
    /// [`MAX_OUTPUT_LINE`] bytes); none if the file cannot be read.
    pub fn stdout_lines(&self) -> impl Iterator<Item = String> {
        lines_of(&self.stdout_path)
    }

    /// The lines the code printed on stderr, as [`RunOutput::stdout_lines`].
    pub fn stderr_lines(&self) -> impl Iterator<Item = String> {
        lines_of(&self.stderr_path)
    }

    /// The last `n` lines of stdout followed by stderr, read from the end of the files and
    /// made printable: what a message quotes.
    pub fn last_lines(&self, n: usize) -> String {
        let tail = |path: &Path| {
            crate::files::read_tail(path, 16 * 1024)
                .map(|(text, _)| text)
                .unwrap_or_default()
        };
        let text = format!("{}{}", tail(&self.stdout_path), tail(&self.stderr_path));
        let lines: Vec<&str> = text.lines().collect();
        let last = lines[lines.len().saturating_sub(n)..].join("\n");
        crate::files::printable(&last).into_owned()
    }
}

impl Drop for RunOutput {
    fn drop(&mut self) {
        let _ = std::fs::remove_file(&self.stdout_path);
        let _ = std::fs::remove_file(&self.stderr_path);
    }
}

fn lines_of(path: &Path) -> impl Iterator<Item = String> {
    crate::files::lines_bounded(path, MAX_OUTPUT_LINE)
        .into_iter()
        .flatten()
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
    /// if one was, or once the files in `dir` hold more than `max_bytes` (the bound the scene
    /// puts on what a run writes: [`ExternalError::TooMuchOutput`]). stdout goes to
    /// `dir/<log_name>` and stderr to `dir/<log_name>.stderr` (files, not pipes: nothing here
    /// waits for a stray child to close them); afterwards stdout is moved to
    /// `dir/<log_name>.stdout` and the log holds a bounded copy of stdout then stderr.
    /// Processes of the session still alive when the code exits are ended too. A non-zero
    /// exit is *not* an error here: the caller reads the output to say what went wrong in the
    /// code's own words.
    pub fn run(
        &self,
        binary: &Path,
        args: &[&str],
        dir: &Path,
        limit: Duration,
        log_name: &str,
        max_bytes: u64,
    ) -> Result<RunOutput, ExternalError> {
        self.run_watched(binary, args, dir, (limit, max_bytes), log_name, &mut || {})
    }

    /// [`ExternalCode::run`], calling `watch` about every [`WATCH_INTERVAL`] while the code
    /// runs (to read its progress from the files it writes in `dir`). `limits` are the
    /// wall-clock limit and the bound on the bytes written in `dir`.
    pub fn run_watched(
        &self,
        binary: &Path,
        args: &[&str],
        dir: &Path,
        limits: (Duration, u64),
        log_name: &str,
        watch: &mut dyn FnMut(),
    ) -> Result<RunOutput, ExternalError> {
        let (limit, max_bytes) = limits;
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
            signal: process_group::signal_name(signal),
        };
        let (mut child, session) = match process_group::spawn(&mut command) {
            Ok(started) => started,
            Err(e) => {
                return Err(process_group::stopped_by().map_or_else(|| spawn_error(e), stopped))
            }
        };
        let finished = loop {
            match process_group::has_exited(&child) {
                Ok(true) => break Ok(()),
                Ok(false) if start.elapsed() > limit => break Err(Ended::TimedOut),
                Ok(false) if bytes_in(dir) > max_bytes => break Err(Ended::TooMuchOutput),
                Ok(false) => std::thread::sleep(Duration::from_millis(20)),
                Err(e) => break Err(Ended::Io(e)),
            }
            if watched.elapsed() >= WATCH_INTERVAL {
                watch();
                watched = Instant::now();
            }
        };
        // Ends what is left: everything after a limit, stray children after an exit.
        drop(session);
        let stopped_by = process_group::stopped_by();
        let status = child.wait();
        let written = bytes_in(dir);
        let mut output = keep_bounded_log(log_path, stderr_path);
        if let Some(signal) = stopped_by {
            return Err(stopped(signal));
        }
        let log = output.log_path.display().to_string();
        if written > max_bytes {
            drop(output);
            trim_large_files(dir);
            return Err(ExternalError::TooMuchOutput {
                name: self.name,
                written,
                limit: max_bytes,
                log,
            });
        }
        match finished.and(status.map_err(Ended::Io)) {
            Ok(status) => {
                output.status = status.code();
                output.wall_seconds = start.elapsed().as_secs_f64();
                Ok(output)
            }
            Err(Ended::Io(e)) => Err(spawn_error(e)),
            Err(Ended::TimedOut) => Err(ExternalError::TimedOut {
                name: self.name,
                limit_s: limit.as_secs_f64(),
                log,
            }),
            Err(Ended::TooMuchOutput) => {
                drop(output);
                trim_large_files(dir);
                Err(ExternalError::TooMuchOutput {
                    name: self.name,
                    written,
                    limit: max_bytes,
                    log,
                })
            }
        }
    }
}

/// Why the wait for a run ended before the code exited.
enum Ended {
    TimedOut,
    TooMuchOutput,
    Io(std::io::Error),
}

/// Total size of the regular files directly in `dir` (bytes; links are not followed).
fn bytes_in(dir: &Path) -> u64 {
    let Ok(entries) = std::fs::read_dir(dir) else {
        return 0;
    };
    entries
        .filter_map(|e| e.ok()?.metadata().ok())
        .filter(|m| m.is_file())
        .map(|m| m.len())
        .sum()
}

/// Replaces every regular file directly in `dir` that is larger than twice
/// [`KEPT_LOG_BYTES`] by its head and tail: what a run stopped for writing too much leaves.
fn trim_large_files(dir: &Path) {
    let Ok(entries) = std::fs::read_dir(dir) else {
        return;
    };
    for entry in entries.filter_map(Result::ok) {
        let large = entry
            .metadata()
            .is_ok_and(|m| m.is_file() && m.len() > 2 * KEPT_LOG_BYTES);
        if large {
            let _ = trim_to_head_and_tail(&entry.path());
        }
    }
}

/// Replaces the file at `path` by its head and tail ([`KEPT_LOG_BYTES`] in all).
fn trim_to_head_and_tail(path: &Path) -> std::io::Result<()> {
    let mut trimmed = path.to_path_buf().into_os_string();
    trimmed.push(".trimmed");
    let trimmed = PathBuf::from(trimmed);
    let mut file = crate::files::open_for_write(&trimmed, crate::files::WriteMode::Truncate)?;
    crate::files::copy_head_and_tail(path, &mut file, KEPT_LOG_BYTES)?;
    std::fs::rename(&trimmed, path)
}

/// Moves the run's stdout (written to `log_path`) to `<log_path>.stdout` and writes the log:
/// a bounded copy of stdout, then of stderr ([`KEPT_LOG_BYTES`] each). The returned output
/// (status and wall time still to be set) removes the full files when dropped.
fn keep_bounded_log(log_path: PathBuf, stderr_path: PathBuf) -> RunOutput {
    let mut stdout_path = log_path.clone().into_os_string();
    stdout_path.push(".stdout");
    let output = RunOutput {
        status: None,
        stdout_path: PathBuf::from(stdout_path),
        stderr_path,
        wall_seconds: 0.0,
        log_path,
    };
    if std::fs::rename(&output.log_path, &output.stdout_path).is_ok() {
        let _ = write_log(&output);
    }
    output
}

/// Writes `output`'s log from its stdout and stderr files.
fn write_log(output: &RunOutput) -> std::io::Result<()> {
    use std::io::Write;
    let file = crate::files::open_for_write(&output.log_path, crate::files::WriteMode::Truncate)?;
    let mut log = std::io::BufWriter::new(file);
    crate::files::copy_head_and_tail(&output.stdout_path, &mut log, KEPT_LOG_BYTES)?;
    writeln!(log, "\n--- stderr ---")?;
    crate::files::copy_head_and_tail(&output.stderr_path, &mut log, KEPT_LOG_BYTES)?;
    log.flush()
}

/// How often [`ExternalCode::run_watched`] calls its watcher while the code runs.
pub const WATCH_INTERVAL: Duration = Duration::from_millis(500);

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
