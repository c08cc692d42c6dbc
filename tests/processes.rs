//! External processes end whole: a time limit, SIGTERM or SIGINT kills the code with every
//! process it started, and bilayer never waits on a stray child. Shell scripts stand in for
//! LIGGGHTS and YADE (each test has its own script and passes it by path, never through this
//! process's environment, so the tests can run in parallel).

use bilayer::codes::process::{ExternalCode, ExternalError};
use bilayer::codes::{liggghts, yade};
use bilayer::scene::{placement, presets, Scene};
use bilayer::trajectory::{Frame, TrajectoryHeader};
use std::path::{Path, PathBuf};
use std::time::{Duration, Instant};

const FAKE: ExternalCode = ExternalCode {
    name: "fake code",
    executable: "bilayer-fake-code",
    override_var: "BILAYER_FAKE_CODE_UNUSED",
    debian_package: "none",
};

/// A directory holding an executable shell script `name` with `body`; `PIDS` in the body is
/// replaced by the absolute path of a file the script can write pids to.
struct Fake {
    dir: tempfile::TempDir,
    script: PathBuf,
}

impl Fake {
    fn new(name: &str, body: &str) -> Fake {
        use std::os::unix::fs::PermissionsExt;
        let dir = tempfile::tempdir().unwrap();
        let script = dir.path().join(name);
        let pids = dir.path().join("pids");
        let body = body.replace("PIDS", &pids.display().to_string());
        std::fs::write(&script, format!("#!/bin/sh\n{body}\n")).unwrap();
        std::fs::set_permissions(&script, std::fs::Permissions::from_mode(0o755)).unwrap();
        Fake { dir, script }
    }

    /// The pids the script wrote, waiting up to `within` for the file.
    fn pids(&self, within: Duration) -> Vec<i32> {
        let path = self.dir.path().join("pids");
        let deadline = Instant::now() + within;
        loop {
            let text = std::fs::read_to_string(&path).unwrap_or_default();
            if text.ends_with('\n') {
                return text
                    .split_whitespace()
                    .map(|p| p.parse().unwrap())
                    .collect();
            }
            assert!(Instant::now() < deadline, "the script never wrote {path:?}");
            std::thread::sleep(Duration::from_millis(20));
        }
    }

    fn work_dir(&self) -> PathBuf {
        let dir = self.dir.path().join("work");
        std::fs::create_dir_all(&dir).unwrap();
        dir
    }
}

/// A sleeping grandchild in the script's process group.
const SLEEPING_CHILD: &str = "sleep 1000 &\necho $$ $! > PIDS\nwait";

/// True if no live process has this pid (gone, or a zombie about to be reaped).
fn dead(pid: i32) -> bool {
    match std::fs::read_to_string(format!("/proc/{pid}/stat")) {
        Err(_) => true,
        Ok(stat) => stat
            .rfind(')')
            .is_some_and(|at| stat[at + 1..].trim_start().starts_with('Z')),
    }
}

fn assert_all_dead(pids: &[i32]) {
    assert!(!pids.is_empty());
    for &pid in pids {
        assert!(dead(pid), "process {pid} of the run is still alive");
    }
}

/// Runs `binary args` as `code` under a limit of `limit_s` and asserts that it timed out
/// within a few seconds of the limit, with every process whose pid `fake` recorded gone.
fn assert_killed_at_limit(
    code: &ExternalCode,
    binary: &Path,
    args: &[&str],
    fake: &Fake,
    limit_s: u64,
) {
    let limit = Duration::from_secs(limit_s);
    let start = Instant::now();
    let err = code
        .run(binary, args, &fake.work_dir(), limit, "log", 1 << 30)
        .unwrap_err();
    let took = start.elapsed();
    assert!(matches!(err, ExternalError::TimedOut { .. }), "{err}");
    assert!(
        err.to_string()
            .contains(&format!("time limit of {limit_s} s")),
        "{err}"
    );
    assert!(
        took < limit + Duration::from_secs(4),
        "returned after {took:?}"
    );
    assert_all_dead(&fake.pids(Duration::ZERO));
}

#[test]
fn process_time_limit_kills_the_grandchildren() {
    let fake = Fake::new("code", SLEEPING_CHILD);
    assert_killed_at_limit(&FAKE, &fake.script, &[], &fake, 1);
}

