//! `reference regenerate` as a job plan (`<scene>/.<code>.plan/`): bit-identical to the
//! in-process ensemble, resumed after SIGKILL with the finished runs kept, and a plan of
//! another regeneration refused (or replaced with --force).

use crate::outputs::names;
use bilayer::codes::Code;
use bilayer::output::WhenLocked;
use bilayer::reference::{self, load, plan_dir, reference_dir, scene_for, Regeneration};
use std::path::{Path, PathBuf};
use std::process::{Command, Output, Stdio};
use std::time::{Duration, Instant};

const FILES: [&str; 3] = ["stats.csv", "summary.json", "pdf.csv"];

/// `bilayer reference regenerate` of s46 native under `root`, its output piped.
pub(super) fn command(root: &Path, runs: u64, duration: f64, extra: &[&str]) -> Command {
    let mut c = Command::new(env!("CARGO_BIN_EXE_bilayer"));
    c.args([
        "reference",
        "regenerate",
        "--scene",
        "s46",
        "--code",
        "native",
    ])
    .args([
        "--runs",
        &runs.to_string(),
        "--duration",
        &duration.to_string(),
    ])
    .arg("--root")
    .arg(root)
    .args(extra)
    .stdout(Stdio::piped())
    .stderr(Stdio::piped());
    c
}

/// Runs a regeneration to its end; returns its output and wall time (s).
fn regenerate(root: &Path, runs: u64, duration: f64, extra: &[&str]) -> (Output, f64) {
    let started = Instant::now();
    let out = command(root, runs, duration, extra).output().unwrap();
    (out, started.elapsed().as_secs_f64())
}

fn stderr(out: &Output) -> String {
    String::from_utf8_lossy(&out.stderr).into_owned()
}

fn native_dir(root: &Path) -> PathBuf {
    reference_dir(root, "s46", Code::Native).unwrap()
}

/// The statistics files of the references under `a` and `b` are byte for byte the same.
fn assert_same_statistics(a: &Path, b: &Path) {
    for file in FILES {
        let (x, y) = (
            std::fs::read(native_dir(a).join(file)).unwrap(),
            std::fs::read(native_dir(b).join(file)).unwrap(),
        );
        assert!(
            x == y,
            "{file} differs between {} and {}",
            a.display(),
            b.display()
        );
    }
}

#[test]
fn a_planned_regeneration_is_bit_identical_to_the_in_process_ensemble() {
    let (planned, in_process) = (tempfile::tempdir().unwrap(), tempfile::tempdir().unwrap());
    let (out, _) = regenerate(planned.path(), 2, 0.3, &[]);
    assert!(out.status.success(), "{}", stderr(&out));
    let scene = scene_for("s46", 0.3).unwrap();
    let generated =
        reference::generate(&scene.validated().unwrap(), Code::Native, 2, &|_| {}).unwrap();
    reference::store(in_process.path(), &generated, false).unwrap();
    assert_same_statistics(planned.path(), in_process.path());
    let stored = load(&native_dir(planned.path())).unwrap();
    let p = &stored.provenance;
    assert_eq!((p.runs, p.plan_chunks), (2, Some(2)));
    assert_eq!(p.plan_id.as_ref().map(String::len), Some(16));
    assert_eq!(p.scene_sha256, scene.hash_hex());
    assert_eq!(generated.provenance.plan_id, None);
    // The plan is gone once the reference is stored; nothing else is left beside it.
    assert_eq!(names(&planned.path().join("s46")), ["native"]);
}

/// The finished chunks of the plan in `dir` (names of `chunks/<id>`).
fn done_chunks(dir: &Path) -> Vec<String> {
    match std::fs::read_dir(dir.join("chunks")) {
        Ok(entries) => entries
            .flatten()
            .map(|e| e.file_name().to_string_lossy().into_owned())
            .filter(|n| !n.starts_with('.'))
            .collect(),
        Err(_) => Vec::new(),
    }
}

