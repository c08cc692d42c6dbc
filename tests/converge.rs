//! `bilayer converge` and `bilayer::converge`: the power-law fit recovers what it was given,
//! a ladder that curves the wrong way gives no limit, the text table of a fixed study, a live
//! study that resumes and extends, and bad `--points` refused naming the file and field.

use crate::support::shortened;
use bilayer::converge::fit::{fit, Sample};
use bilayer::converge::{study, LadderPoint, Measured, Study, Tolerance, Verdict};
use proptest::prelude::*;
use std::path::Path;
use std::process::Output;

/// s46's collision time (s).
const TC: f64 = 2e-5;

fn bilayer(args: &[&str]) -> Output {
    crate::support::bilayer_in(Path::new(env!("CARGO_MANIFEST_DIR")), args)
}

fn stderr(out: &Output) -> String {
    String::from_utf8_lossy(&out.stderr).into_owned()
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(48))]

    #[test]
    fn exact_power_law_data_with_small_noise_gives_back_its_limit_and_order(
        limit in 1.0f64..10.0,
        departure in 0.05f64..0.3,
        above in proptest::bool::ANY,
        order in 0.7f64..2.5,
        noise in proptest::collection::vec(-1.0f64..1.0, 5),
    ) {
        let c = if above { departure } else { -departure } * limit;
        let err = 1e-3 * limit;
        let samples: Vec<Sample> = [25.0, 50.0, 100.0, 200.0, 400.0]
            .iter()
            .zip(&noise)
            .map(|(&n, &z)| Sample {
                h: TC / n,
                y: limit + c * (25.0 / n).powf(order) + z * err,
                err,
            })
            .collect();
        let f = fit(&samples).unwrap();
        prop_assert!(f.order_fitted && f.dof == 2);
        let (limit_err, order_err) = (f.limit_err().unwrap(), f.order_err().unwrap());
        prop_assert!(
            (f.limit - limit).abs() <= 3.0 * limit_err,
            "L {} +- {limit_err} against {limit}", f.limit
        );
        prop_assert!(
            (f.order - order).abs() <= 3.0 * order_err,
            "p {} +- {order_err} against {order}", f.order
        );
        prop_assert!(f.holds(), "chi2 {} p {}", f.chi2, f.p_value());
    }
}

/// A synthetic point of s46 at `n` steps per collision: lower <v^2> and F, tracer <v^2> and F,
/// each (value, error).
fn point(n: f64, values: [(f64, f64); 4]) -> LadderPoint {
    let mut scene = bilayer::scene::presets::load("s46").unwrap();
    scene.time.steps_per_collision = Some(n);
    LadderPoint {
        source: format!("synthetic/n{n}"),
        scene,
        runs: 8,
        measured: values.map(|(value, err)| Measured {
            value,
            err: Some(err),
        }),
    }
}

/// Four rungs: lower <v^2> first order to 6.8e-5 (0.2 % errors), lower F flat, tracer <v^2>
/// second order, tracer F flat within its errors.
fn fixed_study() -> Study {
    let points = [25.0, 50.0, 100.0, 200.0]
        .map(|n: f64| {
            let x = 25.0 / n;
            point(
                n,
                [
                    (6.8e-5 * (1.0 - 0.018 * x), 1.4e-7),
                    (4.52 - 0.01 * x, 0.011),
                    (1.70e-3 * (1.0 - 0.03 * x * x), 1.4e-5),
                    (2.84, 0.03),
                ],
            )
        })
        .to_vec();
    Study::of(points, 25.0, Tolerance::default()).unwrap()
}

#[test]
fn the_text_table_of_a_fixed_study() {
    let study = fixed_study();
    assert_eq!(study.observables[0].verdict, Verdict::NotConverged);
    insta::assert_snapshot!(study::text_table(&study));
}

#[test]
fn a_ladder_that_curves_the_wrong_way_has_no_fit_and_quotes_no_limit() {
    // Up and down by 20 sigma: no y = L + c h^p passes within the errors.
    let points = [25.0, 50.0, 100.0, 200.0]
        .iter()
        .zip([1.0, 0.98, 1.0, 0.98])
        .map(|(&n, y)| point(n, [(y, 1e-3); 4]))
        .collect();
    let study = Study::of(points, 25.0, Tolerance::default()).unwrap();
    for o in &study.observables {
        assert!(!o.fit_holds, "{o:?}");
        assert_eq!(o.verdict, Verdict::NoFit);
        assert_eq!((o.limit, o.bias, o.largest_dt_s), (None, None, None));
        assert!(o.fit_p_value.unwrap() < 0.05, "{o:?}");
    }
    let text = study::text_table(&study);
    assert!(text.contains("no fit holds"), "{text}");
    assert!(text.contains("no limit is quoted"), "{text}");
    assert!(text.contains("finest point (n = 200)"), "{text}");
}

/// converge.json's points' runs and lower <v^2>.
fn points_of(json: &Path) -> Vec<(u64, f64)> {
    let value: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(json).unwrap()).unwrap();
    value["points"]
        .as_array()
        .unwrap()
        .iter()
        .map(|p| (p["runs"].as_u64().unwrap(), p["lower_v2"].as_f64().unwrap()))
        .collect()
}

