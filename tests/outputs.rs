//! Result directories that are complete or absent: derived names kept inside their directory,
//! `bilayer run` written through a locked temporary directory swapped in as a whole, never
//! into a stored reference or over foreign files, and a killed run losing nothing.

use crate::support::bilayer_in;
use bilayer::output::{
    join_name, recover_interrupted, Completeness, OutputError, Recovery, RunOutput, RESULT_WRITTEN,
};
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::process::{Child, Command};

/// The id of a process that has exited (and been reaped), so is certainly not running.
pub fn dead_pid() -> u32 {
    let mut child = Command::new("true").spawn().expect("true");
    let pid = child.id();
    child.wait().unwrap();
    assert!(!bilayer::output::process_alive(pid));
    pid
}

/// A running process (killed and reaped when dropped).
pub struct Live(Child);

impl Live {
    pub fn start() -> Live {
        Live(Command::new("sleep").arg("600").spawn().expect("sleep"))
    }
    pub fn pid(&self) -> u32 {
        self.0.id()
    }
}

impl Drop for Live {
    fn drop(&mut self) {
        let _ = self.0.kill();
        let _ = self.0.wait();
    }
}

/// Every file under `dir` with its bytes (relative paths).
pub fn contents(dir: &Path) -> BTreeMap<PathBuf, Vec<u8>> {
    let mut out = BTreeMap::new();
    let mut stack = vec![dir.to_path_buf()];
    while let Some(d) = stack.pop() {
        for entry in std::fs::read_dir(&d).unwrap() {
            let path = entry.unwrap().path();
            if path.is_dir() {
                stack.push(path);
            } else {
                let bytes = std::fs::read(&path).unwrap();
                out.insert(path.strip_prefix(dir).unwrap().to_path_buf(), bytes);
            }
        }
    }
    out
}

/// The names in `dir`, sorted.
pub fn names(dir: &Path) -> Vec<String> {
    let mut names: Vec<String> = std::fs::read_dir(dir)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    names.sort();
    names
}

/// s46 with a settle and transient of a few hundredths of a second, as a scene file.
fn tiny_scene_file(dir: &Path) -> PathBuf {
    let mut tiny = bilayer::scene::presets::load("s46").unwrap();
    tiny.time.settle = 0.05;
    tiny.time.transient = 0.02;
    let path = dir.join("tiny.toml");
    std::fs::write(&path, tiny.to_toml_string()).unwrap();
    path
}

/// Writes a fake complete result (its files as `bilayer run` names them) through
/// [`RunOutput`]; `tag` goes into every file.
fn write_complete(target: &Path, tag: &str, trajectory: bool) {
    let staged = RunOutput::begin(target).unwrap();
    for file in ["stats.csv", "pdf.csv", "summary.json", "scene.toml"] {
        std::fs::write(staged.path().join(file), format!("{tag} {file}")).unwrap();
    }
    if trajectory {
        std::fs::write(staged.path().join("trajectory.csv"), tag).unwrap();
    }
    bilayer::output::write_json(&staged.path().join("run.json"), &Completeness::Complete).unwrap();
    staged.commit().unwrap();
}

/// A directory laid out as a stored reference (provenance.json beside statistics).
fn fake_reference(dir: &Path) -> PathBuf {
    std::fs::create_dir_all(dir).unwrap();
    std::fs::write(dir.join("provenance.json"), "{\"scene\": \"s46\"}").unwrap();
    std::fs::write(dir.join("stats.csv"), "old").unwrap();
    dir.to_path_buf()
}

#[test]
fn a_name_with_a_path_is_refused_for_every_derived_path() {
    let root = tempfile::tempdir().unwrap();
    for bad in ["../../../x", "/etc", "a/b", "", "..", ".hidden"] {
        let err = join_name(root.path(), bad).unwrap_err().to_string();
        assert!(
            err.contains(&root.path().join(bad).display().to_string()),
            "{err}"
        );
        let reference =
            bilayer::reference::reference_dir(root.path(), bad, bilayer::codes::Code::Native);
        assert!(
            reference.is_err(),
            "reference dir of {bad:?}: {reference:?}"
        );
    }
    std::os::unix::fs::symlink("/tmp", root.path().join("link")).unwrap();
    let err = join_name(root.path(), "link").unwrap_err().to_string();
    assert!(err.contains("symbolic link"), "{err}");
    assert_eq!(
        join_name(root.path(), "s46-native").unwrap(),
        root.path().join("s46-native")
    );
}

