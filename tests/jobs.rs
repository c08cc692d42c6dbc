//! `bilayer jobs`: plans resume, merge exactly whatever the completion order and executor,
//! and refuse what is not theirs.

use crate::support;
use bilayer::codes::Code;
use bilayer::ensemble;
use bilayer::jobs::{self, ChunkState, Plan};
use bilayer::scene::Scene;
use std::path::{Path, PathBuf};
use std::process::{Command, Output};

const BIN: &str = env!("CARGO_BIN_EXE_bilayer");

/// s46 with a 0.5 s settle, no transient and a 1 s sample: a "1 s chunk".
fn one_second_s46() -> Scene {
    support::shortened("s46", 0.5, 1.0)
}

/// s46 reduced to 0.05 s + 0.05 s, for tests that need a chunk but not its statistics.
fn tiny_s46() -> Scene {
    support::shortened("s46", 0.05, 0.05)
}

fn bilayer(args: &[&str]) -> Output {
    Command::new(BIN).args(args).output().unwrap()
}

/// The status and both outputs of a command, for a failed assertion.
pub(crate) fn text(o: &Output) -> String {
    format!(
        "status {}\nstdout:\n{}\nstderr:\n{}",
        o.status,
        String::from_utf8_lossy(&o.stdout),
        String::from_utf8_lossy(&o.stderr)
    )
}

fn ok(args: &[&str]) -> Output {
    let o = bilayer(args);
    assert!(o.status.success(), "bilayer {args:?}: {}", text(&o));
    o
}

fn s(p: &Path) -> &str {
    p.to_str().unwrap()
}

/// Writes `scene` as a file in `dir` and makes a plan of one LIGGGHTS chunk of it.
fn liggghts_plan(dir: &Path, scene: &Scene) -> PathBuf {
    let toml = dir.join("l.toml");
    std::fs::write(&toml, scene.to_toml_string()).unwrap();
    let plan_dir = dir.join("l");
    ok(&[
        "jobs",
        "plan",
        s(&toml),
        "--out",
        s(&plan_dir),
        "--chunks",
        "1",
        "--code",
        "liggghts",
    ]);
    plan_dir
}

/// Writes `scene` as a file in `dir` and makes a plan of `chunks` native chunks of it.
fn make_plan(dir: &Path, name: &str, scene: &Scene, chunks: u64) -> PathBuf {
    let toml = dir.join(format!("{name}.toml"));
    std::fs::write(&toml, scene.to_toml_string()).unwrap();
    let plan = dir.join(name);
    ok(&[
        "jobs",
        "plan",
        s(&toml),
        "--out",
        s(&plan),
        "--chunks",
        &chunks.to_string(),
    ]);
    plan
}

/// The three files of a result that must be bit-identical.
fn statistics(dir: &Path) -> Vec<(String, Vec<u8>)> {
    ["stats.csv", "summary.json", "pdf.csv"]
        .iter()
        .map(|f| {
            let bytes = std::fs::read(dir.join(f))
                .unwrap_or_else(|e| panic!("{}: {e}", dir.join(f).display()));
            (f.to_string(), bytes)
        })
        .collect()
}

fn assert_same_statistics(a: &Path, b: &Path) {
    for ((name, x), (_, y)) in statistics(a).iter().zip(statistics(b)) {
        assert!(
            *x == y,
            "{name} differs between {} and {}",
            a.display(),
            b.display()
        );
    }
}

/// What `bilayer run --runs K` writes for the scene: the reference of every comparison.
fn run_ensemble(scene: &Scene, code: Code, runs: u64, out: &Path) {
    let e = ensemble::run(&scene.validated().unwrap(), code, runs, &|_| {}, None).unwrap();
    std::fs::create_dir_all(out).unwrap();
    bilayer::output::write_statistics(&e.summary, out).unwrap();
}

