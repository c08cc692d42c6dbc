//! Scene files, report.md and the smaller command-line holes: lists and files in a scene are
//! bounded, report.md shows data as text in a renderer that allows HTML, `--set` and `--seed`
//! are refused outside what a scene can hold, sweep.csv cannot carry a formula, `validate`
//! checks its scene before the ladder runs, and the `--time` message states its own check.

use super::tiny;
use crate::report::fixtures::{scene, summary, write_result, CUTS};
use crate::support::{require_program, run_tiny};
use bilayer::scene::Scene;
use bilayer::valid::ValidScene;
use std::path::{Path, PathBuf};
use std::process::{Command, Output};
use std::time::{Duration, Instant};

fn bilayer(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_bilayer"))
        .args(args)
        .output()
        .expect("bilayer binary")
}

fn stderr(out: &Output) -> String {
    String::from_utf8_lossy(&out.stderr).into_owned()
}

/// `scene` written as a TOML file in `dir`.
fn scene_file(dir: &Path, scene: &Scene) -> PathBuf {
    let path = dir.join("scene.toml");
    std::fs::write(&path, scene.to_toml_string()).unwrap();
    path
}

/// The message of a scene text that must be refused.
fn refused(text: &str) -> String {
    match ValidScene::from_toml_str(text, "test.toml") {
        Ok(_) => panic!("scene accepted"),
        Err(e) => e.to_string(),
    }
}

/// `tiny("s46")` with `radial_cuts` replaced by `cuts`, as TOML.
fn with_cuts(cuts: &[f64]) -> String {
    let mut s = tiny("s46");
    s.sampling.radial_cuts = cuts.to_vec();
    s.to_toml_string()
}

#[test]
fn twenty_thousand_radial_cuts_are_refused_quickly_and_so_are_repeated_or_unsorted_ones() {
    let many: Vec<f64> = (1..=20_000).map(|i| i as f64 / 20_000.0).collect();
    let text = with_cuts(&many);
    let started = Instant::now();
    let message = refused(&text);
    assert!(
        message.contains("`sampling.radial_cuts`") && message.contains("at most 64"),
        "{message}"
    );
    assert!(started.elapsed() < Duration::from_secs(5), "{message}");
    let message = refused(&with_cuts(&[0.5, 0.5, 0.2]));
    assert!(
        message.contains("`sampling.radial_cuts[1]`") && message.contains("increasing order"),
        "{message}"
    );
    let message = refused(&with_cuts(&[0.5, 0.2]));
    assert!(message.contains("`sampling.radial_cuts[1]`"), "{message}");
    ValidScene::from_toml_str(&with_cuts(&CUTS), "test.toml").unwrap();
}

#[test]
fn a_scene_file_beyond_its_bound_or_a_fifo_is_refused_naming_the_file_without_blocking() {
    let dir = tempfile::tempdir().unwrap();
    let big = dir.path().join("big.toml");
    let padding = format!("# {}\n", "x".repeat(2 << 20));
    std::fs::write(&big, padding + &tiny("s46").to_toml_string()).unwrap();
    let out = bilayer(&["scene", "check", big.to_str().unwrap()]);
    assert!(!out.status.success());
    assert!(
        stderr(&out).contains(&format!("{}: ", big.display()))
            && stderr(&out).contains("more than the 1048576 bytes a scene file"),
        "{}",
        stderr(&out)
    );
    let fifo = dir.path().join("fifo.toml");
    let c = std::ffi::CString::new(fifo.to_str().unwrap()).unwrap();
    assert_eq!(unsafe { libc::mkfifo(c.as_ptr(), 0o600) }, 0);
    let mut child = Command::new(env!("CARGO_BIN_EXE_bilayer"))
        .args(["scene", "check", fifo.to_str().unwrap()])
        .stderr(std::process::Stdio::piped())
        .spawn()
        .unwrap();
    let started = Instant::now();
    while child.try_wait().unwrap().is_none() {
        if started.elapsed() > Duration::from_secs(20) {
            child.kill().unwrap();
            panic!("bilayer scene check blocked on a FIFO");
        }
        std::thread::sleep(Duration::from_millis(50));
    }
    let out = child.wait_with_output().unwrap();
    assert!(!out.status.success());
    assert!(stderr(&out).contains("is a FIFO"), "{}", stderr(&out));
}