#[test]
fn an_interrupted_write_leaves_the_old_complete_directory_untouched() {
    let tmp = tempfile::tempdir().unwrap();
    let target = tmp.path().join("s46-native");
    write_complete(&target, "first", true);
    let before = contents(&target);
    {
        // A run that fails half-way: some files written, one cut mid-row, then dropped.
        let staged = RunOutput::begin(&target).unwrap();
        std::fs::write(
            staged.path().join("trajectory.csv"),
            "time_s,step,id\n0.1,3",
        )
        .unwrap();
        std::fs::write(staged.path().join("stats.csv"), "second").unwrap();
        assert!(staged.path().starts_with(tmp.path()));
    }
    assert_eq!(contents(&target), before, "the old result changed");
    assert_eq!(
        names(tmp.path()),
        ["s46-native"],
        "temporaries or lock left behind"
    );
}

#[test]
fn a_commit_replaces_the_previous_result_as_a_whole() {
    let tmp = tempfile::tempdir().unwrap();
    let target = tmp.path().join("run");
    write_complete(&target, "first", true);
    write_complete(&target, "second", false);
    let after = contents(&target);
    assert!(
        !after.contains_key(Path::new("trajectory.csv")),
        "a stale trajectory.csv of the first run survived"
    );
    assert_eq!(after[Path::new("stats.csv")], b"second stats.csv");
    assert_eq!(names(tmp.path()), ["run"]);
}

#[test]
fn a_stored_reference_or_a_directory_with_other_files_is_not_replaced() {
    let tmp = tempfile::tempdir().unwrap();
    let reference = fake_reference(&tmp.path().join("native"));
    let err = RunOutput::begin(&reference).unwrap_err();
    assert!(
        matches!(err, OutputError::StoredReference { .. }),
        "{err:?}"
    );
    let msg = err.to_string();
    assert!(
        msg.contains(&reference.display().to_string()) && msg.contains("--out"),
        "{msg}"
    );
    let mine = tmp.path().join("mine");
    std::fs::create_dir(&mine).unwrap();
    std::fs::write(mine.join("notes.txt"), "keep me").unwrap();
    std::fs::write(mine.join("stats.csv"), "old").unwrap();
    let msg = RunOutput::begin(&mine).unwrap_err().to_string();
    assert!(
        msg.contains(&mine.display().to_string()) && msg.contains("notes.txt"),
        "{msg}"
    );
    let file = tmp.path().join("a-file");
    std::fs::write(&file, "x").unwrap();
    let msg = RunOutput::begin(&file).unwrap_err().to_string();
    assert!(msg.contains("a file, not a directory"), "{msg}");
    assert_eq!(std::fs::read(mine.join("notes.txt")).unwrap(), b"keep me");
    assert_eq!(names(tmp.path()), ["a-file", "mine", "native"]);
}

#[test]
fn files_that_appear_in_the_target_during_a_run_are_kept_and_so_is_the_new_result() {
    let tmp = tempfile::tempdir().unwrap();
    let target = tmp.path().join("run");
    write_complete(&target, "first", false);
    let staged = RunOutput::begin(&target).unwrap();
    std::fs::write(staged.path().join("stats.csv"), "second").unwrap();
    std::fs::write(target.join("notes.txt"), "written meanwhile").unwrap();
    let err = staged.commit().unwrap_err();
    let OutputError::KeptAside { kept, .. } = &err else {
        panic!("{err:?}");
    };
    assert!(err.to_string().contains("notes.txt"), "{err}");
    assert_eq!(std::fs::read(kept.join("stats.csv")).unwrap(), b"second");
    assert_eq!(
        std::fs::read(target.join("stats.csv")).unwrap(),
        b"first stats.csv"
    );
    assert!(target.join("notes.txt").is_file());
}