#[test]
fn process_time_limit_kills_a_child_in_a_process_group_of_its_own() {
    // As Open MPI's mpirun does with its ranks.
    let fake = Fake::new(
        "code",
        "python3 -c 'import os, time; os.setpgid(0, 0); time.sleep(1000)' &\n\
         sleep 0.3\necho $$ $! > PIDS\nwait",
    );
    assert_killed_at_limit(&FAKE, &fake.script, &[], &fake, 1);
}

#[test]
fn process_that_exits_while_a_child_holds_its_output_returns_at_once() {
    let fake = Fake::new(
        "code",
        "sleep 1000 &\necho $$ $! > PIDS\necho finished\necho warned >&2",
    );
    let dir = fake.work_dir();
    let start = Instant::now();
    let out = FAKE
        .run(
            &fake.script,
            &[],
            &dir,
            Duration::from_secs(600),
            "log",
            1 << 30,
        )
        .unwrap();
    assert!(
        start.elapsed() < Duration::from_secs(5),
        "{:?}",
        start.elapsed()
    );
    assert_eq!(out.status, Some(0));
    assert_eq!(out.stdout_lines().collect::<Vec<_>>(), ["finished"]);
    assert_eq!(out.stderr_lines().collect::<Vec<_>>(), ["warned"]);
    let log = std::fs::read_to_string(dir.join("log")).unwrap();
    assert_eq!(log, "finished\n\n--- stderr ---\nwarned\n");
    drop(out);
    assert!(!dir.join("log.stderr").exists() && !dir.join("log.stdout").exists());
    assert_all_dead(&fake.pids(Duration::ZERO));
}

fn short_scene() -> Scene {
    let mut scene = presets::load("s46").unwrap();
    (scene.time.settle, scene.time.transient, scene.time.sample) = (0.0, 0.0, 0.01);
    scene
}

fn no_frames() -> impl FnMut(&TrajectoryHeader, &Frame) {
    |_: &TrajectoryHeader, _: &Frame| panic!("no frame may reach the sink")
}

/// Runs a short scene through `run` with a fake code `name` that sleeps with a child, under a
/// 1 s limit: the error must be the time limit (`timed_out`), soon, with both processes gone.
fn wrapper_and_child_die_at_the_limit<E: std::fmt::Display>(
    name: &str,
    run: impl FnOnce(PathBuf, &Scene, Duration) -> Result<(), E>,
    timed_out: impl Fn(&E) -> bool,
) {
    let fake = Fake::new(name, SLEEPING_CHILD);
    let start = Instant::now();
    let Err(err) = run(fake.script.clone(), &short_scene(), Duration::from_secs(1)) else {
        panic!("the run succeeded");
    };
    assert!(timed_out(&err), "{err}");
    assert!(start.elapsed() < Duration::from_secs(5));
    assert_all_dead(&fake.pids(Duration::ZERO));
}

#[test]
fn process_liggghts_time_limit_kills_the_wrapper_and_its_child() {
    wrapper_and_child_die_at_the_limit(
        "liggghts",
        |binary, scene, time_limit| {
            let opts = liggghts::RunOptions {
                binary: Some(binary),
                time_limit,
                ..liggghts::RunOptions::default()
            };
            let placed = placement::place(scene, 0);
            liggghts::run_scene(scene, &placed, &opts, &mut no_frames()).map(drop)
        },
        |e| {
            matches!(
                e,
                liggghts::LiggghtsError::External(ExternalError::TimedOut { .. })
            )
        },
    );
}

#[test]
fn process_yade_time_limit_kills_the_wrapper_and_its_child() {
    wrapper_and_child_die_at_the_limit(
        "yade",
        |binary, scene, time_limit| {
            let opts = yade::RunOptions {
                binary: Some(binary),
                time_limit,
                keep_dir: false,
            };
            let placed = placement::place(scene, 0);
            yade::run_scene(scene, &placed, &opts, &mut no_frames()).map(drop)
        },
        |e| matches!(e, yade::YadeError::External(ExternalError::TimedOut { .. })),
    );
}

/// `bilayer run s46 --code liggghts` with the fake as LIGGGHTS, in its own environment, its
/// temporary directories in `fake.dir/tmp`.
fn bilayer_run(fake: &Fake, extra: &[&str]) -> std::process::Child {
    let out = fake.dir.path().join("out");
    let tmp = fake.dir.path().join("tmp");
    std::fs::create_dir_all(&tmp).unwrap();
    std::process::Command::new(env!("CARGO_BIN_EXE_bilayer"))
        .args(["run", "s46", "--code", "liggghts", "--duration", "0.01"])
        .arg("--out")
        .arg(&out)
        .args(extra)
        .env("TMPDIR", &tmp)
        .env("BILAYER_LIGGGHTS", &fake.script)
        .stdin(std::process::Stdio::null())
        .stdout(std::process::Stdio::null())
        .stderr(std::process::Stdio::piped())
        .spawn()
        .unwrap()
}