/// A payload that, if a browser ever runs it, sets the page's title to `pwned <where>`.
fn payload(at: &str) -> String {
    format!("<img src=x onerror=\"document.title='pwned {at}'\">")
}

/// A result directory whose name, description, run.json strings and scene.toml each carry a
/// payload (the scene.toml one after a line of backticks that would close a short fence).
fn hostile_result(root: &Path) -> PathBuf {
    let dir = root.join(payload("directory"));
    let mut s = scene();
    s.description = format!(
        "{} [link](javascript:alert(1)) <script>document.title='pwned script'</script>",
        payload("description")
    );
    write_result(&dir, &s, "native", &summary(&CUTS, 0.0, true));
    let run_path = dir.join("run.json");
    let mut run: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&run_path).unwrap()).unwrap();
    run["bilayer_version"] = payload("version").into();
    run["runs"][0]["detail"] = payload("detail").into();
    std::fs::write(&run_path, run.to_string()).unwrap();
    let toml_path = dir.join("scene.toml");
    let mut toml = std::fs::read_to_string(&toml_path).unwrap();
    toml.push_str(&format!("# ```\n# </details>{}\n", payload("scene.toml")));
    std::fs::write(&toml_path, toml).unwrap();
    dir
}

#[test]
#[ignore = "needs cmark and chromium"]
fn report_md_rendered_by_cmark_unsafe_runs_no_script_in_headless_chromium() {
    let (Some(cmark), Some(chromium)) = (
        require_program("cmark", "apt-get install cmark"),
        require_program("chromium", "apt-get install chromium"),
    ) else {
        return;
    };
    let tmp = tempfile::tempdir().unwrap();
    let dir = hostile_result(tmp.path());
    let result = bilayer::report::ResultDir::load(&dir).unwrap();
    let report = bilayer::report::build(&[result], tmp.path());
    let md = bilayer::report::markdown::render(&report.blocks);
    let rendered = Command::new(cmark).arg("--unsafe").output_with(&md);
    let page = tmp.path().join("report.html");
    std::fs::write(&page, rendered).unwrap();
    let dom = Command::new(chromium)
        .args(["--headless", "--disable-gpu", "--no-sandbox", "--dump-dom"])
        .arg(format!("file://{}", page.display()))
        .output()
        .unwrap();
    assert!(dom.status.success(), "chromium: {}", stderr(&dom));
    let dom = String::from_utf8_lossy(&dom.stdout);
    assert!(!dom.contains("<title>"), "a script ran:\n{dom}");
    assert!(!dom.contains("<script"), "a script element:\n{dom}");
    assert!(!dom.contains("href=\"javascript"), "a script link:\n{dom}");
    // Every payload is there, shown as text.
    for at in [
        "directory",
        "description",
        "version",
        "detail",
        "scene.toml",
    ] {
        let shown = format!("&lt;img src=x onerror=\"document.title='pwned {at}'\"&gt;");
        assert!(dom.contains(&shown), "{at} is not shown as text:\n{dom}");
    }
}

/// `cmark`'s output for `input` on its stdin.
trait OutputWith {
    fn output_with(&mut self, input: &str) -> Vec<u8>;
}

impl OutputWith for Command {
    fn output_with(&mut self, input: &str) -> Vec<u8> {
        use std::io::Write;
        let mut child = self
            .stdin(std::process::Stdio::piped())
            .stdout(std::process::Stdio::piped())
            .spawn()
            .unwrap();
        child
            .stdin
            .take()
            .unwrap()
            .write_all(input.as_bytes())
            .unwrap();
        let out = child.wait_with_output().unwrap();
        assert!(out.status.success());
        out.stdout
    }
}

/// The message of `bilayer run` of a tiny scene with `extra` flags, which must be refused
/// before anything is written.
fn refused_run(extra: &[&str]) -> String {
    let dir = tempfile::tempdir().unwrap();
    let out = run_tiny(dir.path(), "out", extra);
    assert!(!out.status.success(), "bilayer run {extra:?} was accepted");
    assert!(!dir.path().join("out").exists());
    stderr(&out)
}