#[test]
fn an_interrupted_regeneration_resumes_with_its_finished_runs() {
    let (root, whole) = (tempfile::tempdir().unwrap(), tempfile::tempdir().unwrap());
    let plan = plan_dir(&native_dir(root.path()));
    let started = Instant::now();
    let mut child = command(root.path(), 3, 0.5, &[]).spawn().unwrap();
    let done = loop {
        let done = done_chunks(&plan);
        if !done.is_empty() {
            child.kill().unwrap(); // SIGKILL
            break done;
        }
        if let Some(status) = child.try_wait().unwrap() {
            panic!("the regeneration ended ({status}) before it could be interrupted");
        }
        assert!(
            started.elapsed() < Duration::from_secs(300),
            "no chunk finished"
        );
        std::thread::sleep(Duration::from_millis(10));
    };
    child.wait().unwrap();
    let interrupted_wall = started.elapsed().as_secs_f64();
    assert!(!native_dir(root.path()).exists(), "killed before the store");
    // What the finished chunk recorded: its run and its run's wall time, bit for bit.
    let done_now = done_chunks(&plan);
    assert!(done_now.len() < 3, "every chunk finished before the kill");
    let result: serde_json::Value = serde_json::from_slice(
        &std::fs::read(plan.join("chunks").join(&done[0]).join("result.json")).unwrap(),
    )
    .unwrap();
    let run = result["chunk"]["run"].as_u64().unwrap() as usize;
    let wall = result["record"]["wall_seconds"].as_f64().unwrap();

    let (out, resumed_wall) = regenerate(root.path(), 3, 0.5, &[]);
    let err = stderr(&out);
    assert!(out.status.success(), "{err}");
    assert!(
        err.contains(&format!(
            "{} of 3 run(s) already done, skipped",
            done_now.len()
        )),
        "{err}"
    );
    let p = load(&native_dir(root.path())).unwrap().provenance;
    assert_eq!(
        p.run_wall_seconds[run].to_bits(),
        wall.to_bits(),
        "run {run} was run again instead of reused: {:?}",
        p.run_wall_seconds
    );
    assert_eq!(
        names(&root.path().join("s46")),
        ["native"],
        "plan, lock or temporaries left"
    );

    let (out, whole_wall) = regenerate(whole.path(), 3, 0.5, &[]);
    assert!(out.status.success(), "{}", stderr(&out));
    assert_same_statistics(root.path(), whole.path());
    eprintln!(
        "3 x 0.5 s s46 native: killed after {interrupted_wall:.1} s ({} chunk(s) done), \
         resumed in {resumed_wall:.1} s; uninterrupted {whole_wall:.1} s",
        done_now.len()
    );
}

#[test]
fn a_plan_of_another_regeneration_is_refused_and_replaced_with_force() {
    let root = tempfile::tempdir().unwrap();
    let dir = native_dir(root.path());
    let plan = plan_dir(&dir);
    // A plan of another scene where the s46 native plan goes.
    let s52 = scene_for("s52", 0.2).unwrap();
    bilayer::jobs::Plan::create(&plan, &s52, &[Code::Native], 1).unwrap();
    let manifest = std::fs::read(plan.join("plan.json")).unwrap();
    let (out, _) = regenerate(root.path(), 1, 0.2, &[]);
    let err = stderr(&out);
    assert!(!out.status.success(), "{err}");
    assert!(
        err.contains(&plan.display().to_string())
            && err.contains("scene s52")
            && err.contains("--force"),
        "{err}"
    );
    assert_eq!(std::fs::read(plan.join("plan.json")).unwrap(), manifest);
    assert_eq!(names(&root.path().join("s46")), [".native.plan"]);

    let (out, _) = regenerate(root.path(), 1, 0.2, &["--force"]);
    let err = stderr(&out);
    assert!(out.status.success(), "{err}");
    assert!(
        err.contains("replaced a plan of another regeneration"),
        "{err}"
    );
    assert_eq!(load(&dir).unwrap().provenance.scene, "s46");
    assert_eq!(names(&root.path().join("s46")), ["native"]);

    // A plan of this scene with another number of runs (left by an interrupted regeneration).
    let s46 = scene_for("s46", 0.2).unwrap();
    let regeneration = Regeneration::begin(
        root.path(),
        "s46",
        &s46.hash_hex(),
        Code::Native,
        false,
        WhenLocked::Refuse,
    )
    .unwrap();
    reference::prepare_plan(&regeneration, &s46, Code::Native, 0..2, false).unwrap();
    drop(regeneration);
    let (out, _) = regenerate(root.path(), 1, 0.2, &[]);
    let err = stderr(&out);
    assert!(
        !out.status.success() && err.contains("2 runs, not 1"),
        "{err}"
    );
    assert!(plan.join("plan.json").is_file());
}

#[test]
#[ignore = "needs slurm"]
fn a_regeneration_through_slurm_stores_what_the_local_executor_stores() {
    if !crate::jobs::require_slurm() {
        return;
    }
    let (slurm, local) = (tempfile::tempdir().unwrap(), tempfile::tempdir().unwrap());
    let (out, _) = regenerate(
        slurm.path(),
        2,
        0.3,
        &["--executor", "slurm", "--jobs", "2", "--time", "0:10:00"],
    );
    let err = stderr(&out);
    assert!(
        out.status.success() && err.contains("submitted Slurm job"),
        "{err}"
    );
    let (out, _) = regenerate(local.path(), 2, 0.3, &["--jobs", "2"]);
    assert!(out.status.success(), "{}", stderr(&out));
    assert_same_statistics(slurm.path(), local.path());
    assert_eq!(names(&slurm.path().join("s46")), ["native"]);
}

