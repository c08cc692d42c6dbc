//! `bilayer sweep` and `--set` of run, validate and jobs plan: overrides refused before
//! anything runs, a small sweep (2 points x 2 runs x 0.5 s) tabulated, drawn and resumed.

use crate::support::shortened;
use std::path::Path;
use std::process::{Command, Output};

fn bilayer(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_bilayer"))
        .args(args)
        .output()
        .unwrap()
}

fn stderr(out: &Output) -> String {
    String::from_utf8_lossy(&out.stderr).into_owned()
}

/// A short s46 (0.1 s settle, 0.5 s sample) written to `dir/s46.toml`.
fn short_scene(dir: &Path) -> String {
    let file = dir.join("s46.toml");
    std::fs::write(&file, shortened("s46", 0.1, 0.5).to_toml_string()).unwrap();
    file.to_str().unwrap().to_string()
}

#[test]
fn bad_overrides_are_refused_before_anything_runs_naming_the_path() {
    let dir = tempfile::tempdir().unwrap();
    let scene = short_scene(dir.path());
    let out = dir.path().join("sweep");
    let out_s = out.to_str().unwrap();
    for (set, expected) in [
        ("contact.lower_lowr.friction=0.1,0.2", "contact.lower_lowr"),
        (
            "lower_layer.arrangement.count=40,4.5",
            "lower_layer.arrangement.count",
        ),
        (
            "contact.lower_lower.friction=0.1,-1",
            "contact.lower_lower.friction",
        ),
        ("drive.gamma_kind=rms,peek", "drive.gamma_kind"),
    ] {
        let o = bilayer(&["sweep", &scene, "--set", set, "--out", out_s]);
        assert!(!o.status.success(), "{set} accepted");
        assert!(stderr(&o).contains(expected), "{set}: {}", stderr(&o));
        assert!(!out.exists(), "{set}: the sweep directory was created");
    }
    let run_out = dir.path().join("run");
    let o = bilayer(&[
        "run",
        &scene,
        "--set",
        "contact.tracer_plate.frictoin=0.1",
        "--out",
        run_out.to_str().unwrap(),
    ]);
    assert!(!o.status.success());
    assert!(
        stderr(&o).contains("frictoin") && stderr(&o).contains("friction"),
        "{}",
        stderr(&o)
    );
    assert!(!run_out.exists());
}

#[test]
fn validate_and_jobs_plan_refuse_a_bad_set_path_naming_it() {
    let dir = tempfile::tempdir().unwrap();
    let scene = short_scene(dir.path());
    let plan = dir.path().join("plan");
    let plan_s = plan.to_str().unwrap();
    let commands: [&[&str]; 2] = [
        &["validate", &scene, "--codes", "native", "--impacts-only"],
        &["jobs", "plan", &scene, "--out", plan_s, "--chunks", "2"],
    ];
    for command in commands {
        for (set, named) in [
            ("contact.lower_lowr.friction=0.1", "contact.lower_lowr"),
            ("drive.gamma_rms=-1", "drive.gamma_rms"),
        ] {
            let mut args = command.to_vec();
            args.extend(["--set", set]);
            let o = bilayer(&args);
            assert!(!o.status.success(), "{args:?} accepted");
            assert!(stderr(&o).contains(named), "{args:?}: {}", stderr(&o));
        }
    }
    assert!(!plan.exists(), "a refused plan was written");
}

