//! Helpers shared by the integration tests.

use bilayer::codes::process::ExternalCode;
use std::path::PathBuf;

/// The binary of an external code for a live test, which is `#[ignore = "needs <code>"]`
/// (tests/live_gates.rs checks) and runs with `--include-ignored`. On a developer machine
/// without the binary it is then skipped with a printed reason (returns None); when `CI` is set
/// a missing binary fails.
pub fn require(code: &ExternalCode) -> Option<PathBuf> {
    match code.locate() {
        Ok(path) => Some(path),
        Err(e) if std::env::var_os("CI").is_some() => {
            panic!("CI is set, so live {} tests must run: {e}", code.name)
        }
        Err(e) => {
            eprintln!("SKIPPED (no {}): {e}", code.name);
            None
        }
    }
}

/// The path of a program a test needs (`name`, installed by `install`); the test is
/// `#[ignore = "needs <name>"]`. Run with `--include-ignored` on a developer machine without
/// the program, it is skipped with a printed reason (returns None); when `CI` is set a missing
/// program fails.
pub fn require_program(name: &str, install: &str) -> Option<PathBuf> {
    let found = std::process::Command::new("which").arg(name).output();
    match found {
        Ok(out) if out.status.success() => {
            Some(PathBuf::from(String::from_utf8_lossy(&out.stdout).trim()))
        }
        _ if std::env::var_os("CI").is_some() => {
            panic!("CI is set, so this test must run: install {name} ({install})")
        }
        _ => {
            eprintln!("SKIPPED (no {name}): install it with {install}");
            None
        }
    }
}

/// The preset `name` with a settle of `settle` s, no transient and a sample of `sample` s
/// (simulated), for short live runs.
pub fn shortened(name: &str, settle: f64, sample: f64) -> bilayer::scene::Scene {
    let mut scene = bilayer::scene::presets::load(name).unwrap();
    scene.time.settle = settle;
    scene.time.transient = 0.0;
    scene.time.sample = sample;
    scene
}

/// The one variable that regenerates the golden files: the committed LIGGGHTS decks
/// (`liggghts_inputs/`) and YADE scripts (`yade_scripts/`).
pub const UPDATE_GOLDEN: &str = "BILAYER_UPDATE_GOLDEN";

/// Runs the built `bilayer` in `cwd` with `args`, capturing its output.
pub fn bilayer_in(cwd: &std::path::Path, args: &[&str]) -> std::process::Output {
    std::process::Command::new(env!("CARGO_BIN_EXE_bilayer"))
        .current_dir(cwd)
        .args(args)
        .output()
        .expect("bilayer binary")
}

/// Writes `tiny.toml` into `dir` (s46 with 0.02 s of settling, no transient) and runs
/// `bilayer run tiny.toml --duration 0.01 --threads 1 --out <out>` there with `extra` flags.
pub fn run_tiny(dir: &std::path::Path, out: &str, extra: &[&str]) -> std::process::Output {
    let mut tiny = bilayer::scene::presets::load("s46").unwrap();
    tiny.time.settle = 0.02;
    tiny.time.transient = 0.0;
    std::fs::write(dir.join("tiny.toml"), tiny.to_toml_string()).unwrap();
    let mut args = vec![
        "run",
        "tiny.toml",
        "--duration",
        "0.01",
        "--threads",
        "1",
        "--out",
        out,
    ];
    args.extend_from_slice(extra);
    bilayer_in(dir, &args)
}

/// Asserts that the steps a live run reported while it ran (`steps`, in order) came more than
/// once before the end of its `total` steps, never went back and never beyond `total`.
pub fn assert_progress_heard(steps: &[u64], total: u64) {
    let during = steps.iter().filter(|&&s| s > 0 && s < total).count();
    assert!(
        during >= 2,
        "steps heard during the run of {total}: {steps:?}"
    );
    assert!(steps.windows(2).all(|w| w[0] <= w[1]), "{steps:?}");
    assert!(
        steps.iter().all(|&s| s <= total),
        "{steps:?} beyond {total}"
    );
}

/// Appends every `.rs` file under `dir` (recursively) to `out`, in directory order.
pub fn rust_files(dir: &std::path::Path, out: &mut Vec<PathBuf>) {
    for entry in std::fs::read_dir(dir).unwrap() {
        let path = entry.unwrap().path();
        if path.is_dir() {
            rust_files(&path, out);
        } else if path.extension().is_some_and(|e| e == "rs") {
            out.push(path);
        }
    }
}

/// The scenes whose LIGGGHTS decks (`liggghts_inputs/NAME/`) and YADE scripts
/// (`yade_scripts/NAME.py`) are committed as golden files, by directory name: the presets and
/// the rigid-dimer layer of `docs/dimers/scenes/d23-rigid.toml`.
pub fn golden_scenes() -> Vec<(String, bilayer::scene::Scene)> {
    let mut scenes: Vec<(String, bilayer::scene::Scene)> = bilayer::scene::presets::NAMES
        .iter()
        .map(|&name| {
            (
                name.to_string(),
                bilayer::scene::presets::load(name).unwrap(),
            )
        })
        .collect();
    let dimers =
        PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("docs/dimers/scenes/d23-rigid.toml");
    let scene = bilayer::valid::ValidScene::from_file(&dimers).unwrap();
    scenes.push(("d23-rigid".to_string(), scene.scene().clone()));
    scenes
}
