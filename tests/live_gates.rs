//! A test that needs LIGGGHTS, YADE, Slurm, mpirun, cmark or Chromium is `#[ignore]`d with
//! the reason (`#[ignore = "needs liggghts"]`), so a plain `cargo test` lists it as ignored
//! instead of passing it without running it; `ci/test.sh`, which installs them all, runs the
//! suite with `--include-ignored`. This test reads `tests/` and fails on a test that asks for
//! an external program without that gate, and on a CI script that would not run the gated ones.

use std::path::Path;

/// The helpers a live test calls to get its external program (tests/support.rs, tests/jobs.rs
/// and tests/report/stored.rs).
const PROGRAM_HELPERS: [&str; 4] = [
    "require(",
    "require_program(",
    "require_slurm()",
    "chromium()",
];

/// One `#[test]` function: its name, the attribute lines above it and its body's lines.
struct TestFn<'a> {
    name: &'a str,
    attributes: Vec<&'a str>,
    body: Vec<&'a str>,
}

/// The `#[test]` functions of a source file, each body running to the next function.
fn test_fns(text: &str) -> Vec<TestFn<'_>> {
    let lines: Vec<&str> = text.lines().collect();
    let mut fns: Vec<TestFn> = Vec::new();
    let mut in_test = false;
    for (i, line) in lines.iter().enumerate() {
        let trimmed = line.trim_start();
        let is_fn = trimmed.starts_with("fn ") || trimmed.starts_with("pub(crate) fn ");
        if is_fn {
            let attributes: Vec<&str> = lines[..i]
                .iter()
                .rev()
                .take_while(|l| l.trim_start().starts_with("#["))
                .map(|l| l.trim())
                .collect();
            in_test = attributes.contains(&"#[test]");
            if in_test {
                let name = trimmed.split("fn ").nth(1).unwrap_or("");
                let name = &name[..name.find('(').unwrap_or(name.len())];
                fns.push(TestFn {
                    name,
                    attributes,
                    body: Vec::new(),
                });
            }
        } else if in_test {
            fns.last_mut().unwrap().body.push(line);
        }
    }
    fns
}

/// Whether a line of a test's body asks for an external program.
fn asks_for_a_program(line: &str) -> bool {
    !line.trim_start().starts_with("//") && PROGRAM_HELPERS.iter().any(|h| line.contains(h))
}

/// The live tests of one source file without an `#[ignore = "needs ..."]`, as `file: name`.
fn ungated_live_tests(file: &Path, text: &str) -> Vec<String> {
    test_fns(text)
        .into_iter()
        .filter(|f| f.body.iter().any(|l| asks_for_a_program(l)))
        .filter(|f| {
            !f.attributes
                .iter()
                .any(|a| a.starts_with("#[ignore = \"needs "))
        })
        .map(|f| format!("{}: {}", file.display(), f.name))
        .collect()
}

#[test]
fn every_test_that_needs_an_external_program_is_ignored_with_the_reason() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let mut files = Vec::new();
    crate::support::rust_files(&root.join("tests"), &mut files);
    files.sort();
    let (mut live, mut ungated) = (0, Vec::new());
    // This file names the helpers in its own synthetic example.
    for file in files.iter().filter(|f| !f.ends_with("live_gates.rs")) {
        let text = std::fs::read_to_string(file).unwrap();
        let rel = file.strip_prefix(root).unwrap();
        live += test_fns(&text)
            .iter()
            .filter(|f| f.body.iter().any(|l| asks_for_a_program(l)))
            .count();
        ungated.extend(ungated_live_tests(rel, &text));
    }
    assert!(
        live >= 30,
        "only {live} live tests found: is the scan broken?"
    );
    assert!(
        ungated.is_empty(),
        "live tests without #[ignore = \"needs <program>\"] (a plain `cargo test` would pass \
         them without running them):\n{}",
        ungated.join("\n")
    );
}

#[test]
fn a_live_test_without_its_gate_is_found() {
    let source = "#[test]\nfn liggghts_runs() {\n    let Some(b) = require(&LIGGGHTS) else { return };\n}\n\n\
                  #[test]\n#[ignore = \"needs yade\"]\nfn yade_runs() {\n    require(&YADE);\n}\n";
    assert_eq!(
        ungated_live_tests(Path::new("x.rs"), source),
        vec!["x.rs: liggghts_runs".to_string()]
    );
}

#[test]
fn ci_runs_the_ignored_live_tests() {
    let script = Path::new(env!("CARGO_MANIFEST_DIR")).join("ci/test.sh");
    let text = std::fs::read_to_string(&script).unwrap();
    let runs_cargo_test = text
        .lines()
        .filter(|l| !l.trim_start().starts_with('#') && l.contains("cargo test"))
        .filter(|l| !l.contains("--no-run"))
        .collect::<Vec<_>>();
    assert!(
        !runs_cargo_test.is_empty()
            && runs_cargo_test
                .iter()
                .all(|l| l.contains("--include-ignored")),
        "{} must run every `cargo test` with --include-ignored: {runs_cargo_test:?}",
        script.display()
    );
}