#[test]
fn a_second_writer_is_refused_with_the_owners_pid_and_a_dead_owners_lock_is_taken_over() {
    let tmp = tempfile::tempdir().unwrap();
    let target = tmp.path().join("run");
    let first = RunOutput::begin(&target).unwrap();
    let err = RunOutput::begin(&target).unwrap_err();
    assert!(
        matches!(err, OutputError::Locked { owner: Some(p), .. } if p == std::process::id()),
        "{err:?}"
    );
    assert!(
        err.to_string()
            .contains(&format!("pid {}", std::process::id())),
        "{err}"
    );
    drop(first);
    let dead = dead_pid();
    std::fs::write(tmp.path().join(".run.lock"), format!("{dead}\n")).unwrap();
    let again = RunOutput::begin(&target).unwrap();
    assert_eq!(again.took_over_from(), Some(dead));
}

#[test]
fn recovery_removes_only_temporaries_of_dead_owners_and_restores_a_dead_swap() {
    let tmp = tempfile::tempdir().unwrap();
    let target = tmp.path().join("run");
    let (live, dead) = (Live::start(), dead_pid());
    let dir = |name: String| {
        let path = tmp.path().join(name);
        std::fs::create_dir(&path).unwrap();
        std::fs::write(path.join("stats.csv"), "x").unwrap();
        path
    };
    let live_new = dir(format!(".run.new-{}", live.pid()));
    let dead_new = dir(format!(".run.new-{dead}"));
    let dead_old = dir(format!(".run.old-{dead}"));
    let unrelated = dir(format!(".other.new-{dead}"));
    let mut done = recover_interrupted(&target, RESULT_WRITTEN).unwrap();
    done.sort_by_key(|r| format!("{r:?}"));
    assert_eq!(
        done,
        [
            Recovery::LeftToLiveOwner(live_new.clone(), live.pid()),
            Recovery::Removed(dead_new.clone()),
            Recovery::Restored(dead_old.clone()),
        ]
    );
    assert!(live_new.is_dir() && unrelated.is_dir() && target.join("stats.csv").is_file());
    assert!(!dead_new.exists() && !dead_old.exists());
}

#[test]
fn bilayer_run_refuses_to_write_into_a_stored_reference() {
    let tmp = tempfile::tempdir().unwrap();
    let reference = fake_reference(&tmp.path().join("reference/s46/native"));
    let before = contents(&reference);
    let scene = tiny_scene_file(tmp.path());
    let out = bilayer_in(
        tmp.path(),
        &[
            "run",
            scene.to_str().unwrap(),
            "--duration",
            "0.01",
            "--out",
            "reference/s46/native",
        ],
    );
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(!out.status.success(), "{stderr}");
    assert!(
        stderr.contains("reference/s46/native")
            && stderr.contains("provenance.json")
            && stderr.contains("another --out"),
        "{stderr}"
    );
    assert_eq!(contents(&reference), before);
    assert_eq!(names(reference.parent().unwrap()), ["native"]);
}

#[test]
fn a_scene_named_like_a_path_writes_nothing_outside_out() {
    let tmp = tempfile::tempdir().unwrap();
    let work = tmp.path().join("a/b/c");
    std::fs::create_dir_all(&work).unwrap();
    let mut scene = bilayer::scene::presets::load("s46").unwrap();
    scene.name = "../../../escape".to_string();
    scene.time.settle = 0.05;
    scene.time.transient = 0.02;
    let file = work.join("escape.toml");
    std::fs::write(&file, scene.to_toml_string()).unwrap();
    for command in [
        &["run", "escape.toml", "--duration", "0.01"][..],
        &["tradeoff", "escape.toml"][..],
    ] {
        let out = bilayer_in(&work, command);
        let stderr = String::from_utf8_lossy(&out.stderr);
        assert!(!out.status.success(), "{command:?}: {stderr}");
        assert!(stderr.contains("escape"), "{command:?}: {stderr}");
        assert_eq!(names(tmp.path()), ["a"], "{command:?}: {stderr}");
        assert_eq!(names(&work), ["escape.toml"], "{command:?}: {stderr}");
    }
}