/// Rewrites one field of the plan's `reference.json` (what a plan of another commit or
/// another deck records).
fn record_in_plan(plan: &Path, field: &str, value: &str) {
    let path = plan.join("reference.json");
    let mut origin: serde_json::Value =
        serde_json::from_slice(&std::fs::read(&path).unwrap()).unwrap();
    origin[field] = serde_json::Value::String(value.to_string());
    std::fs::write(&path, serde_json::to_vec(&origin).unwrap()).unwrap();
}

#[test]
fn an_external_codes_plan_resumes_across_commits_but_not_across_decks_and_a_native_one_does_not() {
    let root = tempfile::tempdir().unwrap();
    let s46 = scene_for("s46", 0.2).unwrap();
    let prepare = |code: Code| {
        let regeneration = Regeneration::begin(
            root.path(),
            "s46",
            &s46.hash_hex(),
            code,
            false,
            WhenLocked::Refuse,
        )
        .unwrap();
        reference::prepare_plan(&regeneration, &s46, code, 0..2, false)
            .map(|(_, start)| start)
            .map_err(|e| e.to_string())
    };
    for code in [Code::Liggghts, Code::Native] {
        assert_eq!(prepare(code), Ok(reference::PlanStart::Created));
        let plan = plan_dir(&reference_dir(root.path(), "s46", code).unwrap());
        record_in_plan(&plan, "git_commit", "0123456789abcdef");
        let again = prepare(code);
        match code {
            Code::Native => {
                let err = again.unwrap_err();
                assert!(err.contains("made at git commit 0123456789abcdef"), "{err}");
            }
            _ => assert_eq!(again, Ok(reference::PlanStart::Resumed { done: 0 })),
        }
    }
    let plan = plan_dir(&reference_dir(root.path(), "s46", Code::Liggghts).unwrap());
    record_in_plan(&plan, "inputs_sha256", "00");
    let err = prepare(Code::Liggghts).unwrap_err();
    assert!(err.contains("generated inputs sha256 00"), "{err}");
}

/// A regenerated reference stores its merged accumulators; `reference rederive` rewrites its
/// derived files from them byte for byte, refuses one without them, and a damaged
/// stats.csv comes back as it was.
#[test]
fn a_reference_is_rederived_from_its_accumulators_byte_for_byte() {
    let root = tempfile::tempdir().unwrap();
    let (out, _) = regenerate(root.path(), 2, 0.2, &["--jobs", "2"]);
    assert!(out.status.success(), "{}", stderr(&out));
    let dir = native_dir(root.path());
    assert!(dir.join(reference::RECORDER_FILE).is_file());
    let before: Vec<Vec<u8>> = FILES
        .iter()
        .map(|f| std::fs::read(dir.join(f)).unwrap())
        .collect();
    std::fs::write(dir.join("stats.csv"), "damaged").unwrap();
    std::fs::remove_file(dir.join("pdf.csv")).unwrap();
    let rederive = |args: &[&str]| {
        Command::new(env!("CARGO_BIN_EXE_bilayer"))
            .args(["reference", "rederive", "--root"])
            .arg(root.path())
            .args(args)
            .output()
            .unwrap()
    };
    let out = rederive(&[]);
    assert!(out.status.success(), "{}", stderr(&out));
    for (file, bytes) in FILES.iter().zip(&before) {
        assert_eq!(&std::fs::read(dir.join(file)).unwrap(), bytes, "{file}");
    }
    assert_eq!(load(&dir).unwrap().provenance.runs, 2);
    std::fs::remove_file(dir.join(reference::RECORDER_FILE)).unwrap();
    let out = rederive(&[dir.to_str().unwrap()]);
    let err = stderr(&out);
    assert!(
        !out.status.success() && err.contains("recorder.json") && err.contains("regenerate"),
        "{err}"
    );
}

/// `bilayer reference regenerate --scene <scene file> --code <code>` under `root`.
fn regenerate_scene(root: &Path, scene: &Path, code: Code, runs: u64, extra: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_bilayer"))
        .args(["reference", "regenerate", "--scene"])
        .arg(scene)
        .args(["--code", code.name(), "--runs", &runs.to_string()])
        .args(["--duration", "0.3", "--quiet"])
        .arg("--root")
        .arg(root)
        .args(extra)
        .output()
        .unwrap()
}