/// Chunks that finish in any order merge to the ensemble of `bilayer run --runs 3`, bit for
/// bit, through the library and through `bilayer jobs merge`.
#[test]
fn jobs_merge_is_bit_identical_to_run_whatever_the_completion_order() {
    let tmp = tempfile::tempdir().unwrap();
    let scene = one_second_s46();
    let plan_dir = make_plan(tmp.path(), "plan", &scene, 3);
    let plan = Plan::open(&plan_dir).unwrap();
    for index in [2, 0, 1] {
        let outcome = jobs::run_chunk(&plan, &plan.chunks()[index], None, &|_| {}).unwrap();
        assert_eq!(outcome, jobs::ChunkOutcome::Ran);
    }
    // A re-run skips every chunk.
    for chunk in plan.chunks() {
        assert_eq!(
            jobs::run_chunk(&plan, chunk, None, &|_| {}).unwrap(),
            jobs::ChunkOutcome::AlreadyDone
        );
    }
    let merged = tmp.path().join("merged");
    ok(&["jobs", "merge", s(&plan_dir), "--out", s(&merged)]);
    let reference = tmp.path().join("reference");
    run_ensemble(&scene, Code::Native, 3, &reference);
    assert_same_statistics(&merged, &reference);
    // And the CLI's own `bilayer run --runs 3`.
    let toml = tmp.path().join("plan.toml");
    let run_out = tmp.path().join("run");
    ok(&["run", s(&toml), "--runs", "3", "--out", s(&run_out)]);
    assert_same_statistics(&merged, &run_out);
    let run_json = std::fs::read_to_string(merged.join("run.json")).unwrap();
    assert!(
        run_json.contains("\"status\": \"complete\"") && run_json.contains(plan.id()),
        "{run_json}"
    );
}

/// Killing the local executor after its first chunk is complete keeps that chunk, leaves no
/// half-written one, and a re-run finishes with the result of an uninterrupted run.
#[test]
fn jobs_resume_after_the_local_executor_is_interrupted() {
    let tmp = tempfile::tempdir().unwrap();
    let scene = one_second_s46();
    let plan_dir = make_plan(tmp.path(), "plan", &scene, 3);
    let plan = Plan::open(&plan_dir).unwrap();
    let mut child = Command::new(BIN)
        .args(["jobs", "run", s(&plan_dir), "--jobs", "1"])
        .stdout(std::process::Stdio::null())
        .stderr(std::process::Stdio::null())
        .spawn()
        .unwrap();
    let done = |plan: &Plan| {
        jobs::status(plan)
            .iter()
            .filter(|s| matches!(s.state, ChunkState::Done))
            .count()
    };
    let started = std::time::Instant::now();
    while done(&plan) == 0 {
        assert!(
            child.try_wait().unwrap().is_none(),
            "the executor ended before it was killed"
        );
        assert!(
            started.elapsed().as_secs() < 300,
            "no chunk finished in 300 s"
        );
        std::thread::sleep(std::time::Duration::from_millis(50));
    }
    child.kill().unwrap(); // SIGKILL
    child.wait().unwrap();
    // Its chunk child dies with it; give the kernel a moment to deliver the signal.
    std::thread::sleep(std::time::Duration::from_millis(500));
    let after_kill = jobs::status(&plan);
    let finished = done(&plan);
    assert!(
        (1..3).contains(&finished),
        "{finished} chunks done after the kill"
    );
    for st in &after_kill {
        assert!(
            matches!(st.state, ChunkState::Done | ChunkState::Missing),
            "chunk {}: {:?}",
            st.chunk.index,
            st.state
        );
    }
    for entry in std::fs::read_dir(plan_dir.join("chunks")).unwrap() {
        let name = entry.unwrap().file_name().to_string_lossy().into_owned();
        assert!(
            name.starts_with('.') || plan.chunks().iter().any(|c| c.id == name),
            "unexpected entry {name}"
        );
    }
    ok(&["jobs", "run", s(&plan_dir)]);
    assert_eq!(done(&plan), 3);
    let merged = tmp.path().join("merged");
    ok(&["jobs", "merge", s(&plan_dir), "--out", s(&merged)]);
    let reference = tmp.path().join("reference");
    run_ensemble(&scene, Code::Native, 3, &reference);
    assert_same_statistics(&merged, &reference);
}