/// Waits up to `within` for `child` to exit; kills it and fails if it does not.
fn exit_within(mut child: std::process::Child, within: Duration) -> (Option<i32>, String) {
    let deadline = Instant::now() + within;
    while child.try_wait().unwrap().is_none() {
        if Instant::now() > deadline {
            let _ = child.kill();
            panic!("bilayer did not exit within {within:?}");
        }
        std::thread::sleep(Duration::from_millis(20));
    }
    let out = child.wait_with_output().unwrap();
    (
        out.status.code(),
        String::from_utf8_lossy(&out.stderr).into(),
    )
}

fn signal_ends_the_run(signal: i32, name: &str, status: i32) {
    let fake = Fake::new("liggghts", SLEEPING_CHILD);
    let bilayer = bilayer_run(&fake, &[]);
    let pids = fake.pids(Duration::from_secs(120));
    // SAFETY: a signal to the child this test started.
    assert_eq!(unsafe { libc::kill(bilayer.id() as i32, signal) }, 0);
    let start = Instant::now();
    let (code, stderr) = exit_within(bilayer, Duration::from_secs(10));
    assert_eq!(code, Some(status), "{stderr}");
    assert!(stderr.contains(&format!("{name} received")), "{stderr}");
    assert!(start.elapsed() < Duration::from_secs(5));
    assert_all_dead(&pids);
    // Stopped before any run finished: nothing written, the run's directory removed.
    assert!(
        stderr.contains("before any of the 1 runs finished"),
        "{stderr}"
    );
    assert!(
        !fake.dir.path().join("out").exists(),
        "a result was written"
    );
    assert_eq!(entries(&fake.dir.path().join("tmp")), Vec::<String>::new());
}

/// The names of bilayer's run directories (`bilayer-*`) in `dir`, sorted (YADE keeps its own
/// temporaries there too).
fn entries(dir: &Path) -> Vec<String> {
    let mut names: Vec<String> = std::fs::read_dir(dir)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .filter(|name| name.starts_with("bilayer-"))
        .collect();
    names.sort();
    names
}

#[test]
fn process_sigterm_to_bilayer_ends_the_liggghts_run_with_143() {
    signal_ends_the_run(libc::SIGTERM, "SIGTERM", 143);
}

#[test]
fn process_sigint_to_bilayer_ends_the_liggghts_run_with_130() {
    signal_ends_the_run(libc::SIGINT, "SIGINT", 130);
}

#[test]
fn process_time_limit_option_reaches_the_liggghts_run() {
    let fake = Fake::new("liggghts", SLEEPING_CHILD);
    let start = Instant::now();
    let bilayer = bilayer_run(&fake, &["--time-limit", "1.5"]);
    let (code, stderr) = exit_within(bilayer, Duration::from_secs(60));
    assert_eq!(code, Some(1), "{stderr}");
    assert!(stderr.contains("time limit of 1.5 s"), "{stderr}");
    assert!(start.elapsed() < Duration::from_secs(30));
    assert_all_dead(&fake.pids(Duration::ZERO));
}

#[test]
fn process_time_limit_option_refuses_a_non_positive_limit() {
    for bad in ["0", "-1", "nan", "inf", "soon"] {
        let out = std::process::Command::new(env!("CARGO_BIN_EXE_bilayer"))
            .args(["run", "--code", "liggghts", &format!("--time-limit={bad}")])
            .output()
            .unwrap();
        let stderr = String::from_utf8_lossy(&out.stderr);
        assert_eq!(out.status.code(), Some(2), "{bad}: {stderr}");
        assert!(
            stderr.contains("not a positive number of seconds"),
            "{stderr}"
        );
    }
}

#[test]
#[ignore = "needs mpirun"]
fn process_time_limit_kills_mpirun_ranks() {
    let Some(mpirun) = crate::support::require(&liggghts::MPIRUN) else {
        return;
    };
    let fake = Fake::new("rank", "echo $$ >> PIDS\nexec sleep 1000");
    let script = fake.script.display().to_string();
    let args = ["--allow-run-as-root", "-np", "2", &script];
    assert_killed_at_limit(&liggghts::MPIRUN, &mpirun, &args, &fake, 3);
    assert_eq!(
        fake.pids(Duration::ZERO).len(),
        2,
        "both ranks started within the limit"
    );
}

