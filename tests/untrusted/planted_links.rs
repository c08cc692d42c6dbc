//! Plans, reference trees and result directories travel as clones and archives: a symbolic
//! link planted where bilayer writes is refused, naming the path, and what it points to is
//! left byte for byte as it was; replacing a reference keeps the files and directories
//! bilayer did not write.

use crate::jobs::text;
use crate::outputs::{dead_pid, names};
use crate::support::{bilayer_in, run_tiny};
use bilayer::jobs::Plan;
use std::path::{Path, PathBuf};
use std::process::Output;

const VICTIM: &str = "precious: not bilayer's\n";

/// A victim file outside the tree under attack.
fn victim_file(dir: &Path) -> PathBuf {
    let victim = dir.join("victim.txt");
    std::fs::write(&victim, VICTIM).unwrap();
    victim
}

/// An empty victim directory outside the tree under attack.
fn victim_dir(dir: &Path) -> PathBuf {
    let victim = dir.join("victim-dir");
    std::fs::create_dir(&victim).unwrap();
    victim
}

fn plant(link: &Path, to: &Path) {
    std::os::unix::fs::symlink(to, link).unwrap();
}

fn succeeds(out: Output) -> Output {
    assert!(out.status.success(), "{}", text(&out));
    out
}

/// The command failed, naming `link` and saying that it is a symbolic link.
fn refused_naming(out: &Output, link: &Path) {
    let said = text(out);
    assert!(!out.status.success(), "not refused: {said}");
    assert!(
        said.contains(&format!("{}: ", link.display())) && said.contains("is a symbolic link"),
        "the link {} is not named: {said}",
        link.display()
    );
}

fn unchanged_file(victim: &Path) {
    assert_eq!(std::fs::read_to_string(victim).unwrap(), VICTIM);
}

fn still_empty(victim: &Path) {
    assert_eq!(names(victim), Vec::<String>::new(), "{}", victim.display());
}

/// Plants a link at `dir/link` to a victim (a file, or an empty directory if `to_dir`), runs
/// `command`, and checks that it refused naming the link, left the victim as it was and did
/// not make `dir/absent`.
fn refused_through(
    dir: &Path,
    link: &str,
    to_dir: bool,
    command: impl FnOnce() -> Output,
    absent: &str,
) {
    let victim = if to_dir {
        victim_dir(dir)
    } else {
        victim_file(dir)
    };
    plant(&dir.join(link), &victim);
    refused_naming(&command(), Path::new(link));
    match to_dir {
        true => still_empty(&victim),
        false => unchanged_file(&victim),
    }
    assert!(!dir.join(absent).exists(), "{absent} was made");
}

/// `tiny.toml` in `dir`: s46 with 0.02 s of settling, no transient and a 0.01 s sample.
fn tiny_scene(dir: &Path) -> &'static str {
    let mut tiny = bilayer::scene::presets::load("s46").unwrap();
    tiny.time.settle = 0.02;
    tiny.time.transient = 0.0;
    tiny.time.sample = 0.01;
    std::fs::write(dir.join("tiny.toml"), tiny.to_toml_string()).unwrap();
    "tiny.toml"
}

/// A plan `plan` of one native chunk of the tiny scene, in `dir`.
fn tiny_plan(dir: &Path) -> PathBuf {
    let scene = tiny_scene(dir);
    succeeds(bilayer_in(
        dir,
        &["jobs", "plan", scene, "--out", "plan", "--chunks", "1"],
    ));
    dir.join("plan")
}

/// A stored native reference of the tiny scene under `dir/refs` (with its accumulators, so it
/// can be rederived); returns its directory.
fn tiny_reference(dir: &Path, runs: &str) -> PathBuf {
    let scene = tiny_scene(dir);
    succeeds(regenerate(dir, scene, runs));
    dir.join("refs/s46/native")
}

/// `bilayer reference rederive refs/s46/native` in `dir`.
fn rederive(dir: &Path) -> Output {
    bilayer_in(dir, &["reference", "rederive", "refs/s46/native"])
}

fn regenerate(dir: &Path, scene: &str, runs: &str) -> Output {
    bilayer_in(
        dir,
        &[
            "reference",
            "regenerate",
            "--scene",
            scene,
            "--code",
            "native",
            "--runs",
            runs,
            "--duration",
            "0.01",
            "--root",
            "refs",
            "--quiet",
        ],
    )
}