#[test]
fn jobs_plan_set_plans_the_overridden_scene() {
    let dir = tempfile::tempdir().unwrap();
    let scene = short_scene(dir.path());
    let plan = dir.path().join("plan");
    let o = bilayer(&[
        "jobs",
        "plan",
        &scene,
        "--out",
        plan.to_str().unwrap(),
        "--chunks",
        "1",
        "--set",
        "contact.lower_lower.friction=0.2",
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let planned = bilayer::jobs::Plan::open(&plan).unwrap();
    assert_eq!(planned.scene().contact.lower_lower.friction, 0.2);
}

#[test]
fn run_set_records_the_overridden_scene() {
    let dir = tempfile::tempdir().unwrap();
    let mut s = shortened("s46", 0.02, 0.05);
    s.time.transient = 0.0;
    let file = dir.path().join("s.toml");
    std::fs::write(&file, s.to_toml_string()).unwrap();
    let out = dir.path().join("run");
    let o = bilayer(&[
        "run",
        file.to_str().unwrap(),
        "--set",
        "contact.lower_lower.friction=0.2",
        "--set",
        "drive.gamma_kind=peak",
        "--out",
        out.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let scene = bilayer::valid::ValidScene::from_file(&out.join("scene.toml")).unwrap();
    assert_eq!(scene.contact.lower_lower.friction, 0.2);
    assert_eq!(
        scene.drive.gamma_kind,
        Some(bilayer::scene::GammaKind::Peak)
    );
    // Gamma as the peak acceleration: A = Gamma g / w^2, 1/sqrt(2) of the rms reading.
    let ratio = scene.drive.amplitude(s.gravity) / s.drive.amplitude(s.gravity);
    assert!(
        (ratio - std::f64::consts::FRAC_1_SQRT_2).abs() < 1e-15,
        "{ratio}"
    );
    let run: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("run.json")).unwrap()).unwrap();
    assert_eq!(run["scene_sha256"], scene.hash_hex());
    assert_eq!(
        run["overrides"],
        serde_json::json!(["contact.lower_lower.friction=0.2", "drive.gamma_kind=peak"])
    );
}

#[test]
fn a_small_sweep_is_tabulated_drawn_and_resumed() {
    let dir = tempfile::tempdir().unwrap();
    let scene = short_scene(dir.path());
    let out = dir.path().join("sweep");
    let args = [
        "sweep",
        &scene,
        "--set",
        "contact.lower_lower.friction=0.1,0.5",
        "--runs",
        "2",
        "--out",
        out.to_str().unwrap(),
        "--jobs",
        "2",
    ];
    let o = bilayer(&args);
    assert!(o.status.success(), "{}", stderr(&o));
    let csv_text = std::fs::read_to_string(out.join("sweep.csv")).unwrap();
    let mut reader = csv::Reader::from_reader(csv_text.as_bytes());
    let header = reader.headers().unwrap().clone();
    for column in [
        "point",
        "contact.lower_lower.friction",
        "lower_coverage",
        "tracer_F",
        "tracer_F_err",
        "lower_v2",
        "lower_v2_err",
        "tracer_samples",
        "wall_s",
    ] {
        assert!(
            header.iter().any(|h| h == column),
            "no {column} in {header:?}"
        );
    }
    let rows: Vec<csv::StringRecord> = reader.records().map(|r| r.unwrap()).collect();
    assert_eq!(rows.len(), 2);
    let col = |name: &str| header.iter().position(|h| h == name).unwrap();
    for (row, mu) in rows.iter().zip(["0.1", "0.5"]) {
        assert_eq!(&row[col("contact.lower_lower.friction")], mu);
        assert_eq!(&row[col("runs")], "2");
        let f: f64 = row[col("tracer_F")].parse().unwrap();
        assert!(f.is_finite() && f > 1.0, "tracer F {f}");
        // Two runs are too few for the runs' scatter; an error is quoted from the blocking
        // plateau or not at all (an empty field, as pandas reads a missing value).
        let err = &row[col("lower_F_err")];
        match &row[col("lower_error_from")] {
            "none" => assert_eq!(err, ""),
            "blocking" => assert!(err.parse::<f64>().unwrap() > 0.0),
            other => panic!("error from {other} with 2 runs"),
        }
    }
    for (p, mu) in [("p00", 0.1), ("p01", 0.5)] {
        let result = out.join("points").join(p).join("result");
        for f in [
            "summary.json",
            "stats.csv",
            "pdf.csv",
            "run.json",
            "scene.toml",
        ] {
            assert!(result.join(f).exists(), "{p}: no {f}");
        }
        let s = bilayer::valid::ValidScene::from_file(&result.join("scene.toml")).unwrap();
        assert_eq!(s.contact.lower_lower.friction, mu);
        assert_eq!(s.contact.lower_tracer.friction, 0.3);
    }
    let svg = std::fs::read_to_string(out.join("sweep_contact_lower_lower_friction.svg")).unwrap();
    assert!(svg.contains("sweep of contact.lower_lower.friction"));
    assert!(svg.contains("experiment, lower layer F = 8.15"));
    // plotters draws an error bar as three lines and an open ring of radius 3 at its middle.
    let error_bars = svg
        .lines()
        .filter(|l| {
            l.starts_with("<circle") && l.contains(r#"r="3""#) && l.contains(r#"fill="none""#)
        })
        .count();
    assert_eq!(error_bars, 8, "2 points x 2 species x 2 panels");

    // The same command resumes: nothing runs again and the table is the same.
    let again = bilayer(&args);
    assert!(again.status.success(), "{}", stderr(&again));
    assert!(stderr(&again).contains("resuming"), "{}", stderr(&again));
    assert!(
        stderr(&again).contains("nothing to run"),
        "{}",
        stderr(&again)
    );
    assert_eq!(
        std::fs::read_to_string(out.join("sweep.csv")).unwrap(),
        csv_text
    );

    // With --quiet --json: nothing on stderr, and on stdout one JSON document holding the
    // sweep directory and sweep.csv's rows.
    let json = bilayer(&[&args[..], &["--quiet", "--json"]].concat());
    assert!(json.status.success(), "{}", stderr(&json));
    assert_eq!(stderr(&json), "", "notes under --quiet");
    let doc: serde_json::Value = serde_json::from_slice(&json.stdout).unwrap();
    assert_eq!(doc["out"], out.to_str().unwrap());
    assert_eq!(doc["code"], "native");
    assert_eq!(
        doc["axes"],
        serde_json::json!(["contact.lower_lower.friction"])
    );
    let points = doc["points"].as_array().unwrap();
    assert_eq!(points.len(), rows.len());
    for (point, row) in points.iter().zip(&rows) {
        assert_eq!(point["dir"], &row[col("dir")]);
        assert_eq!(
            point["values"][0],
            &row[col("contact.lower_lower.friction")]
        );
        assert_eq!(point["runs"].to_string(), &row[col("runs")]);
        for (species, prefix) in [("tracer", "tracer_"), ("lower", "lower_")] {
            let o = &point[species];
            let number = |name: &str| row[col(&format!("{prefix}{name}"))].parse::<f64>().ok();
            assert_eq!(o["flatness"].as_f64(), number("F"), "{species} F");
            assert_eq!(
                o["flatness_err"].as_f64(),
                number("F_err"),
                "{species} F error"
            );
            assert_eq!(o["mean_v2"].as_f64(), number("v2"), "{species} <v^2>");
            assert_eq!(
                o["mean_v2_err"].as_f64(),
                number("v2_err"),
                "{species} <v^2> error"
            );
            assert_eq!(
                o["samples"].as_f64(),
                number("samples"),
                "{species} samples"
            );
            assert_eq!(o["error_from"], &row[col(&format!("{prefix}error_from"))]);
        }
    }

    // A different sweep in the same directory is refused.
    let mut other = args;
    other[3] = "contact.lower_lower.friction=0.1,0.4";
    let o = bilayer(&other);
    assert!(!o.status.success());
    assert!(stderr(&o).contains("different sweep"), "{}", stderr(&o));
}

#[test]
fn an_extended_sweep_is_the_sweep_of_all_its_runs_bit_for_bit() {
    let dir = tempfile::tempdir().unwrap();
    let scene = short_scene(dir.path());
    let sweep = |out: &Path, runs: &str, extra: &[&str]| {
        let args = [
            "sweep",
            &scene,
            "--set",
            "contact.lower_lower.friction=0.2",
            "--runs",
            runs,
            "--out",
            out.to_str().unwrap(),
            "--jobs",
            "2",
        ];
        bilayer(&[&args[..], extra].concat())
    };
    let (extended, whole) = (dir.path().join("extended"), dir.path().join("whole"));
    let o = sweep(&extended, "3", &["--extend"]);
    assert!(!o.status.success(), "extended nothing");
    assert!(stderr(&o).contains("no sweep to extend"), "{}", stderr(&o));
    assert!(
        !extended.exists(),
        "--extend of nothing created the directory"
    );
    let o = sweep(&extended, "2", &[]);
    assert!(o.status.success(), "{}", stderr(&o));
    // More runs without --extend, and fewer with it, are refused, saying what to give.
    let o = sweep(&extended, "3", &[]);
    assert!(!o.status.success());
    assert!(stderr(&o).contains("add --extend"), "{}", stderr(&o));
    let o = sweep(&extended, "1", &["--extend"]);
    assert!(!o.status.success());
    assert!(stderr(&o).contains("never shrunk"), "{}", stderr(&o));

    let o = sweep(&extended, "3", &["--extend"]);
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(stderr(&o).contains("from 2 to 3 run(s)"), "{}", stderr(&o));
    let point = extended.join("points/p00");
    assert!(point.join("plan-runs-2-3/plan.json").exists());
    // Resumed as a sweep of 3 runs, with or without --extend: nothing runs again.
    for extra in [&[][..], &["--extend"][..]] {
        let again = sweep(&extended, "3", extra);
        assert!(again.status.success(), "{}", stderr(&again));
        assert!(
            stderr(&again).contains("nothing to run"),
            "{}",
            stderr(&again)
        );
    }

    let o = sweep(&whole, "3", &[]);
    assert!(o.status.success(), "{}", stderr(&o));
    for file in ["summary.json", "stats.csv", "pdf.csv"] {
        assert_eq!(
            std::fs::read(point.join("result").join(file)).unwrap(),
            std::fs::read(whole.join("points/p00/result").join(file)).unwrap(),
            "{file} of the extended sweep differs from the sweep of 3 runs"
        );
    }
    let run: serde_json::Value =
        serde_json::from_slice(&std::fs::read(point.join("result/run.json")).unwrap()).unwrap();
    assert_eq!(run["runs"], 3);
    assert_eq!(run["plan"]["chunks"].as_array().unwrap().len(), 2);
    assert_eq!(run["extended_by"][0]["chunks"].as_array().unwrap().len(), 1);
    let manifest: serde_json::Value =
        serde_json::from_slice(&std::fs::read(extended.join("sweep.json")).unwrap()).unwrap();
    assert_eq!(manifest["runs"], 3);
    assert_eq!(manifest["extended_from"], serde_json::json!([2]));
}