fn read_json(path: PathBuf) -> serde_json::Value {
    serde_json::from_str(&std::fs::read_to_string(path).unwrap()).unwrap()
}

/// The runs kept in `stopped`, the result of a `--runs 10000` stopped by a signal: marked
/// partial, with a reason that names the count, and at least one.
fn kept_partial(stopped: &Path) -> u64 {
    let record = read_json(stopped.join("run.json"));
    assert_eq!(record["status"], "partial", "{record}");
    let kept = read_json(stopped.join("summary.json"))["runs"]
        .as_u64()
        .unwrap();
    assert!((1..10000).contains(&kept), "{kept} runs kept");
    let reason = record["reason"].as_str().unwrap();
    assert!(reason.contains(&format!(" {kept} of 10000 ")), "{record}");
    kept
}

#[test]
fn sigint_during_a_native_ensemble_keeps_the_finished_runs_marked_partial() {
    let dir = tempfile::tempdir().unwrap();
    let file = dir.path().join("s.toml");
    let scene = crate::support::shortened("s46", 0.01, 0.02);
    std::fs::write(&file, scene.to_toml_string()).unwrap();
    let run = |out: &Path, runs: &str| {
        let (file, out) = (file.to_str().unwrap(), out.to_str().unwrap());
        std::process::Command::new(env!("CARGO_BIN_EXE_bilayer"))
            .args(["run", file, "--runs", runs, "--threads", "1", "--quiet"])
            .args(["--out", out])
            .stdout(std::process::Stdio::null())
            .stderr(std::process::Stdio::piped())
            .spawn()
            .unwrap()
    };
    let stopped = dir.path().join("stopped");
    let child = run(&stopped, "10000");
    // Runs of 0.03 simulated s: some finish within 3 s, not 10000.
    std::thread::sleep(Duration::from_secs(3));
    // SAFETY: a signal to the child this test started.
    assert_eq!(unsafe { libc::kill(child.id() as i32, libc::SIGINT) }, 0);
    let (code, stderr) = exit_within(child, Duration::from_secs(60));
    assert_eq!(code, Some(130), "{stderr}");
    assert!(
        stderr.contains("stopped by SIGINT or SIGTERM after"),
        "{stderr}"
    );
    let kept = kept_partial(&stopped);
    // The kept runs are runs 0..kept, bit for bit those of a run asked for that many.
    let whole = dir.path().join("whole");
    let (code, stderr) = exit_within(run(&whole, &kept.to_string()), Duration::from_secs(600));
    assert_eq!(code, Some(0), "{stderr}");
    assert_eq!(read_json(whole.join("run.json"))["status"], "complete");
    let stats = |d: &Path| std::fs::read_to_string(d.join("stats.csv")).unwrap();
    assert!(
        stats(&stopped) == stats(&whole),
        "the kept runs differ from runs 0..{kept}"
    );
}

/// `bilayer run` of a short s46 (0.01 s settle, 0.02 s sample) with `code`, one run at a
/// time, into `out`, its temporary directories in `tmp`.
fn external_run(code: &str, dir: &Path, out: &Path, runs: &str) -> std::process::Child {
    let file = dir.join("s.toml");
    let scene = crate::support::shortened("s46", 0.01, 0.02);
    std::fs::write(&file, scene.to_toml_string()).unwrap();
    let tmp = dir.join("tmp");
    std::fs::create_dir_all(&tmp).unwrap();
    std::process::Command::new(env!("CARGO_BIN_EXE_bilayer"))
        .arg("run")
        .arg(&file)
        .args(["--code", code, "--runs", runs, "--threads", "1", "--quiet"])
        .arg("--out")
        .arg(out)
        .env("TMPDIR", &tmp)
        .stdout(std::process::Stdio::null())
        .stderr(std::process::Stdio::piped())
        .spawn()
        .unwrap()
}

/// Waits until `tmp` has held `n` different run directories (runs are one at a time, so
/// run n - 2 has finished), failing after `within`.
fn wait_for_run_dirs(tmp: &Path, n: usize, within: Duration) {
    let deadline = Instant::now() + within;
    let mut seen = std::collections::BTreeSet::new();
    while seen.len() < n {
        assert!(Instant::now() < deadline, "saw only {seen:?} in {within:?}");
        seen.extend(entries(tmp));
        std::thread::sleep(Duration::from_millis(10));
    }
}