#[test]
fn a_live_study_is_written_resumed_and_extended() {
    let dir = tempfile::tempdir().unwrap();
    let scene = dir.path().join("s46.toml");
    std::fs::write(&scene, shortened("s46", 0.1, 0.3).to_toml_string()).unwrap();
    let out = dir.path().join("study");
    let args = |runs: &'static str| {
        vec![
            "converge".to_string(),
            scene.display().to_string(),
            "--ladder".into(),
            "25,50".into(),
            "--runs".into(),
            runs.into(),
            "--jobs".into(),
            "2".into(),
            "--out".into(),
            out.display().to_string(),
        ]
    };
    let run = |args: Vec<String>| {
        let args: Vec<&str> = args.iter().map(String::as_str).collect();
        let o = bilayer(&args);
        assert!(o.status.success(), "{}", stderr(&o));
        o
    };
    let first = run(args("2"));
    let table = String::from_utf8_lossy(&first.stdout).into_owned();
    assert!(table.contains("dt study of s46"), "{table}");
    // Two short runs quote no error and two points make no fit: no limit, the finest point.
    assert!(table.contains("no limit is quoted"), "{table}");
    assert!(table.contains("the finest point (n = 50)"), "{table}");
    for file in [
        "converge.json",
        "converge.csv",
        "converge.svg",
        "sweep.json",
        "sweep.csv",
    ] {
        assert!(out.join(file).is_file(), "no {file}");
    }
    let csv_text = std::fs::read_to_string(out.join("converge.csv")).unwrap();
    assert_eq!(csv_text.lines().count(), 5, "{csv_text}");
    let before = points_of(&out.join("converge.json"));
    assert_eq!(before.iter().map(|p| p.0).collect::<Vec<_>>(), [2, 2]);

    let again = run(args("2"));
    assert!(
        stderr(&again).contains("resuming the sweep"),
        "{}",
        stderr(&again)
    );
    assert_eq!(points_of(&out.join("converge.json")), before);

    let mut extend = args("3");
    extend.push("--extend".into());
    let extended = run(extend);
    assert!(
        stderr(&extended).contains("extending the sweep from 2 to 3"),
        "{}",
        stderr(&extended)
    );
    let after = points_of(&out.join("converge.json"));
    assert_eq!(after.iter().map(|p| p.0).collect::<Vec<_>>(), [3, 3]);
}

/// A copy of the stored s46 native reference's stats.csv and provenance.json in `dir`, its
/// scene edited by `edit` (TOML text).
fn stored_point(dir: &Path, edit: impl Fn(&str) -> String) {
    let from = Path::new(env!("CARGO_MANIFEST_DIR")).join("reference/s46/native");
    std::fs::create_dir_all(dir).unwrap();
    std::fs::copy(from.join("stats.csv"), dir.join("stats.csv")).unwrap();
    let mut provenance: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(from.join("provenance.json")).unwrap())
            .unwrap();
    let toml = edit(provenance["scene_toml"].as_str().unwrap());
    provenance["scene_toml"] = toml.into();
    std::fs::write(dir.join("provenance.json"), provenance.to_string()).unwrap();
}

/// `bilayer converge --points A B` of two stored points in `dir`, B's scene at n = 50 and
/// edited further by `edit`, after `spoil` changed B's directory; its stderr (it must fail).
fn refused(dir: &Path, edit: impl Fn(&str) -> String, spoil: impl Fn(&Path)) -> String {
    let (a, b) = (dir.join("a"), dir.join("b"));
    stored_point(&a, str::to_string);
    stored_point(&b, |t| {
        edit(&t.replace("steps_per_collision = 25.0", "steps_per_collision = 50.0"))
    });
    spoil(&b);
    let o = bilayer(&[
        "converge",
        "--points",
        a.to_str().unwrap(),
        b.to_str().unwrap(),
    ]);
    assert!(!o.status.success());
    stderr(&o)
}

#[test]
fn points_whose_scenes_differ_in_another_field_are_refused_naming_the_file_and_field() {
    let dir = tempfile::tempdir().unwrap();
    let e = refused(
        dir.path(),
        |t| {
            t.replace(
                "[contact.lower_lower]\nrestitution = 0.3",
                "[contact.lower_lower]\nrestitution = 0.4",
            )
        },
        |_| {},
    );
    let scene_file = dir.path().join("b").join("provenance.json");
    assert!(e.contains(&format!("{}", scene_file.display())), "{e}");
    assert!(
        e.contains("contact.lower_lower.restitution (0.4 against 0.3)"),
        "{e}"
    );
}

#[test]
fn a_truncated_stats_csv_is_refused_naming_the_file_and_line() {
    let dir = tempfile::tempdir().unwrap();
    let stats = dir.path().join("b").join("stats.csv");
    let e = refused(dir.path(), str::to_string, |b| {
        let stats = b.join("stats.csv");
        let text = std::fs::read_to_string(&stats).unwrap();
        let cut = text.find('\n').unwrap() + 60;
        std::fs::write(&stats, &text[..cut]).unwrap();
    });
    assert!(e.contains(&format!("{}: line 2", stats.display())), "{e}");
}