/// A chunk result whose recorder.json was altered, one copied from another plan, and one of
/// another chunk of the same plan are refused, each with its path.
#[test]
fn jobs_refuse_a_corrupted_chunk_and_a_chunk_of_another_plan() {
    let tmp = tempfile::tempdir().unwrap();
    let plan_dir = make_plan(tmp.path(), "a", &tiny_s46(), 3);
    ok(&["jobs", "run", s(&plan_dir)]);
    let plan = Plan::open(&plan_dir).unwrap();
    let chunk_dir = |i: usize| plan.chunk_dir(&plan.chunks()[i]);

    // Corrupt one digit of chunk 0's accumulators.
    let recorder = chunk_dir(0).join("recorder.json");
    let mut bytes = std::fs::read(&recorder).unwrap();
    let at = bytes.iter().rposition(|b| b.is_ascii_digit()).unwrap();
    bytes[at] = if bytes[at] == b'1' { b'2' } else { b'1' };
    std::fs::write(&recorder, &bytes).unwrap();
    let err = jobs::merge(&plan, Code::Native).unwrap_err().to_string();
    assert!(
        err.contains(s(&chunk_dir(0))) && err.contains("corrupt"),
        "{err}"
    );
    let o = bilayer(&[
        "jobs",
        "merge",
        s(&plan_dir),
        "--out",
        s(&tmp.path().join("m")),
    ]);
    assert!(
        !o.status.success() && text(&o).contains(s(&chunk_dir(0))),
        "{}",
        text(&o)
    );
    let status = text(&ok(&["jobs", "status", s(&plan_dir)]));
    assert!(status.contains("1 refused"), "{status}");
    // A refused result is not overwritten by a re-run either.
    let o = bilayer(&["jobs", "run", s(&plan_dir), "--chunk", "0"]);
    assert!(
        !o.status.success() && text(&o).contains("refused"),
        "{}",
        text(&o)
    );

    // Chunk 1's directory replaced by chunk 1 of another plan (same scene, 2 chunks: same
    // chunk id, another plan id).
    let other_dir = make_plan(tmp.path(), "b", &tiny_s46(), 2);
    ok(&["jobs", "run", s(&other_dir), "--chunk", "1"]);
    let other = Plan::open(&other_dir).unwrap();
    assert_eq!(other.chunks()[1].id, plan.chunks()[1].id);
    std::fs::remove_dir_all(chunk_dir(1)).unwrap();
    copy_dir(&other.chunk_dir(&other.chunks()[1]), &chunk_dir(1));
    let err = jobs::load_chunk(&plan, &plan.chunks()[1])
        .unwrap_err()
        .to_string();
    assert!(
        err.contains(s(&chunk_dir(1))) && err.contains("belongs to plan"),
        "{err}"
    );

    // Chunk 2's directory holding chunk 1's result of this plan.
    std::fs::remove_dir_all(chunk_dir(2)).unwrap();
    std::fs::remove_dir_all(chunk_dir(1)).unwrap();
    ok(&["jobs", "run", s(&plan_dir), "--chunk", "1"]);
    copy_dir(&chunk_dir(1), &chunk_dir(2));
    let err = jobs::load_chunk(&plan, &plan.chunks()[2])
        .unwrap_err()
        .to_string();
    assert!(
        err.contains(s(&chunk_dir(2))) && err.contains("not chunk 2"),
        "{err}"
    );
}

fn copy_dir(from: &Path, to: &Path) {
    std::fs::create_dir_all(to).unwrap();
    for entry in std::fs::read_dir(from).unwrap() {
        let entry = entry.unwrap();
        std::fs::copy(entry.path(), to.join(entry.file_name())).unwrap();
    }
}

/// A scene that does not validate is refused by `jobs plan`, and a plan.json whose scene was
/// edited into an invalid one is refused by `jobs run` before any chunk runs.
#[test]
fn jobs_plan_whose_scene_does_not_validate_is_refused_before_anything_runs() {
    let tmp = tempfile::tempdir().unwrap();
    let bad = tmp.path().join("bad.toml");
    let text_ = tiny_s46()
        .to_toml_string()
        .replace("frequency = 70.0", "frequency = -70.0");
    assert!(text_.contains("frequency = -70.0"));
    std::fs::write(&bad, &text_).unwrap();
    let out = tmp.path().join("p");
    let o = bilayer(&["jobs", "plan", s(&bad), "--out", s(&out), "--chunks", "2"]);
    assert!(
        !o.status.success() && text(&o).contains("drive.frequency"),
        "{}",
        text(&o)
    );
    assert!(!out.join("plan.json").exists());

    let plan_dir = make_plan(tmp.path(), "good", &tiny_s46(), 2);
    let manifest = plan_dir.join("plan.json");
    let edited = std::fs::read_to_string(&manifest)
        .unwrap()
        .replace("frequency = 70.0", "frequency = -70.0");
    std::fs::write(&manifest, edited).unwrap();
    for args in [
        vec!["jobs", "run", s(&plan_dir)],
        vec!["jobs", "run", s(&plan_dir), "--executor", "slurm"],
        vec!["jobs", "run", s(&plan_dir), "--chunk", "0"],
    ] {
        let o = bilayer(&args);
        assert!(
            !o.status.success() && text(&o).contains("does not validate"),
            "{args:?}: {}",
            text(&o)
        );
    }
    let chunks = std::fs::read_dir(plan_dir.join("chunks")).unwrap().count();
    let logs = std::fs::read_dir(plan_dir.join("logs")).unwrap().count();
    assert_eq!((chunks, logs), (0, 0), "something ran");
    assert!(!plan_dir.join("slurm").exists(), "something was submitted");
}