#[test]
fn a_set_value_with_a_line_break_is_refused_naming_the_option() {
    let message = refused_run(&["--set", "time.sample=0.5\nname = \"evil\""]);
    assert!(
        message.contains(r#"--set time.sample=0.5\nname = "evil": character 16 is '\n'"#),
        "{message}"
    );
}

#[test]
fn a_seed_beyond_what_a_scene_holds_is_refused_naming_the_option() {
    let beyond = (i64::MAX as u64 + 1).to_string();
    let message = refused_run(&["--seed", &beyond]);
    assert!(
        message.contains("--seed") && message.contains("0..=9223372036854775807"),
        "{message}"
    );
    let mut s = tiny("fz");
    s.seed = u64::MAX;
    assert!(
        s.validate().unwrap_err().to_string().contains("`seed`"),
        "a scene's seed has the same range"
    );
}

#[test]
fn sweep_and_csv_cells_that_would_be_formulas_are_written_as_text_and_numbers_stay_numbers() {
    use bilayer::sweep::table::{csv_text, Observables, Row};
    use bilayer::sweep::Axis;
    let observables = Observables {
        flatness: 3.0,
        flatness_err: Some(0.1),
        mean_v2: -1.5e-6,
        mean_v2_err: None,
        samples: 10,
        error_from: "none",
    };
    let row = Row {
        point: 0,
        dir: "@SUM(A1)".to_string(),
        values: vec![
            "=HYPERLINK(\"http://x\")".into(),
            "-1.5e-6".into(),
            "+x".into(),
        ],
        lower_coverage: 0.5,
        runs: 1,
        sample_s: 1.0,
        tracer: observables.clone(),
        lower: observables,
        wall_s: 1.0,
    };
    let axes: Vec<Axis> = ["description=a", "drive.phase=0", "name=a"]
        .map(|a| a.parse().unwrap())
        .to_vec();
    let text = csv_text(&axes, &[row]).unwrap();
    let cells: Vec<String> = csv::ReaderBuilder::new()
        .from_reader(text.as_bytes())
        .records()
        .next()
        .unwrap()
        .unwrap()
        .iter()
        .map(String::from)
        .collect();
    assert_eq!(
        cells[..5],
        [
            "0",
            "'@SUM(A1)",
            "'=HYPERLINK(\"http://x\")",
            "-1.5e-6",
            "'+x"
        ],
        "{text}"
    );
    #[derive(serde::Serialize)]
    struct Named {
        a: String,
        value: f64,
    }
    let shared = bilayer::output::csv_text(&[Named {
        a: "=cmd|' /C calc'!A0".into(),
        value: -1.5e-6,
    }])
    .unwrap();
    assert_eq!(shared, "a,value\n'=cmd|' /C calc'!A0,-1.5e-6\n");
}

#[test]
fn validate_refuses_a_duration_beyond_the_step_bound_before_any_impact_runs() {
    let started = Instant::now();
    let out = bilayer(&["validate", "fz", "--codes", "native", "--duration", "1e300"]);
    assert!(!out.status.success());
    assert!(
        stderr(&out).contains("--duration 1e300") && stderr(&out).contains("steps"),
        "{}",
        stderr(&out)
    );
    assert!(
        out.stdout.is_empty(),
        "the ladder ran first:\n{}",
        String::from_utf8_lossy(&out.stdout)
    );
    assert!(started.elapsed() < Duration::from_secs(10));
}

#[test]
fn the_time_refusal_of_a_slurm_run_states_the_characters_it_accepts() {
    let dir = tempfile::tempdir().unwrap();
    let file = scene_file(dir.path(), &tiny("fz"));
    let plan = dir.path().join("plan");
    let planned = bilayer(&[
        "jobs",
        "plan",
        file.to_str().unwrap(),
        "--out",
        plan.to_str().unwrap(),
        "--chunks",
        "1",
    ]);
    assert!(planned.status.success(), "{}", stderr(&planned));
    let out = bilayer(&[
        "jobs",
        "run",
        plan.to_str().unwrap(),
        "--executor",
        "slurm",
        "--time",
        "1h",
    ]);
    assert!(!out.status.success());
    assert!(
        stderr(&out).contains("--time `1h` is refused for Slurm")
            && stderr(&out).contains("only digits and `:-` are accepted")
            && !stderr(&out).contains("letters"),
        "{}",
        stderr(&out)
    );
}