#[test]
fn a_linked_merge_lock_of_jobs_merge_is_refused_and_its_victim_unchanged() {
    let dir = tempfile::tempdir().unwrap();
    tiny_plan(dir.path());
    succeeds(bilayer_in(dir.path(), &["jobs", "run", "plan"]));
    let merge = || bilayer_in(dir.path(), &["jobs", "merge", "plan"]);
    refused_through(dir.path(), "plan/.merged.lock", false, merge, "plan/merged");
}

#[test]
fn a_linked_lock_of_run_out_is_refused_and_its_victim_unchanged() {
    let dir = tempfile::tempdir().unwrap();
    let run = || run_tiny(dir.path(), "result", &[]);
    refused_through(dir.path(), ".result.lock", false, run, "result");
}

#[test]
fn a_linked_reference_lock_of_rederive_and_regenerate_is_refused_and_its_victim_unchanged() {
    let dir = tempfile::tempdir().unwrap();
    let reference = tiny_reference(dir.path(), "1");
    let before = std::fs::read(reference.join("summary.json")).unwrap();
    let victim = victim_file(dir.path());
    let lock = dir.path().join("refs/s46/.native.lock");
    plant(&lock, &victim);
    let out = rederive(dir.path());
    refused_naming(&out, Path::new("refs/s46/.native.lock"));
    unchanged_file(&victim);
    let out = regenerate(dir.path(), "tiny.toml", "2");
    refused_naming(&out, Path::new("refs/s46/.native.lock"));
    unchanged_file(&victim);
    assert_eq!(
        std::fs::read(reference.join("summary.json")).unwrap(),
        before
    );
}

#[test]
fn a_linked_chunk_log_is_refused_and_jobs_run_appends_nothing_to_its_victim() {
    let dir = tempfile::tempdir().unwrap();
    let plan = tiny_plan(dir.path());
    let chunk = Plan::open(&plan).unwrap().chunks()[0].clone();
    std::fs::create_dir_all(plan.join("logs")).unwrap();
    let log = format!("plan/logs/chunk-0-{}.log", chunk.id);
    let victim = victim_file(dir.path());
    plant(&dir.path().join(&log), &victim);
    let out = bilayer_in(dir.path(), &["jobs", "run", "plan"]);
    refused_naming(&out, Path::new(&log));
    unchanged_file(&victim);
}

#[test]
fn linked_chunks_and_state_folders_of_a_plan_are_refused_and_nothing_is_written_outside() {
    for (sub, args) in [
        ("chunks", &["jobs", "run", "plan"][..]),
        ("chunks", &["jobs", "run", "plan", "--chunk", "0"][..]),
        ("state", &["jobs", "run", "plan", "--chunk", "0"][..]),
    ] {
        let dir = tempfile::tempdir().unwrap();
        let plan = tiny_plan(dir.path());
        let victim = victim_dir(dir.path());
        std::fs::remove_dir(plan.join(sub)).unwrap();
        plant(&plan.join(sub), &victim);
        let out = bilayer_in(dir.path(), args);
        refused_naming(&out, &Path::new("plan").join(sub));
        still_empty(&victim);
    }
}

#[test]
fn a_linked_plan_of_a_regeneration_is_refused_and_nothing_is_written_outside() {
    let dir = tempfile::tempdir().unwrap();
    let scene = tiny_scene(dir.path());
    std::fs::create_dir_all(dir.path().join("refs/s46")).unwrap();
    let run = || regenerate(dir.path(), scene, "1");
    refused_through(
        dir.path(),
        "refs/s46/.native.plan",
        true,
        run,
        "refs/s46/native",
    );
}

#[test]
fn a_linked_figures_folder_or_report_file_of_report_out_is_refused_and_its_victim_unchanged() {
    let dir = tempfile::tempdir().unwrap();
    succeeds(run_tiny(dir.path(), "result", &[]));
    let report_dir = dir.path().join("report");
    std::fs::create_dir(&report_dir).unwrap();
    let victim = victim_dir(dir.path());
    plant(&report_dir.join("figures"), &victim);
    let out = bilayer_in(dir.path(), &["report", "result", "--out", "report"]);
    refused_naming(&out, Path::new("report/figures"));
    still_empty(&victim);
    assert_eq!(names(&report_dir), ["figures"], "nothing written before");
    std::fs::remove_file(report_dir.join("figures")).unwrap();
    let victim = victim_file(dir.path());
    plant(&report_dir.join("report.md"), &victim);
    let out = bilayer_in(dir.path(), &["report", "result", "--out", "report"]);
    refused_naming(&out, Path::new("report/report.md"));
    unchanged_file(&victim);
    assert!(
        bilayer::files::is_link(&report_dir.join("report.md")),
        "the link is reported, not replaced"
    );
}