/// A plan directory of another plan format is refused, naming the format and the bilayer
/// that wrote it.
#[test]
fn jobs_plan_of_another_format_version_is_refused_with_the_version() {
    let tmp = tempfile::tempdir().unwrap();
    let plan_dir = make_plan(tmp.path(), "p", &tiny_s46(), 1);
    let manifest = plan_dir.join("plan.json");
    let mut value: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&manifest).unwrap()).unwrap();
    value["format"] = 0.into();
    value["bilayer_version"] = "0.0.9".into();
    std::fs::write(&manifest, value.to_string()).unwrap();
    for args in [
        vec!["jobs", "run", s(&plan_dir)],
        vec!["jobs", "status", s(&plan_dir)],
        vec!["jobs", "merge", s(&plan_dir)],
    ] {
        let o = bilayer(&args);
        let t = text(&o);
        assert!(
            !o.status.success() && t.contains("plan format 0") && t.contains("0.0.9"),
            "{args:?}: {t}"
        );
    }
}

/// A chunk whose run fails (springs too soft: the overlap check) is recorded with its log at
/// every attempt, does not stop the other chunks, and after three attempts is reported and
/// no longer run.
#[test]
fn jobs_chunk_that_fails_three_times_is_reported_not_retried() {
    let tmp = tempfile::tempdir().unwrap();
    let mut soft = tiny_s46();
    soft.contact.collision_time = 5e-4;
    soft.time.settle = 0.1;
    soft.time.sample = 0.1;
    let plan_dir = make_plan(tmp.path(), "p", &soft, 2);
    let plan = Plan::open(&plan_dir).unwrap();
    for attempt in 1..=3 {
        let o = bilayer(&["jobs", "run", s(&plan_dir)]);
        let t = text(&o);
        assert!(!o.status.success(), "attempt {attempt}: {t}");
        assert!(
            t.contains(&format!("failed {attempt} time(s)")) && t.contains("overlap"),
            "attempt {attempt}: {t}"
        );
        assert!(t.contains(s(&plan.log_file(&plan.chunks()[0]))), "{t}");
    }
    let log = std::fs::read_to_string(plan.log_file(&plan.chunks()[0])).unwrap();
    assert_eq!(log.matches("(attempt ").count(), 3, "{log}");
    let o = bilayer(&["jobs", "run", s(&plan_dir)]);
    let t = text(&o);
    assert!(
        !o.status.success() && t.contains("nothing to run") && t.contains("not retried"),
        "{t}"
    );
    let status = text(&ok(&["jobs", "status", s(&plan_dir)]));
    assert!(status.contains("2 failed"), "{status}");
}

/// Whether a Slurm test can run: sbatch and a reachable controller. Under CI a missing Slurm
/// fails the test; elsewhere it is skipped with the reason.
pub(crate) fn require_slurm() -> bool {
    let probe = Command::new("sinfo").args(["-h", "-o", "%T"]).output();
    let problem = match probe {
        Ok(o) if o.status.success() && !o.stdout.is_empty() => return true,
        Ok(o) => format!(
            "sinfo failed: {} (start a cluster with `bash ci/slurm.sh start` and export \
             SLURM_CONF)",
            String::from_utf8_lossy(&o.stderr).trim()
        ),
        Err(e) => format!("sinfo not found ({e}): apt-get install slurm-client"),
    };
    if std::env::var_os("CI").is_some() {
        panic!("CI is set, so the Slurm tests must run: {problem}");
    }
    eprintln!("SKIPPED (no Slurm): {problem}");
    false
}

