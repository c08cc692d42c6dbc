//! Files of plans, stored references and result directories, which travel as clones and
//! archives: every read is bounded and refuses what is not a regular file without blocking
//! (a link to /dev/zero, a FIFO), and a stored reference's statistics are believed only when
//! its summary.json is what its recorder.json finishes to and its counts are ones bilayer can
//! have recorded.

use bilayer::stats::moments::Moments;
use proptest::prelude::*;
use std::path::{Path, PathBuf};
use std::process::{Command, Output, Stdio};
use std::time::{Duration, Instant};

/// Longest a refusal may take: the commands read nothing large and must not block.
const DEADLINE: Duration = Duration::from_secs(20);

/// Runs bilayer with `args` under a 4 GiB address-space limit (a read of /dev/zero without
/// bound exceeds it), killed and failed if it takes longer than [`DEADLINE`].
fn bilayer(args: &[&str]) -> Output {
    let mut child = Command::new("sh")
        .arg("-c")
        .arg("ulimit -v 4194304; exec \"$0\" \"$@\"")
        .arg(env!("CARGO_BIN_EXE_bilayer"))
        .args(args)
        .stdin(Stdio::null())
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    let started = Instant::now();
    while child.try_wait().unwrap().is_none() {
        if started.elapsed() > DEADLINE {
            child.kill().unwrap();
            panic!("bilayer {args:?} still running after {DEADLINE:?}: it blocks");
        }
        std::thread::sleep(Duration::from_millis(50));
    }
    child.wait_with_output().unwrap()
}

fn stderr(o: &Output) -> String {
    String::from_utf8_lossy(&o.stderr).into_owned()
}

/// Asserts that `o` failed with a message naming `path` and containing `what`.
fn refused(o: &Output, path: &Path, what: &str) {
    let err = stderr(o);
    assert!(!o.status.success(), "accepted: {err}");
    assert!(
        err.contains(&path.display().to_string()) && err.contains(what),
        "wanted {} and `{what}` in: {err}",
        path.display()
    );
}

fn s(p: &Path) -> &str {
    p.to_str().unwrap()
}

fn link_to_dev_zero(path: &Path) {
    std::fs::remove_file(path).unwrap();
    std::os::unix::fs::symlink("/dev/zero", path).unwrap();
}

fn make_fifo(path: &Path) {
    let c = std::ffi::CString::new(s(path)).unwrap();
    assert_eq!(unsafe { libc::mkfifo(c.as_ptr(), 0o600) }, 0);
}

/// A copy of the stored ph native reference (the smallest: 4 groups) as `<root>/ph/native`.
fn stored_copy(root: &Path) -> PathBuf {
    let from = Path::new(env!("CARGO_MANIFEST_DIR")).join("reference/ph/native");
    let to = root.join("ph/native");
    std::fs::create_dir_all(&to).unwrap();
    for entry in std::fs::read_dir(&from).unwrap() {
        let entry = entry.unwrap();
        std::fs::copy(entry.path(), to.join(entry.file_name())).unwrap();
    }
    to
}

/// A plan of one native chunk of a tiny s46, not run.
fn tiny_plan(dir: &Path) -> PathBuf {
    let scene = super::tiny("s46");
    let toml = dir.join("s.toml");
    std::fs::write(&toml, scene.to_toml_string()).unwrap();
    let plan = dir.join("plan");
    let o = bilayer(&["jobs", "plan", s(&toml), "--out", s(&plan), "--chunks", "1"]);
    assert!(o.status.success(), "{}", stderr(&o));
    plan
}

fn report(dir: &Path, out: &Path) -> Output {
    bilayer(&["report", s(dir), "--out", s(out)])
}

#[test]
fn a_plan_json_linked_to_dev_zero_is_refused_naming_it() {
    let tmp = tempfile::tempdir().unwrap();
    let plan = tiny_plan(tmp.path());
    let manifest = plan.join("plan.json");
    link_to_dev_zero(&manifest);
    let merged = tmp.path().join("m");
    for args in [
        vec!["status", s(&plan)],
        vec!["merge", s(&plan), "--out", s(&merged)],
    ] {
        let o = bilayer(&[&["jobs"], args.as_slice()].concat());
        refused(&o, &manifest, "a device, not a regular file");
    }
}

#[test]
fn a_fifo_in_place_of_a_chunks_result_json_does_not_block_status_or_merge() {
    let tmp = tempfile::tempdir().unwrap();
    let plan_dir = tiny_plan(tmp.path());
    let plan = bilayer::jobs::Plan::open(&plan_dir).unwrap();
    let chunk = plan.chunk_dir(&plan.chunks()[0]);
    std::fs::create_dir_all(&chunk).unwrap();
    let result = chunk.join("result.json");
    make_fifo(&result);
    let o = bilayer(&["jobs", "status", s(&plan_dir)]);
    let shown = String::from_utf8_lossy(&o.stdout).into_owned() + &stderr(&o);
    assert!(
        shown.contains(s(&result)) && shown.contains("a FIFO"),
        "{shown}"
    );
    let merged = tmp.path().join("m");
    let o = bilayer(&["jobs", "merge", s(&plan_dir), "--out", s(&merged)]);
    refused(&o, &result, "a FIFO");
}