#[test]
fn a_linked_file_of_emit_out_is_refused_and_its_victim_unchanged() {
    let dir = tempfile::tempdir().unwrap();
    std::fs::create_dir(dir.path().join("deck")).unwrap();
    let emit = || bilayer_in(dir.path(), &["liggghts", "emit", "s46", "--out", "deck"]);
    refused_through(
        dir.path(),
        "deck/in.bilayer",
        false,
        emit,
        "deck/atoms.data",
    );
}

/// Puts a foreign `NOTES.md` and a foreign directory `extra/` (with a file) into `dir`.
fn add_foreign(dir: &Path) {
    std::fs::write(dir.join("NOTES.md"), "made on the cluster\n").unwrap();
    std::fs::create_dir(dir.join("extra")).unwrap();
    std::fs::write(dir.join("extra/plot.py"), "print(1)\n").unwrap();
}

/// The foreign entries of [`add_foreign`] are in the reference `dir`, which holds them and a
/// complete set, and nothing is left beside it.
fn foreign_kept_beside_a_complete_set(dir: &Path) {
    foreign_kept(dir);
    assert_eq!(names(dir), REFERENCE_LISTING);
    assert_eq!(names(dir.parent().unwrap()), ["native"]);
}

fn foreign_kept(dir: &Path) {
    assert_eq!(
        std::fs::read_to_string(dir.join("NOTES.md")).unwrap(),
        "made on the cluster\n"
    );
    assert_eq!(
        std::fs::read_to_string(dir.join("extra/plot.py")).unwrap(),
        "print(1)\n"
    );
}

const REFERENCE_LISTING: [&str; 7] = [
    "NOTES.md",
    "extra",
    "pdf.csv",
    "provenance.json",
    "recorder.json",
    "stats.csv",
    "summary.json",
];

#[test]
fn rederive_keeps_a_foreign_notes_file_and_directory_and_rewrites_the_rest() {
    let dir = tempfile::tempdir().unwrap();
    let reference = tiny_reference(dir.path(), "1");
    let stats = std::fs::read(reference.join("stats.csv")).unwrap();
    std::fs::write(reference.join("stats.csv"), "damaged").unwrap();
    add_foreign(&reference);
    succeeds(rederive(dir.path()));
    foreign_kept_beside_a_complete_set(&reference);
    assert_eq!(std::fs::read(reference.join("stats.csv")).unwrap(), stats);
}

#[test]
fn regenerate_keeps_a_foreign_notes_file_and_directory_and_replaces_the_reference() {
    let dir = tempfile::tempdir().unwrap();
    let reference = tiny_reference(dir.path(), "1");
    add_foreign(&reference);
    succeeds(regenerate(dir.path(), "tiny.toml", "2"));
    foreign_kept_beside_a_complete_set(&reference);
    let stored = bilayer::reference::load(&reference).unwrap();
    assert_eq!(stored.provenance.runs, 2, "the reference was replaced");
}

/// A regeneration that died after its swap, before it carried the foreign files over, left
/// them in `.native.old-<pid>`: the next write of the reference carries them in, and removes
/// only bilayer's own files of the old set.
#[test]
fn foreign_files_left_by_a_writer_that_died_mid_swap_are_carried_in_by_the_next() {
    let dir = tempfile::tempdir().unwrap();
    let reference = tiny_reference(dir.path(), "1");
    let old = dir
        .path()
        .join(format!("refs/s46/.native.old-{}", dead_pid()));
    std::fs::create_dir(&old).unwrap();
    std::fs::write(old.join("summary.json"), "the dead writer's old set").unwrap();
    add_foreign(&old);
    succeeds(rederive(dir.path()));
    foreign_kept_beside_a_complete_set(&reference);
}