/// Three 1 s native chunks as a Slurm job array merge bit for bit to the same plan run by
/// the local executor and to `bilayer run --runs 3`; resubmitting a finished plan submits
/// nothing.
#[test]
#[ignore = "needs slurm"]
fn jobs_slurm_array_merges_bit_identically_to_local_and_run() {
    if !require_slurm() {
        return;
    }
    let tmp = tempfile::tempdir().unwrap();
    let scene = one_second_s46();
    let slurm_plan = make_plan(tmp.path(), "slurm", &scene, 3);
    let o = ok(&[
        "jobs",
        "run",
        s(&slurm_plan),
        "--executor",
        "slurm",
        "--jobs",
        "2",
    ]);
    let t = text(&o);
    assert!(t.contains("submitted Slurm job"), "{t}");
    let script = std::fs::read_to_string(slurm_plan.join("slurm/array-0.sh")).unwrap();
    assert!(
        script.contains("--chunk \"$SLURM_ARRAY_TASK_ID\""),
        "{script}"
    );
    let logs: Vec<String> = std::fs::read_dir(slurm_plan.join("logs"))
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    assert_eq!(
        logs.iter().filter(|l| l.starts_with("slurm-")).count(),
        3,
        "{logs:?}"
    );
    let again = text(&ok(&["jobs", "run", s(&slurm_plan), "--executor", "slurm"]));
    assert!(again.contains("nothing to run"), "{again}");
    assert!(!slurm_plan.join("slurm/array-1.sh").exists());

    let local_plan = make_plan(tmp.path(), "local", &scene, 3);
    ok(&["jobs", "run", s(&local_plan)]);
    let (from_slurm, from_local) = (tmp.path().join("ms"), tmp.path().join("ml"));
    ok(&["jobs", "merge", s(&slurm_plan), "--out", s(&from_slurm)]);
    ok(&["jobs", "merge", s(&local_plan), "--out", s(&from_local)]);
    assert_same_statistics(&from_slurm, &from_local);
    let run_out = tmp.path().join("run");
    ok(&[
        "run",
        s(&tmp.path().join("slurm.toml")),
        "--runs",
        "3",
        "--out",
        s(&run_out),
    ]);
    assert_same_statistics(&from_slurm, &run_out);
}

/// sbatch refusing the job (an unknown partition) gives sbatch's message and what to do, and
/// leaves the chunks missing.
#[test]
#[ignore = "needs slurm"]
fn jobs_slurm_submission_failure_says_what_to_do() {
    if !require_slurm() {
        return;
    }
    let tmp = tempfile::tempdir().unwrap();
    let plan_dir = make_plan(tmp.path(), "p", &tiny_s46(), 1);
    let submit = |partition: &str| {
        let args = ["jobs", "run", s(&plan_dir), "--executor", "slurm"];
        bilayer(&[&args[..], &["--partition", partition]].concat())
    };
    let o = submit("no_such_partition");
    let t = text(&o);
    assert!(
        !o.status.success() && t.contains("sbatch failed") && t.contains("partition"),
        "{t}"
    );
    let o = submit("debug;touch /tmp/x");
    assert!(
        !o.status.success() && text(&o).contains("refused for Slurm"),
        "{}",
        text(&o)
    );
    let status = text(&ok(&["jobs", "status", s(&plan_dir)]));
    assert!(status.contains("1 missing"), "{status}");
}

/// A short LIGGGHTS chunk goes through the same chunk runner and merges to what the ensemble
/// of one LIGGGHTS run gives.
#[test]
#[ignore = "needs liggghts"]
fn jobs_liggghts_chunk_merges_like_run() {
    if support::require(&bilayer::codes::liggghts::LIGGGHTS).is_none() {
        return;
    }
    let tmp = tempfile::tempdir().unwrap();
    let scene = tiny_s46();
    let plan_dir = liggghts_plan(tmp.path(), &scene);
    ok(&["jobs", "run", s(&plan_dir)]);
    let merged = tmp.path().join("merged");
    ok(&["jobs", "merge", s(&plan_dir), "--out", s(&merged)]);
    let reference = tmp.path().join("reference");
    run_ensemble(&scene, Code::Liggghts, 1, &reference);
    assert_same_statistics(&merged, &reference);
    let run_json = std::fs::read_to_string(merged.join("run.json")).unwrap();
    assert!(run_json.contains("\"code\": \"liggghts\""), "{run_json}");
}