#[test]
#[ignore = "needs liggghts"]
fn an_extended_liggghts_reference_is_bit_identical_to_a_whole_regeneration() {
    if crate::support::require(&bilayer::codes::liggghts::LIGGGHTS).is_none() {
        return;
    }
    let work = tempfile::tempdir().unwrap();
    let scene_path = work.path().join("short.toml");
    let scene = crate::support::shortened("s46", 0.2, 0.3);
    std::fs::write(&scene_path, scene.to_toml_string()).unwrap();
    let (extended, whole) = (work.path().join("extended"), work.path().join("whole"));
    let code = Code::Liggghts;

    let out = regenerate_scene(&extended, &scene_path, code, 2, &[]);
    assert!(out.status.success(), "{}", stderr(&out));
    let dir = reference_dir(&extended, "s46", code).unwrap();
    let before = load(&dir).unwrap().provenance;
    let out = regenerate_scene(&extended, &scene_path, code, 3, &["--extend"]);
    assert!(out.status.success(), "{}", stderr(&out));
    let out = regenerate_scene(&whole, &scene_path, code, 3, &[]);
    assert!(out.status.success(), "{}", stderr(&out));

    let whole_dir = reference_dir(&whole, "s46", code).unwrap();
    for file in ["stats.csv", "summary.json", "pdf.csv", "recorder.json"] {
        let (a, b) = (
            std::fs::read(dir.join(file)).unwrap(),
            std::fs::read(whole_dir.join(file)).unwrap(),
        );
        assert!(
            a == b,
            "{file} of the extended reference differs from the whole one"
        );
    }
    let p = load(&dir).unwrap().provenance;
    assert_eq!(p.runs, 3);
    assert_eq!(p.plan_chunks, Some(1), "only run 2 was run");
    assert_eq!(
        &p.run_records[..2],
        &before.run_records[..],
        "runs 0 and 1 kept as stored"
    );
    let extension = p.extends.clone().expect("the extension is recorded");
    assert_eq!(extension.runs, 2);
    assert_eq!(extension.date_utc, before.date_utc);
    assert!(p.wall_seconds >= before.wall_seconds);
    assert_eq!(
        names(&extended.join("s46")),
        ["liggghts"],
        "plan, lock or temporaries left"
    );

    // Nothing to add, another duration, or no stored reference: refused, naming why.
    let out = regenerate_scene(&extended, &scene_path, code, 3, &["--extend"]);
    assert!(!out.status.success());
    assert!(
        stderr(&out).contains("cannot be extended") && stderr(&out).contains("adds none"),
        "{}",
        stderr(&out)
    );
    let out = Command::new(env!("CARGO_BIN_EXE_bilayer"))
        .args(["reference", "regenerate", "--scene"])
        .arg(&scene_path)
        .args([
            "--code",
            "liggghts",
            "--runs",
            "4",
            "--duration",
            "0.4",
            "--extend",
            "--force",
        ])
        .arg("--root")
        .arg(&extended)
        .output()
        .unwrap();
    assert!(!out.status.success());
    assert!(
        stderr(&out).contains("an extension keeps the stored scene and durations"),
        "{}",
        stderr(&out)
    );
    let out = regenerate_scene(
        &work.path().join("empty"),
        &scene_path,
        code,
        2,
        &["--extend"],
    );
    assert!(!out.status.success());
    assert!(
        stderr(&out).contains("there is no stored reference"),
        "{}",
        stderr(&out)
    );
    assert_eq!(
        load(&dir).unwrap().provenance,
        p,
        "a refused extension left the reference as it was"
    );
}

#[test]
fn a_native_reference_made_at_another_commit_is_not_extended() {
    // Native runs are the engine of the commit that made them: a stored reference recorded
    // at another commit (here: its provenance says so) is refused, whatever this build is.
    let root = tempfile::tempdir().unwrap();
    let (out, _) = regenerate(root.path(), 1, 0.2, &[]);
    assert!(out.status.success(), "{}", stderr(&out));
    let path = native_dir(root.path()).join("provenance.json");
    let mut p: serde_json::Value = serde_json::from_slice(&std::fs::read(&path).unwrap()).unwrap();
    p["git_commit"] = serde_json::Value::from("0123456789abcdef0123456789abcdef01234567");
    p["git_dirty"] = serde_json::Value::from(false);
    std::fs::write(&path, serde_json::to_vec_pretty(&p).unwrap()).unwrap();
    let (out, _) = regenerate(root.path(), 2, 0.2, &["--extend"]);
    assert!(!out.status.success());
    let err = stderr(&out);
    assert!(
        err.contains("cannot be extended")
            && err.contains("native runs are the engine of one clean git commit")
            && err.contains("0123456789abcdef"),
        "{err}"
    );
}