#[test]
fn a_references_summary_recorder_or_provenance_linked_to_dev_zero_is_refused_naming_it() {
    for file in ["summary.json", "recorder.json", "provenance.json"] {
        let tmp = tempfile::tempdir().unwrap();
        let dir = stored_copy(tmp.path());
        link_to_dev_zero(&dir.join(file));
        let o = report(&dir, &tmp.path().join("r"));
        refused(&o, &dir.join(file), "a device, not a regular file");
        let index = tmp.path().join("README.md");
        let o = bilayer(&[
            "reference",
            "index",
            "--root",
            s(tmp.path()),
            "--out",
            s(&index),
        ]);
        assert!(o.status.success(), "{}", stderr(&o));
        let text = std::fs::read_to_string(&index).unwrap();
        assert!(
            text.contains(file) && text.contains("a device"),
            "{file}: {text}"
        );
    }
}

/// Copies the stored ph reference, changes its `file` with `edit`, and asserts that
/// `bilayer report` and the tests' comparison (`reference::load`) refuse it naming the file
/// and saying `what`.
fn refused_by_report_and_comparison(file: &str, edit: impl FnOnce(&Path), what: &str) {
    let tmp = tempfile::tempdir().unwrap();
    let dir = stored_copy(tmp.path());
    assert!(bilayer::reference::load(&dir).is_ok(), "the copy loads");
    let path = dir.join(file);
    edit(&path);
    let o = report(&dir, &tmp.path().join("r"));
    refused(&o, &path, what);
    let err = bilayer::reference::load(&dir).unwrap_err().to_string();
    assert!(err.contains(s(&path)) && err.contains(what), "{err}");
}

/// Rewrites the JSON file `path` as `edit` changes it.
fn edit_json(path: &Path, edit: impl FnOnce(&mut serde_json::Value)) {
    let mut json: serde_json::Value =
        serde_json::from_slice(&std::fs::read(path).unwrap()).unwrap();
    edit(&mut json);
    std::fs::write(path, serde_json::to_string_pretty(&json).unwrap()).unwrap();
}

#[test]
fn a_summary_json_beyond_the_size_its_groups_and_runs_imply_is_refused() {
    let pad = |path: &Path| {
        let mut text = std::fs::read(path).unwrap();
        // Valid JSON still (trailing whitespace), but far larger than 4 groups of 48 runs.
        text.resize(text.len() + (8 << 20), b' ');
        std::fs::write(path, text).unwrap();
    };
    refused_by_report_and_comparison(
        "summary.json",
        pad,
        "bytes a reference's summary.json can be",
    );
}

#[test]
fn an_edited_summary_json_is_refused_by_report_and_by_the_tests_comparison() {
    // Group 1: camera tracer, full cell.
    let edit = |path: &Path| {
        edit_json(path, |json| {
            json["groups"][1]["flatness"] = 99.0.into();
            json["groups"][1]["mean_v2"] = (-1.0).into();
        })
    };
    refused_by_report_and_comparison(
        "summary.json",
        edit,
        "groups[1].mean_v2 is -1.0, but recorder.json",
    );
}

#[test]
fn a_recorder_json_whose_counts_overflow_is_refused_naming_it() {
    // Run 0's tracer samples: the runs' counts of group 1 then pass u64::MAX.
    let edit = |path: &Path| {
        edit_json(path, |json| {
            json["runs"][0][1]["moments"]["count"] = u64::MAX.into();
        })
    };
    refused_by_report_and_comparison(
        "recorder.json",
        edit,
        "group 1: its runs' sample counts overflow u64",
    );
}

proptest! {
    #[test]
    fn checked_merges_add_counts_exactly_or_refuse_an_overflow(
        a in prop_oneof![any::<u64>(), u64::MAX - 1000..=u64::MAX, 0..1000u64],
        b in prop_oneof![any::<u64>(), u64::MAX - 1000..=u64::MAX, 0..1000u64],
    ) {
        let mut mine = Moments { count: a, ..Moments::default() };
        let theirs = Moments { count: b, ..Moments::default() };
        match a.checked_add(b) {
            Some(sum) => {
                prop_assert!(mine.merge(&theirs).is_ok());
                prop_assert_eq!(mine.count, sum);
            }
            None => {
                let err = mine.merge(&theirs).unwrap_err();
                prop_assert!(err.to_string().contains("samples count overflows"));
                prop_assert_eq!(mine.count, a, "a refused merge changes nothing");
            }
        }
    }
}