/// Processes (other than zombies) whose environment holds `marker` (set on the executor and
/// inherited by its chunk children and their LIGGGHTS).
fn processes_marked(marker: &str) -> Vec<String> {
    let mut found = Vec::new();
    for entry in std::fs::read_dir("/proc").unwrap().flatten() {
        let dir = entry.path();
        let Ok(environ) = std::fs::read(dir.join("environ")) else {
            continue;
        };
        let marked = environ
            .split(|&b| b == 0)
            .any(|kv| kv == format!("BILAYER_TEST_MARK={marker}").as_bytes());
        let status = std::fs::read_to_string(dir.join("status")).unwrap_or_default();
        if marked && !status.contains("State:\tZ") {
            let cmdline = std::fs::read(dir.join("cmdline")).unwrap_or_default();
            found.push(String::from_utf8_lossy(&cmdline).replace('\0', " "));
        }
    }
    found
}

/// SIGTERM to the local executor while a chunk's LIGGGHTS runs ends LIGGGHTS too: the chunk
/// child is told by SIGTERM (not SIGKILL) that its executor died, and ends its external run
/// before exiting. (With SIGKILL, the chunk died at once and its LIGGGHTS, in a session of its
/// own, ran on as an orphan.)
#[test]
#[ignore = "needs liggghts"]
fn jobs_interrupt_of_the_local_executor_leaves_no_liggghts_running() {
    if support::require(&bilayer::codes::liggghts::LIGGGHTS).is_none() {
        return;
    }
    let tmp = tempfile::tempdir().unwrap();
    let scene = support::shortened("s46", 1.0, 30.0);
    let plan_dir = liggghts_plan(tmp.path(), &scene);
    let marker = format!("{}-{}", std::process::id(), tmp.path().display());
    let mut executor = Command::new(BIN)
        .args(["jobs", "run", s(&plan_dir)])
        .env("BILAYER_TEST_MARK", &marker)
        .stdout(std::process::Stdio::null())
        .stderr(std::process::Stdio::null())
        .spawn()
        .unwrap();
    let started = std::time::Instant::now();
    while !processes_marked(&marker)
        .iter()
        .any(|c| c.starts_with("/usr/bin/liggghts") || c.contains("liggghts -in"))
    {
        assert!(
            started.elapsed().as_secs() < 120,
            "LIGGGHTS did not start in 120 s: {:?}",
            processes_marked(&marker)
        );
        assert!(executor.try_wait().unwrap().is_none(), "the executor ended");
        std::thread::sleep(std::time::Duration::from_millis(100));
    }
    // SAFETY: kill(2) on our own child's pid.
    unsafe { libc::kill(executor.id() as i32, libc::SIGTERM) };
    let status = executor.wait().unwrap();
    assert_eq!(status.code(), Some(143), "{status}");
    let deadline = std::time::Instant::now() + std::time::Duration::from_secs(10);
    let mut left = processes_marked(&marker);
    while !left.is_empty() && std::time::Instant::now() < deadline {
        std::thread::sleep(std::time::Duration::from_millis(200));
        left = processes_marked(&marker);
    }
    assert!(
        left.is_empty(),
        "still running after the executor's SIGTERM: {left:?}"
    );
    assert!(matches!(
        jobs::status(&Plan::open(&plan_dir).unwrap())[0].state,
        ChunkState::Missing
    ));
}

/// A Slurm task cancelled while it runs (as a time limit, the memory limit or a failed node
/// would end it) stores no result and records no failure itself: the waiting executor says
/// how Slurm ended it and counts a failed attempt, so the chunk is neither "running" forever
/// nor retried forever.
#[test]
#[ignore = "needs slurm"]
fn jobs_slurm_task_cancelled_while_running_is_reported_with_its_slurm_state() {
    if !require_slurm() {
        return;
    }
    let tmp = tempfile::tempdir().unwrap();
    let plan_dir = make_plan(tmp.path(), "p", &support::shortened("s46", 0.5, 60.0), 1);
    let plan = Plan::open(&plan_dir).unwrap();
    let executor = Command::new(BIN)
        .args(["jobs", "run", s(&plan_dir), "--executor", "slurm"])
        .stdout(std::process::Stdio::piped())
        .stderr(std::process::Stdio::piped())
        .spawn()
        .unwrap();
    let marker = plan
        .dir()
        .join("state")
        .join(format!("{}.running", plan.chunks()[0].id));
    let started = std::time::Instant::now();
    while !marker.exists() {
        assert!(
            started.elapsed().as_secs() < 120,
            "the task did not start in 120 s"
        );
        std::thread::sleep(std::time::Duration::from_millis(100));
    }
    let queue = Command::new("squeue")
        .args(["-h", "-o", "%F|%o"])
        .output()
        .unwrap();
    let queue = String::from_utf8_lossy(&queue.stdout).into_owned();
    let job = queue
        .lines()
        .find(|l| l.contains(s(&plan_dir)))
        .and_then(|l| l.split('|').next())
        .unwrap_or_else(|| panic!("the plan's job is not in the queue:\n{queue}"))
        .to_string();
    let cancel = Command::new("scancel").arg(&job).status().unwrap();
    assert!(cancel.success());
    let o = executor.wait_with_output().unwrap();
    let t = text(&o);
    assert!(!o.status.success(), "{t}");
    assert!(
        t.contains(&format!("Slurm job {job} task 0 ended CANCELLED"))
            && t.contains("without storing a result"),
        "{t}"
    );
    match &jobs::status(&plan)[0].state {
        ChunkState::Failed(f) => {
            assert_eq!(f.attempts, 1, "{f:?}");
            assert!(f.error.contains("CANCELLED"), "{f:?}");
        }
        other => panic!("chunk state {other:?}"),
    }
}