/// SIGINT to `bilayer run --code <code> --runs 10000` while its second run is running: the
/// running code is ended, its directory removed, the finished runs are written marked
/// partial (bit for bit a `--runs k` result) and bilayer exits with 130.
fn sigint_keeps_finished_external_runs(code: &str) {
    let dir = tempfile::tempdir().unwrap();
    let stopped = dir.path().join("stopped");
    let child = external_run(code, dir.path(), &stopped, "10000");
    wait_for_run_dirs(&dir.path().join("tmp"), 2, Duration::from_secs(300));
    // SAFETY: a signal to the child this test started.
    assert_eq!(unsafe { libc::kill(child.id() as i32, libc::SIGINT) }, 0);
    let (status, stderr) = exit_within(child, Duration::from_secs(60));
    assert_eq!(status, Some(130), "{stderr}");
    assert!(stderr.contains("SIGINT received"), "{stderr}");
    assert!(
        stderr.contains("stopped by SIGINT or SIGTERM after"),
        "{stderr}"
    );
    assert_eq!(entries(&dir.path().join("tmp")), Vec::<String>::new());
    let kept = kept_partial(&stopped);
    eprintln!("{code}: {kept} run(s) kept");
    let whole = dir.path().join("whole");
    let child = external_run(code, dir.path(), &whole, &kept.to_string());
    let (status, stderr) = exit_within(child, Duration::from_secs(600));
    assert_eq!(status, Some(0), "{stderr}");
    let stats = |d: &Path| std::fs::read_to_string(d.join("stats.csv")).unwrap();
    assert!(
        stats(&stopped) == stats(&whole),
        "the kept runs differ from runs 0..{kept}"
    );
}

#[test]
#[ignore = "needs liggghts"]
fn liggghts_sigint_during_an_ensemble_keeps_the_finished_runs_marked_partial() {
    if crate::support::require(&liggghts::LIGGGHTS).is_some() {
        sigint_keeps_finished_external_runs("liggghts");
    }
}

#[test]
#[ignore = "needs yade"]
fn yade_sigint_during_an_ensemble_keeps_the_finished_runs_marked_partial() {
    if crate::support::require(&yade::YADE).is_some() {
        let _one = crate::yade::yade_lock();
        sigint_keeps_finished_external_runs("yade");
    }
}

/// SIGTERM to a chunk runner (`jobs run PLAN --chunk 0`, as its executor's death sends it)
/// during a LIGGGHTS run: the code ends, the runner exits with 143 and removes the run's
/// temporary directory.
#[test]
fn process_sigterm_to_a_chunk_runner_removes_the_liggghts_run_dir() {
    let fake = Fake::new("liggghts", SLEEPING_CHILD);
    let plan = fake.dir.path().join("plan");
    let tmp = fake.dir.path().join("tmp");
    std::fs::create_dir_all(&tmp).unwrap();
    let bilayer = || {
        let mut command = std::process::Command::new(env!("CARGO_BIN_EXE_bilayer"));
        command
            .env("TMPDIR", &tmp)
            .env("BILAYER_LIGGGHTS", &fake.script);
        command
    };
    let planned = bilayer()
        .args(["jobs", "plan", "s46", "--code", "liggghts", "--chunks", "1"])
        .args(["--duration", "0.01", "--out"])
        .arg(&plan)
        .output()
        .unwrap();
    assert!(planned.status.success(), "{planned:?}");
    let runner = bilayer()
        .args(["jobs", "run"])
        .arg(&plan)
        .args(["--chunk", "0"])
        .stdout(std::process::Stdio::null())
        .stderr(std::process::Stdio::piped())
        .spawn()
        .unwrap();
    let pids = fake.pids(Duration::from_secs(120));
    assert_eq!(
        entries(&tmp).len(),
        1,
        "the run's directory exists while it runs"
    );
    // SAFETY: a signal to the child this test started.
    assert_eq!(unsafe { libc::kill(runner.id() as i32, libc::SIGTERM) }, 0);
    let (code, stderr) = exit_within(runner, Duration::from_secs(10));
    assert_eq!(code, Some(143), "{stderr}");
    assert_all_dead(&pids);
    assert_eq!(entries(&tmp), Vec::<String>::new());
}
