//! The everyday flags of the commands that run codes: `--json` puts one parseable JSON
//! document on stdout and nothing else, `--quiet` leaves stderr empty on success, `--seed`
//! reaches scene.toml and run.json; `scene show` prints a scene that parses back.

use crate::support::{bilayer_in, run_tiny};
use bilayer::scene::presets;
use std::process::Output;

fn json_of(out: &Output) -> serde_json::Value {
    let stdout = String::from_utf8_lossy(&out.stdout);
    serde_json::from_str(&stdout).unwrap_or_else(|e| panic!("stdout is not JSON ({e}):\n{stdout}"))
}

#[test]
fn run_json_quiet_prints_only_json_leaves_stderr_empty_and_records_the_seed() {
    let dir = tempfile::tempdir().unwrap();
    let out = run_tiny(dir.path(), "r", &["--seed", "7", "--quiet", "--json"]);
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(out.status.success(), "{stderr}");
    assert_eq!(stderr, "", "--quiet wrote to stderr");
    let json = json_of(&out);
    assert_eq!(json["seed"], 7);
    assert_eq!(json["runs"], 1);
    assert!(json["out"].as_str().unwrap().ends_with('r'), "{json}");
    let groups = json["summary"]["groups"].as_array().unwrap();
    assert!(!groups.is_empty());
    let run_json: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(dir.path().join("r/run.json")).unwrap())
            .unwrap();
    assert_eq!(run_json["seed"], 7);
    assert_eq!(run_json["status"], "complete");
    let scene = bilayer::valid::ValidScene::from_file(&dir.path().join("r/scene.toml")).unwrap();
    assert_eq!(scene.seed, 7);
    // Another seed is another placement, so other statistics.
    let other = run_tiny(dir.path(), "r2", &["--seed", "8", "--quiet", "--json"]);
    assert!(other.status.success());
    assert_ne!(json_of(&other)["summary"], json["summary"]);
}

#[test]
fn run_quiet_without_json_prints_the_table_and_nothing_on_stderr() {
    let dir = tempfile::tempdir().unwrap();
    let out = run_tiny(dir.path(), "r", &["--quiet"]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    assert!(
        out.stderr.is_empty(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    assert!(String::from_utf8_lossy(&out.stdout).contains("tracer"));
}

/// The verdict of `validate --json` is the exit status's: with a loose tolerance the native
/// ladder agrees (exit 0, stderr empty under --quiet); at the default one velocity Verlet's
/// first-order errors are disagreements (exit 1, the JSON lists them, stderr holds only the
/// error line).
#[test]
fn validate_json_quiet_gives_the_verdict_as_json() {
    let dir = tempfile::tempdir().unwrap();
    let validate = |extra: &[&str]| {
        let mut args = vec![
            "validate",
            "s46",
            "--codes",
            "native",
            "--impacts-only",
            "--quiet",
            "--json",
        ];
        args.extend_from_slice(extra);
        bilayer_in(dir.path(), &args)
    };
    let loose = validate(&["--tolerance", "0.5"]);
    let stderr = String::from_utf8_lossy(&loose.stderr);
    assert!(loose.status.success(), "{stderr}");
    assert_eq!(stderr, "");
    let json = json_of(&loose);
    assert_eq!(json["verdict"], "agree", "{json}");
    assert_eq!(json["scene"], "s46");
    assert_eq!(json["disagreements"].as_array().unwrap().len(), 0);

    // The default 1 % target is checked at the resolving t_c/400; the scene's t_c/25 misses
    // it, listed as discretisation (information), not as a disagreement.
    let strict = validate(&[]);
    assert_eq!(strict.status.code(), Some(0));
    let json = json_of(&strict);
    assert_eq!(json["verdict"], "agree", "{json}");
    assert_eq!(json["implementation_steps_per_collision"], 400.0, "{json}");
    assert!(
        !json["discretisation"].as_array().unwrap().is_empty(),
        "{json}"
    );
    assert_eq!(json["disagreements"].as_array().unwrap().len(), 0);
}

#[test]
fn scene_show_output_parses_back_to_the_preset() {
    let dir = tempfile::tempdir().unwrap();
    for name in presets::NAMES {
        let out = bilayer_in(dir.path(), &["scene", "show", name]);
        assert!(out.status.success());
        let text = String::from_utf8(out.stdout).unwrap();
        let shown = bilayer::valid::ValidScene::from_toml_str(&text, "scene show").unwrap();
        assert_eq!(
            shown.hash_hex(),
            presets::load(name).unwrap().hash_hex(),
            "{name}"
        );
    }
}

/// LIGGGHTS and YADE integrate plain velocity Verlet with the physical coefficients: a scene
/// asking for a native-only scheme is refused by both emitters, naming `time.integrator`,
/// instead of being run as something else than it states.
#[test]
fn external_codes_refuse_a_native_only_scheme() {
    let dir = tempfile::tempdir().unwrap();
    for scheme in ["onset_resolved", "velocity_verlet_matched"] {
        let mut scene = presets::load("s46").unwrap();
        scene.time.integrator = match scheme {
            "onset_resolved" => bilayer::scene::Integrator::OnsetResolved,
            _ => bilayer::scene::Integrator::VelocityVerletMatched,
        };
        let file = dir.path().join(format!("{scheme}.toml"));
        std::fs::write(&file, scene.to_toml_string()).unwrap();
        for code in ["liggghts", "yade"] {
            let out_dir = dir.path().join(format!("{code}-{scheme}"));
            let out = bilayer_in(
                dir.path(),
                &[
                    code,
                    "emit",
                    file.to_str().unwrap(),
                    "--out",
                    out_dir.to_str().unwrap(),
                ],
            );
            let stderr = String::from_utf8_lossy(&out.stderr);
            assert!(!out.status.success(), "{code} emitted {scheme}");
            assert!(
                stderr.contains(&format!("time.integrator = \"{scheme}\"")),
                "{code}: {stderr}"
            );
            let written = std::fs::read_dir(&out_dir).map_or(0, |d| d.count());
            assert_eq!(written, 0, "{code} wrote files for {scheme}");
        }
    }
}