/// Waits (up to two minutes) until `path` is a non-empty file.
fn wait_for_data(path: &Path, child: &mut Child) {
    let start = std::time::Instant::now();
    while std::fs::metadata(path).map_or(true, |m| m.len() < 100) {
        assert!(
            child.try_wait().unwrap().is_none(),
            "the run ended before writing {}",
            path.display()
        );
        assert!(
            start.elapsed().as_secs() < 120,
            "{} never filled",
            path.display()
        );
        std::thread::sleep(std::time::Duration::from_millis(50));
    }
}

#[test]
fn a_killed_run_leaves_the_old_result_and_the_report_refuses_its_temporary() {
    let tmp = tempfile::tempdir().unwrap();
    let scene = tiny_scene_file(tmp.path());
    let scene = scene.to_str().unwrap();
    let short = [
        "run",
        scene,
        "--duration",
        "0.05",
        "--out",
        "run",
        "--threads",
        "1",
    ];
    let first = bilayer_in(tmp.path(), &short);
    assert!(
        first.status.success(),
        "{}",
        String::from_utf8_lossy(&first.stderr)
    );
    let before = contents(&tmp.path().join("run"));
    let mut long = Command::new(env!("CARGO_BIN_EXE_bilayer"))
        .current_dir(tmp.path())
        .args(["run", scene, "--duration", "600", "--out", "run"])
        .args(["--threads", "1", "--trajectory"])
        .stderr(std::process::Stdio::null())
        .spawn()
        .unwrap();
    let temp = tmp.path().join(format!(".run.new-{}", long.id()));
    wait_for_data(&temp.join("trajectory.csv"), &mut long);
    long.kill().unwrap();
    long.wait().unwrap();
    assert_eq!(
        contents(&tmp.path().join("run")),
        before,
        "the old result changed"
    );
    let marker = std::fs::read_to_string(temp.join("run.json")).unwrap();
    assert!(marker.contains("\"partial\""), "{marker}");
    let report = bilayer_in(
        tmp.path(),
        &["report", temp.to_str().unwrap(), "--out", "r"],
    );
    let stderr = String::from_utf8_lossy(&report.stderr);
    assert!(!report.status.success(), "{stderr}");
    assert!(
        stderr.contains("not a complete result") && stderr.contains("partial"),
        "{stderr}"
    );
    // The next run takes over the dead run's lock and removes its temporary directory.
    let next = bilayer_in(tmp.path(), &short);
    let stderr = String::from_utf8_lossy(&next.stderr);
    assert!(next.status.success(), "{stderr}");
    assert!(stderr.contains("took over the lock"), "{stderr}");
    assert_eq!(names(tmp.path()), ["run", "tiny.toml"]);
    let run_json = std::fs::read_to_string(tmp.path().join("run/run.json")).unwrap();
    assert!(run_json.contains("\"status\": \"complete\""), "{run_json}");
}

/// `write_csv`'s text (the csv crate from serde field names) reads back into the same rows:
/// header and cells cannot drift apart, None is an empty cell, a comma is quoted.
#[test]
fn csv_rows_read_back_into_the_same_rows() {
    #[derive(Debug, PartialEq, serde::Serialize, serde::Deserialize)]
    struct Row {
        code: String,
        dt: f64,
        steps: u64,
        cost: Option<f64>,
        pareto: bool,
    }
    let rows = vec![
        Row {
            code: "native, onset".into(),
            dt: 8e-7,
            steps: 12,
            cost: None,
            pareto: true,
        },
        Row {
            code: "yade".into(),
            dt: 0.1 + 0.2,
            steps: 0,
            cost: Some(1.5e-3),
            pareto: false,
        },
    ];
    let text = bilayer::output::csv_text(&rows).unwrap();
    assert!(text.starts_with("code,dt,steps,cost,pareto\n"), "{text}");
    let back: Vec<Row> = csv::Reader::from_reader(text.as_bytes())
        .deserialize()
        .collect::<Result<_, _>>()
        .unwrap();
    assert_eq!(back, rows);
}