/// A plan as git carries it (the references' plans are committed): `plan.json` and the
/// finished chunks, without the empty `state/` and `logs/`. The local executor resumes it in
/// the fresh clone and runs the rest, instead of failing every chunk on a missing log folder.
#[test]
fn a_plan_without_its_state_and_logs_folders_resumes() {
    let tmp = tempfile::tempdir().unwrap();
    let plan_dir = make_plan(tmp.path(), "plan", &tiny_s46(), 2);
    let plan = Plan::open(&plan_dir).unwrap();
    jobs::run_chunk(&plan, &plan.chunks()[0], None, &|_| {}).unwrap();
    for sub in ["state", "logs"] {
        std::fs::remove_dir_all(plan_dir.join(sub)).unwrap();
    }
    let o = ok(&["jobs", "run", s(&plan_dir), "--jobs", "1"]);
    assert!(plan_dir.join("logs").is_dir(), "{}", text(&o));
    let states: Vec<ChunkState> = jobs::status(&plan).into_iter().map(|s| s.state).collect();
    assert!(
        states.iter().all(|s| matches!(s, ChunkState::Done)),
        "{states:?}\n{}",
        text(&o)
    );
}

/// A second process on the same plan: a chunk another live process started after this
/// executor listed its chunks is left to it (its end says so), not failed as "already
/// running"; the chunks nobody holds run, and the plan merges once the other process's chunk
/// is done.
#[test]
fn a_chunk_taken_by_another_process_after_the_listing_is_skipped_not_failed() {
    let dir = tempfile::tempdir().unwrap();
    let plan_dir = make_plan(dir.path(), "p", &tiny_s46(), 2);
    let plan = Plan::open(&plan_dir).unwrap();
    let listed = jobs::local::runnable(&plan);
    assert_eq!(listed.len(), 2, "a new plan's chunks are all runnable");
    // Another process (this test's, alive) takes chunk 0 after the listing.
    plan.make_work_dirs().unwrap();
    let taken = &listed[0];
    let marker = plan.state_file(taken, "running");
    let line = format!("{} {}\n", std::process::id(), jobs::host_name());
    std::fs::write(&marker, line).unwrap();
    let ends = jobs::local::run(&plan, Path::new(BIN), &listed, 1, &[], &|_| {});
    let end_of = |index: usize| ends.iter().find(|e| e.chunk.index == index).unwrap();
    let skipped = end_of(taken.index);
    assert_eq!(skipped.skipped, Some("running"), "{skipped:?}");
    assert!(
        skipped.ok,
        "a chunk left to another process is no failure: {skipped:?}"
    );
    let other = end_of(listed[1].index);
    assert!(other.ok && other.skipped.is_none(), "{other:?}");
    let states: Vec<&'static str> = jobs::status(&plan).iter().map(|s| s.state.word()).collect();
    assert_eq!(states, ["running", "done"]);
    assert!(
        !jobs::state_of(&plan, taken).runnable(),
        "the taken chunk stays the other process's"
    );
    // The other process ends without a result; the chunk is runnable again and completes.
    std::fs::remove_file(&marker).unwrap();
    ok(&["jobs", "run", s(&plan_dir)]);
    ok(&[
        "jobs",
        "merge",
        s(&plan_dir),
        "--out",
        s(&dir.path().join("merged")),
    ]);
}
